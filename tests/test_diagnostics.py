"""Energy, gauge and profile kernels against slow obvious twins, and their invariants."""
from __future__ import annotations

import numpy as np
import pytest

from wavetank.diagnostics import surface_elevation, surface_profile, water_energy
from wavetank.particles import AIR, WATER, Particles


def random_particles(n=3000, seed=0, L=4.0, H=2.0):
    rng = np.random.default_rng(seed)
    pos = rng.uniform([0, 0], [L, H], size=(n, 2))
    phase = np.where(pos[:, 1] < 1.0 + 0.2 * np.sin(pos[:, 0]), WATER, AIR).astype(np.int8)
    vel = rng.normal(size=(n, 2))
    return Particles(pos=pos, vel=vel, rho=np.where(phase == WATER, 1000.0, 1.0), phase=phase,
                     cell=np.zeros(n, dtype=np.int64), area=L * H / n)


def naive_column(p, x, h, lo, hi):
    """η + d at x: Σ water area × hat / (the hat's integral over [lo, hi]), by brute force."""
    s = np.abs(p.pos[:, 0] - x)
    w = np.where((p.phase == WATER) & (s < h), (1 - s / h) / h, 0.0)
    grid = np.linspace(max(lo, x - h), min(hi, x + h), 200001)
    hat = (1 - np.abs(grid - x) / h) / h
    integral = np.sum(0.5 * (hat[1:] + hat[:-1]) * np.diff(grid))
    return p.area * w.sum() / integral


@pytest.mark.parametrize("x", [0.0, 0.05, 1.3, 3.97, 4.0])
def test_gauge_matches_naive_sum_including_at_walls(x):
    p = random_particles()
    got = surface_elevation(p, [x], 0.2, 4.0, 0.0)[0]
    assert got == pytest.approx(naive_column(p, x, 0.2, 0.0, 4.0), rel=1e-8)


def test_profile_matches_gauges_and_naive():
    p = random_particles(seed=3)
    x, eta = surface_profile(p, 0.0, 4.0, 0.1, 0.25, 0.0)
    assert x[0] == 0.0 and x[-1] == pytest.approx(4.0)
    g = surface_elevation(p, x, 0.25, 4.0, 0.0)
    assert np.allclose(eta, g, rtol=1e-12, atol=1e-12)
    for i in (0, 7, len(x) - 1):
        assert eta[i] == pytest.approx(naive_column(p, x[i], 0.25, 0.0, 4.0), rel=1e-8)


def test_gauge_of_a_uniform_water_layer_is_its_depth():
    # a lattice of water particles 1.0 m deep, spacing 0.01 (area 1e-4): η + d = 1.0 anywhere,
    # exactly up to the lattice's discreteness under the hat (< 1e-3 for h = 0.05 = 5 spacings)
    xs, ys = np.meshgrid((np.arange(400) + 0.5) * 0.01, (np.arange(100) + 0.5) * 0.01)
    pos = np.stack([xs.ravel(), ys.ravel()], 1)
    n = pos.shape[0]
    p = Particles(pos=pos, vel=np.zeros_like(pos), rho=np.full(n, 1000.0),
                  phase=np.zeros(n, np.int8), cell=np.zeros(n, np.int64), area=1e-4)
    eta = surface_elevation(p, [0.0, 0.5, 2.0, 4.0], 0.05, 4.0, 1.0)
    assert np.abs(eta).max() < 1e-3


def test_water_energy_matches_numpy():
    p = random_particles(seed=5)
    e = water_energy(p, 1000.0, 9.81, 4.0)
    w = p.phase == WATER
    m = 1000.0 * p.area
    assert e["kinetic"] == pytest.approx(0.5 * m * np.sum(p.vel[w] ** 2), rel=1e-12)
    V = w.sum() * p.area
    pe = m * 9.81 * p.pos[w, 1].sum() - 0.5 * 1000.0 * 9.81 * 4.0 * (V / 4.0) ** 2
    assert e["potential"] == pytest.approx(pe, rel=1e-12)
    assert e["volume"] == pytest.approx(V) and e["n_water"] == w.sum()


