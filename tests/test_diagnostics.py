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
