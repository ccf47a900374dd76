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
from wavetank.particles.shifting import ParticleShifter, p1_counts, tangential_at_surface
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


def _band_drift(out, overrides) -> np.ndarray:
    """Reduced standing wave (40 × 20 cells, Δx_p = 0.05 m, Δt = 0.01 s, 6 s): |n1/n0 − 1| of
    the water particles' count in the 9 bands one cell row high (0.5 m) from 0 to 4.5 m."""
    case = load_case(None, ["time.dt=0.01", "time.end=6", "output.fields_interval=0",
                            "output.particles_interval=0", "output.plots=false",
                            "output.progress=false"] + overrides)
    sim = Simulation(case, out)
    p = sim.model.particles
    h0 = np.histogram(p.pos[p.phase == WATER, 1], bins=9, range=(0.0, 4.5))[0]
    s = sim.run()
    assert s["status"] == "completed"
    h1 = np.histogram(p.pos[p.phase == WATER, 1], bins=9, range=(0.0, 4.5))[0]
    return np.abs(h1 / h0 - 1.0)


def test_shifting_keeps_the_standing_wave_from_layering(tmp_path):
    """Reduced standing wave: the water particles' count in bands one cell row high, below
    the surface, drifts apart without shifting (measured with the default transfer: up to
    3.2%; with the paper's, 7.0%); with it (τ = 0.1 s) the largest drift is less than half as
    large (measured: 0.6%)."""
    spread = {tau: float(_band_drift(tmp_path / f"tau{tau}",
                                     [f"particles.shift_time={tau}"]).max())
              for tau in (0.0, 0.1)}
    print(spread)
    assert spread[0.1] < 0.5 * spread[0.0]


def test_tangential_shift_evens_the_bulk_not_the_surface_band(tmp_path):
    """Reduced standing wave with the paper's transfer, whose layering is the clearest. Below
    the surface band (0–4 m) the largest drift is measured 2.3% without shifting and 1.0% with
    the tangential shift τ = 0.1 s. In the band under the surface (4–4.5 m) the tangential
    shift, which moves particles only along the surface there, leaves it (6.8%, against 7.0%
    unshifted); the free shift evens it out too (1.8%) but feeds deep-water waves
    (wavetank.particles.shifting)."""
    spread = {}
    for tau, surface in ((0.0, "tangential"), (0.1, "tangential"), (0.1, "free")):
        drift = _band_drift(tmp_path / f"tau{tau}{surface}", [
            f"particles.shift_time={tau}", f"particles.shift_surface={surface}",
            "transfer.scheme=pic_flip", "solver.projection_weighting=volume"])
        spread[(tau, surface)] = (float(drift[:8].max()), float(drift[8]))
    print(spread)
    none, tang, free = spread[(0.0, "tangential")], spread[(0.1, "tangential")], \
        spread[(0.1, "free")]
    assert tang[0] < 0.6 * none[0]              # the bulk: 1.0% against 2.3%
    assert free[0] < 0.6 * none[0]
    assert free[1] < 0.5 * none[1]              # the surface band: only the free shift


