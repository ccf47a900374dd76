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
    if m.kind == "structured":
        return rectangle_mesh(case.domain.length, case.domain.height, m.nx, m.ny, m.diagonal)
    from .mesh import MeshError, read_mesh

    try:
        mesh = read_mesh(m.file)
    except MeshError as err:
        text = str(err).replace(f"mesh file '{m.file}'", f"mesh.file = '{m.file}'", 1)
        raise MeshError(text) from None
    # the file must fill the flume the particles are seeded in, Ω = [0, L] × [0, H]
    L, H = case.domain.length, case.domain.height
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    tol = 1e-9 * max(L, H)
    if np.any(np.abs(lo) > tol) or abs(hi[0] - L) > tol or abs(hi[1] - H) > tol:
        raise MeshError(f"mesh.file = '{m.file}' spans [{lo[0]:g}, {hi[0]:g}] × "
                        f"[{lo[1]:g}, {hi[1]:g}] m but the domain is [0, {L:g}] × [0, {H:g}] m; "
                        f"set domain.length = {hi[0] - lo[0]:g} and domain.height = "
                        f"{hi[1] - lo[1]:g} with the mesh's corner at (0, 0)")
    area = float(mesh.areas.sum())
    if abs(area - L * H) > 1e-9 * L * H:
        raise MeshError(f"mesh.file = '{m.file}' covers {area:.6g} m² of the {L * H:.6g} m² "
                        "flume [0, domain.length] × [0, domain.height]; particles are seeded "
                        "over the whole rectangle, so the mesh must fill it")
    # every cell must start with particles: the spacing may not exceed the shortest edge
    # (for the structured mesh this is the same rule as spacing ≤ min(dx, dy))
    e = mesh.nodes[mesh.triangles] - mesh.nodes[np.roll(mesh.triangles, -1, axis=1)]
    h_min = float(np.sqrt((e ** 2).sum(axis=2)).min())
    if case.particles.spacing > h_min:
        raise MeshError(f"particles.spacing = {case.particles.spacing} is coarser than the "
                        f"smallest cell of mesh.file = '{m.file}' (shortest edge {h_min:.4g} m); "
                        f"use spacing ≤ {h_min:.4g} so every cell starts with particles")
    return mesh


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
                  reseed=reseed, rho_air=case.fluid.rho_air,
                  pressure_refactor_every=case.solver.refactor_every,
                  volume_correction_time=case.solver.volume_correction_time)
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
