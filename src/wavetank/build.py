"""Case → objects. The CLI and the Python API both go through these functions."""
from __future__ import annotations

import numpy as np

from .case import Case
from .jit import set_threads
from .mesh import rectangle_mesh
from .model import Model
from .particles import seed_two_phase
from .transfer import make_transfer


def build_mesh(case: Case):
    m = case.mesh
    return rectangle_mesh(case.domain.length, case.domain.height, m.nx, m.ny, m.diagonal)


def build_motion(case: Case):
    """The paddle's motion law, or None for a closed basin."""
    if case.wavemaker is None:
        return None
    from .waves import make_motion

    return make_motion(case.wavemaker.spec(), depth=case.initial.depth, g=case.fluid.gravity,
                       t_end=case.time.end)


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
    motion = build_motion(case)
    reseed = None
    if open_b and case.reseed.enabled:
        r = case.reseed
        reseed = (r.min_per_cell, r.max_per_cell, np.random.default_rng(r.seed))
    model = Model(mesh, particles, gravity=case.fluid.gravity, transfer=transfer,
                  project_gradient=case.solver.project_gradient, open_boundaries=open_b,
                  pressure_reference=case.boundaries.pressure_reference, wavemaker=motion,
                  reseed=reseed, rho_air=case.fluid.rho_air)
    if motion is not None:
        t = np.linspace(case.time.start, case.time.end, 20001)
        X = np.asarray(motion.position(t), dtype=float)
        model.stretch.check_range(float(X.min()), float(X.max()))
        X0 = float(motion.position(case.time.start))
        if abs(X0) > 1e-9 * case.domain.length:
            raise ValueError(f"the paddle starts at X = {X0:.6g} m at t = {case.time.start} s; "
                             "the flume is seeded with the paddle at X = 0: shift the motion")
    model.time = case.time.start
    return model