def test_tangential_kernel_matches_its_twin():
    mesh = make_mesh("structured")
    rng = np.random.default_rng(11)
    d = rng.normal(size=(mesh.n_cells, 2))
    vd = rng.normal(size=(mesh.n_nodes, 2))
    gphi = rng.normal(size=(mesh.n_cells, 2)) * (rng.uniform(size=(mesh.n_cells, 1)) < 0.3)
    h = np.sqrt(2.0 * mesh.areas)
    flag = np.linalg.norm(gphi, axis=1) * h > 0.02
    flag[:7] = True                  # flagged cells with ∇φ = 0 are left alone
    gphi[:7] = 0.0
    d1, vd1 = d.copy(), vd.copy()
    tangential_at_surface(d1, vd1, gphi, mesh.areas, mesh.triangles, flag)
    # the obvious twin
    n = gphi / np.maximum(np.linalg.norm(gphi, axis=1), 1e-300)[:, None]
    d2 = d - np.where(flag[:, None], np.sum(d * n, axis=1)[:, None] * n, 0.0)
    acc = np.zeros_like(vd)
    for c in np.flatnonzero(flag):
        for v in mesh.triangles[c]:
            acc[v] += mesh.areas[c] * gphi[c]
    vd2 = vd.copy()
    for v in range(mesh.n_nodes):
        g = np.linalg.norm(acc[v])
        if g > 0:
            nv = acc[v] / g
            vd2[v] -= (vd2[v] @ nv) * nv
    np.testing.assert_allclose(d1, d2, atol=1e-13)
    np.testing.assert_allclose(vd1, vd2, atol=1e-13)


def test_tangential_shift_spreads_the_water_without_moving_its_surface():
    """Crowd the top metre of still water by 20% (its surface drops from 5.0 to 4.8 m) and
    shift 6 times with θ = 1. The free shift spreads the crowded particles across the surface,
    lifting the water's top back towards the 0.2 m it lost; the tangential one moves the
    surface by less than 0.02 m. (It also leaves this crowding in place: the crowded metre is
    the band about the surface, two cell rows here, where it shifts along the surface only.)"""
    def crowded(surface):
        case = load_case(None, ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1",
                                "initial.surface=flat", f"particles.shift_surface={surface}"])
        model = build_model(case)
        p = model.particles
        w = (p.phase == WATER) & (p.pos[:, 1] > 4.0)
        p.pos[w, 1] = 4.0 + 0.8 * (p.pos[w, 1] - 4.0)
        p.cell[:] = initial_cells(model.mesh, p.pos)
        sh = ParticleShifter(model.mesh, model.dirichlet, model.is_open, p.area, 1.0,
                             model.averager, surface=surface)
        return case, model, sh

    def water_top(p):
        w = p.phase == WATER
        cols = np.floor(p.pos[w, 0] / 1.0).astype(int)
        return np.mean([p.pos[w][cols == c, 1].max() for c in np.unique(cols)])

    rise = {}
    for surface in ("free", "tangential"):
        case, model, sh = crowded(surface)
        p = model.particles
        top0 = water_top(p)
        for _ in range(6):
            rho = model.transfer.to_mesh(p, model.mesh).rho
            phi = np.clip((rho - case.fluid.rho_air)
                          / (case.fluid.rho_water - case.fluid.rho_air), 0.0, 1.0)
            sh(p, dt=1.0, water_fraction=phi)
        rise[surface] = water_top(p) - top0
    print(rise)
    assert rise["free"] > 0.08            # measured 0.120 m
    assert abs(rise["tangential"]) < 0.02     # measured 0.003 m


def test_water_weighted_shift_is_the_free_one_in_water_and_none_in_air():
    # shift_surface = "water" weights the crowding by the vertex's water fraction: with the
    # tank all water it is the free shift, with it all air there is no shift
    case, model, free = _layered_model(0.3, 0.5)
    p = model.particles
    water = ParticleShifter(model.mesh, model.dirichlet, model.is_open, p.area, 0.5,
                            model.averager, surface="water")
    counts = free.counts(p)
    d_free, vd_free = free.displacement(counts, 0.1)
    ones, zeros = np.ones(model.mesh.n_cells), np.zeros(model.mesh.n_cells)
    d_w, vd_w = water.displacement(counts, 0.1, ones)
    np.testing.assert_allclose(d_w, d_free, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(vd_w, vd_free, rtol=1e-12, atol=1e-15)
    assert np.abs(d_free).max() > 1e-3           # the layers give a real shift to compare
    d0, vd0 = water.displacement(counts, 0.1, zeros)
    assert np.abs(d0).max() == 0.0 and np.abs(vd0).max() == 0.0
