"""Case → objects. The CLI and the Python API both go through these functions."""
from __future__ import annotations

from .case import Case
from .jit import set_threads
from .mesh import rectangle_mesh
from .model import Model
from .particles import seed_two_phase
from .transfer import make_transfer


def build_mesh(case: Case):
    m = case.mesh
    return rectangle_mesh(case.domain.length, case.domain.height, m.nx, m.ny, m.diagonal)


def build_model(case: Case, mesh=None) -> Model:
    set_threads(case.run.threads)
    mesh = mesh if mesh is not None else build_mesh(case)
    L, H = case.domain.length, case.domain.height
    particles = seed_two_phase(mesh, L, H, case.particles.spacing,
                               lambda x: case.initial.eta0(x, L),
                               case.fluid.rho_water, case.fluid.rho_air)
    transfer = make_transfer(case.transfer.scheme, pic_fraction=case.transfer.pic_fraction,
                             rho_fallback=case.fluid.rho_air,
                             weighting=case.transfer.weighting)
    open_b = ("top",) if case.boundaries.top == "open" else ()
    model = Model(mesh, particles, gravity=case.fluid.gravity, transfer=transfer,
                  project_gradient=case.solver.project_gradient, open_boundaries=open_b,
                  pressure_reference=case.boundaries.pressure_reference)
    model.time = case.time.start
    return model