# ---- the water-fraction gauge ------------------------------------------------------------
def naive_level(p, x, h, y0, y1, dy):
    """level = y0 + Σ_j φ_j m_j by brute force: φ_j from the hat weights of every particle,
    nodes no particle reaches are solid below the lowest reached node, else their lower
    neighbour."""
    ys = y0 + dy * np.arange(int(np.ceil((y1 - y0) / dy)) + 1)
    wx = np.clip(1 - np.abs(p.pos[:, 0] - x) / h, 0.0, None)
    level, prev = y0, 1.0
    for j, yj in enumerate(ys):
        t = wx * np.clip(1 - np.abs(p.pos[:, 1] - yj) / dy, 0.0, None)
        if t.sum() > 0:
            prev = t[p.phase == WATER].sum() / t.sum()
        level += prev * (0.5 * dy if j in (0, len(ys) - 1) else dy)
    return level


def lattice(L, H, dx, surface):
    xs, ys = np.meshgrid((np.arange(round(L / dx)) + 0.5) * dx, (np.arange(round(H / dx)) + 0.5) * dx)
    pos = np.stack([xs.ravel(), ys.ravel()], 1)
    n = pos.shape[0]
    phase = np.where(pos[:, 1] < surface(pos[:, 0]), WATER, AIR).astype(np.int8)
    return Particles(pos=pos, vel=np.zeros_like(pos), rho=np.where(phase == WATER, 1e3, 1.0),
                     phase=phase, cell=np.zeros(n, np.int64), area=dx * dx)


@pytest.mark.parametrize("x", [0.0, 0.05, 1.3, 3.97, 4.0])
def test_fraction_gauge_matches_naive_sum(x):
    p = random_particles(seed=7)
    got = surface_elevation(p, [x], 0.2, 4.0, 0.0, fraction=(0.0, 2.0, 0.05))[0]
    assert got == pytest.approx(naive_level(p, x, 0.2, 0.0, 2.0, 0.05), rel=1e-10)


def test_fraction_profile_matches_fraction_gauges():
    p = random_particles(seed=4)
    fr = (0.0, 2.0, 0.04)
    x, eta = surface_profile(p, 0.0, 4.0, 0.1, 0.25, 0.0, fraction=fr)
    g = surface_elevation(p, x, 0.25, 4.0, 0.0, fraction=fr)
    assert np.allclose(eta, g, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("depth", [1.0, 1.0037, 0.9551])
def test_fraction_gauge_of_a_still_layer_is_its_depth_at_any_level(depth):
    # water to `depth` and air above on a 0.01 lattice: the surface lies between two rows, so
    # the exact column is the last water row's top, d_lat = ceil(depth/dx) dx (the count reads
    # the same). With nodes on the lattice's rows the reading is exact (1e-9); with nodes that
    # do not match the rows, the lattice is not a uniform density inside each node's support,
    # which costs at most a few per cent of a spacing (5e-4 m here).
    dx = 0.01
    p = lattice(4.0, 2.0, dx, lambda x: np.full_like(x, depth))
    d_lat = np.ceil(depth / dx - 0.5) * dx
    for dy, tol in ((0.01, 1e-9), (0.037, 0.05 * dx)):
        eta = surface_elevation(p, [0.0, 0.5, 2.0, 4.0], 0.05, 4.0, d_lat,
                                fraction=(0.0, 2.0, dy))
        assert np.abs(eta).max() < tol, (dy, eta)
    assert np.abs(surface_elevation(p, [0.5, 2.0], 0.05, 4.0, d_lat)).max() < 1e-9


def test_fraction_gauge_does_not_read_crowding_as_elevation():
    # crowd the water between y = 0.2 and 0.8 near x = 2 into half its width (twice the
    # density): the surface has not moved. The count gauge reads the extra particle area as
    # elevation (about 0.6 × the squeezed share), the water-fraction gauge reads the surface.
    dx = 0.01
    p = lattice(4.0, 2.0, dx, lambda x: np.full_like(x, 1.0))
    band = (p.pos[:, 1] > 0.2) & (p.pos[:, 1] < 0.8) & (np.abs(p.pos[:, 0] - 2.0) < 0.2)
    p.pos[band, 0] = 2.0 + 0.5 * (p.pos[band, 0] - 2.0)
    count = surface_elevation(p, [2.0], 0.05, 4.0, 1.0)[0]
    frac = surface_elevation(p, [2.0], 0.05, 4.0, 1.0, fraction=(0.0, 2.0, dx))[0]
    assert count > 0.5                     # 0.6 m of column at twice its density
    assert abs(frac) < 1e-9
