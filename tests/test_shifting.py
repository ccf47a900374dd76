"""Particle shifting (particles.shift_time): the P1 count kernel against its slow twin, and the
shift itself: it spreads crowded particles out, moves no particle through a wall, leaves the
velocities alone, and undoes the layering that the reduced standing wave builds up."""
from __future__ import annotations

import numpy as np
import pytest

import naive
from test_kernels import make_mesh, MESH_KINDS
from wavetank import Simulation, load_case
from wavetank.build import build_model
from wavetank.particles.seeding import initial_cells
from wavetank.particles.shifting import ParticleShifter, p1_counts
from wavetank.particles.state import WATER


@pytest.mark.parametrize("kind", MESH_KINDS)
def test_p1_counts_match_twin(kind):
    mesh = make_mesh(kind)
    rng = np.random.default_rng(5)
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    pos = lo + (hi - lo) * rng.uniform(0.01, 0.99, size=(700, 2))
    cells = initial_cells(mesh, pos)
    keep = cells >= 0
    pos, cells = np.ascontiguousarray(pos[keep]), cells[keep]
    fast = p1_counts(pos, cells, mesh.inverse_maps, mesh.triangles, mesh.n_nodes)
    np.testing.assert_allclose(fast, naive.p1_counts(mesh.nodes, mesh.triangles, cells, pos),
                               atol=1e-10)
    assert fast.sum() == pytest.approx(len(pos), rel=1e-12)   # partition of unity


def _layered_model(amplitude, tau):
    """The reduced standing wave's closed tank with its particles pushed into layers, and a
    shifter with relaxation time ``tau``."""
    case = load_case(None, ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1"])
    model = build_model(case)
    p = model.particles
    p.pos[:, 1] += amplitude * np.sin(2.0 * np.pi * p.pos[:, 1] / 2.0)   # 2 m layers
    p.pos[:, 1] = np.clip(p.pos[:, 1], 1e-6, case.domain.height - 1e-6)
    p.cell[:] = initial_cells(model.mesh, p.pos)
    sh = ParticleShifter(model.mesh, model.dirichlet, model.is_open, p.area, tau, model.averager)
    return case, model, sh


def _density_error(shifter, model):
    m = shifter.mesh
    n = p1_counts(model.particles.pos, model.particles.cell, m.inverse_maps, m.triangles,
                  m.n_nodes)
    return float(np.std(n / shifter.seeded - 1.0))


def test_shift_spreads_layered_particles_out_and_keeps_them_inside():
    case, model, sh = _layered_model(0.15, tau=1.0)
    p = model.particles
    vel = p.vel.copy()
    vel[:] = np.random.default_rng(0).normal(size=vel.shape)
    p.vel[:] = vel
    e0 = _density_error(sh, model)
    errors = []
    for _ in range(8):
        status = sh(p, dt=1.0)                # θ = 1
        assert np.all(status != 1) and np.all(status != 3)
        errors.append(_density_error(sh, model))
    # the layering (a density error of 19%) falls by about 30% per full step (θ = 1; the
    # vertex averaging smooths the displacement): measured 0.129, 0.088, ..., 0.010 after 8
    assert e0 > 0.15
    assert np.all(np.diff(errors) < 0) and errors[-1] < 0.1 * e0
    L, H = case.domain.length, case.domain.height
    assert np.all((p.pos[:, 0] >= 0) & (p.pos[:, 0] <= L) & (p.pos[:, 1] >= 0)
                  & (p.pos[:, 1] <= H))
    np.testing.assert_array_equal(p.vel, vel)        # positions only


def test_shift_of_an_even_lattice_is_small():
    case, model, sh = _layered_model(0.0, tau=0.1)
    p = model.particles
    before = p.pos.copy()
    sh(p, dt=0.005)                        # θ = 0.05
    # a seeded lattice is already even: the shift moves particles by far less than Δx_p
    assert np.max(np.abs(p.pos - before)) < 0.02 * case.particles.spacing


def test_shifting_keeps_the_standing_wave_from_layering(tmp_path):
    """Reduced standing wave (40 × 20 cells, Δx_p = 0.05 m, Δt = 0.01 s, 6 s): the water
    particles' count in bands one cell row high (0.5 m), below the surface, drifts apart
    without shifting (measured: up to 7.0%); with it (τ = 0.1 s) the largest drift is less
    than half as large (measured: 2.0%)."""
    spread = {}
    for tau in (0.0, 0.1):
        case = load_case(None, ["time.dt=0.01", "time.end=6", f"particles.shift_time={tau}",
                                "output.fields_interval=0", "output.particles_interval=0",
                                "output.plots=false", "output.progress=false"])
        sim = Simulation(case, tmp_path / f"tau{tau}")
        p = sim.model.particles
        w = p.phase == WATER
        h0 = np.histogram(p.pos[w, 1], bins=9, range=(0.0, 4.5))[0]
        s = sim.run()
        assert s["status"] == "completed"
        w = p.phase == WATER
        h1 = np.histogram(p.pos[w, 1], bins=9, range=(0.0, 4.5))[0]
        spread[tau] = float(np.max(np.abs(h1 / h0 - 1.0)))
    print(spread)
    assert spread[0.1] < 0.5 * spread[0.0]
