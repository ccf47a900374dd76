"""Every numba kernel against its slow obvious twin in ``naive.py`` (STUMPY style).

Meshes: the structured mesh with each diagonal option, and one whose interior nodes are moved
at random (by less than 0.2 of a cell), so nothing here can pass by index arithmetic.
Points are random with fixed seeds; start cells for the walks are random (and mostly wrong).
"""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import naive
from wavetank.mesh import TriangleMesh, rectangle_mesh
from wavetank.particles import Particles
from wavetank.particles.kernels.advect import advect_rk3
from wavetank.meshquery.locate import (
    FOUND,
    HIT_BOUNDARY,
    brute_force_locate,
    locate_all,
    walk,
)
from wavetank.transfer import PicFlip, VertexAverager, interpolate, subelement_weights
from wavetank.transfer.m2p_kernels import interpolate_at_particles, pic_flip_update
from wavetank.transfer.p2m_kernels import p0_sums

L, H, NX, NY = 2.0, 1.0, 6, 4
HX, HY = L / NX, H / NY
MAX_STEPS = 10_000
# "Inside" for a twin: all barycentric coordinates ≥ -1e-12, the kernels' own EPS. Both compute
# the coordinates to ~1e-16 here (O(1) coordinates, O(1) condition numbers), so a point the
# kernel accepts is accepted by the twin with this tolerance.
INSIDE = -1e-12
# Interpolated values are sums of four O(1) terms: 1e-12 leaves four orders of magnitude over
# round-off while catching any wrong weight, cell or vertex (those give O(1) errors).
TOL = 1e-12


def perturbed_mesh(seed: int = 7, frac: float = 0.13) -> TriangleMesh:
    """The alternate-diagonal mesh with each interior node moved by up to ``frac`` of a cell in
    x and in y (|move| < 0.19 cell: no cell can invert, and TriangleMesh checks that)."""
    base = rectangle_mesh(L, H, NX, NY, "alternate")
    nodes = base.nodes.copy()
    interior = np.setdiff1d(np.arange(base.n_nodes), np.unique(base.boundary_edges))
    rng = np.random.default_rng(seed)
    nodes[interior] += rng.uniform(-frac, frac, (interior.size, 2)) * [HX, HY]
    return TriangleMesh(nodes, base.triangles.copy(), base.boundary_edges.copy(),
                        base.boundary_edge_tags.copy(), base.boundary_names)


MESH_KINDS = ["right", "left", "alternate", "perturbed"]


def make_mesh(kind: str) -> TriangleMesh:
    return perturbed_mesh() if kind == "perturbed" else rectangle_mesh(L, H, NX, NY, kind)


@pytest.fixture(params=MESH_KINDS)
def mesh(request):
    return make_mesh(request.param)


def test_perturbed_mesh_is_really_irregular():
    m, s = perturbed_mesh(), rectangle_mesh(L, H, NX, NY, "alternate")
    d = np.abs(m.nodes - s.nodes) / [HX, HY]            # displacement in cells, per axis
    interior = np.setdiff1d(np.arange(s.n_nodes), np.unique(s.boundary_edges))
    boundary = np.unique(s.boundary_edges)
    assert d[interior].min(axis=1).min() > 0.0 and d.max() < 0.2
    assert np.all(d[boundary] == 0.0)                   # walls stay straight
    assert np.ptp(m.areas) > 0.05 * m.areas.mean()      # cell areas are no longer all equal


def random_points_inside(n, rng, margin=0.0):
    return np.column_stack([rng.uniform(margin * L, (1 - margin) * L, n),
                            rng.uniform(margin * H, (1 - margin) * H, n)])


def points_in_cells(mesh, cells, rng):
    """A random point strictly inside each given cell, and its barycentric coordinates."""
    lam = rng.dirichlet([1.0, 1.0, 1.0], size=len(cells))
    p = np.einsum("ni,nik->nk", lam, mesh.nodes[mesh.triangles[cells]])
    return p, lam


def twin_min_bary(mesh, c, x, y):
    return naive.barycentric(mesh.nodes, mesh.triangles, c, x, y).min()


# ================================================================ locate

def test_locate_all_matches_brute_force(mesh):
    rng = np.random.default_rng(1)
    pos = random_points_inside(300, rng)
    cell = rng.integers(0, mesh.n_cells, pos.shape[0]).astype(np.int64)
    status = np.full(pos.shape[0], -7, dtype=np.int64)
    tag = np.full(pos.shape[0], -7, dtype=np.int64)
    locate_all(pos, cell, mesh.inverse_maps, mesh.neighbours, MAX_STEPS, status, tag)
    assert np.all(status == FOUND)
    assert np.all(tag == -1)
    for p in range(pos.shape[0]):
        truth = naive.containing_cells(mesh.nodes, mesh.triangles, *pos[p])
        assert truth, "the twin must find every point of the domain"
        assert cell[p] in truth


def test_walk_single_points_match_brute_force(mesh):
    rng = np.random.default_rng(2)
    pos = random_points_inside(40, rng)
    for p in range(pos.shape[0]):
        start = int(rng.integers(mesh.n_cells))
        c, s, t = walk(pos[p, 0], pos[p, 1], start, mesh.inverse_maps, mesh.neighbours, MAX_STEPS)
        assert (s, t) == (FOUND, -1)
        assert c in naive.containing_cells(mesh.nodes, mesh.triangles, *pos[p])


def edge_and_vertex_points(mesh, rng):
    tri = mesh.triangles
    pts = [mesh.nodes]                                       # every vertex, corners included
    for i in range(3):
        a, b = mesh.nodes[tri[:, (i + 1) % 3]], mesh.nodes[tri[:, (i + 2) % 3]]
        pts.append(0.5 * (a + b))                            # every edge midpoint
        t = rng.uniform(0.0, 1.0, (tri.shape[0], 1))
        pts.append(t * a + (1.0 - t) * b)                    # a random point on every edge
    return np.concatenate(pts)


def test_points_on_edges_and_vertices_are_found(mesh):
    rng = np.random.default_rng(3)
    pos = edge_and_vertex_points(mesh, rng)
    cell = rng.integers(0, mesh.n_cells, pos.shape[0]).astype(np.int64)
    status = np.empty(pos.shape[0], dtype=np.int64)
    tag = np.empty(pos.shape[0], dtype=np.int64)
    locate_all(pos, cell, mesh.inverse_maps, mesh.neighbours, MAX_STEPS, status, tag)
    assert np.all(status == FOUND)
    for p in range(pos.shape[0]):
        assert twin_min_bary(mesh, cell[p], *pos[p]) >= INSIDE


SIDES = {  # name: (point at fraction s along the side, pushed out by distance d)
    "bed": lambda s, d: (s * L, -d),
    "right": lambda s, d: (L + d, s * H),
    "top": lambda s, d: (s * L, H + d),
    "left": lambda s, d: (-d, s * H),
}


@pytest.mark.parametrize("side", list(SIDES))
def test_walk_reports_the_boundary_it_hits(mesh, side):
    rng = np.random.default_rng(4)
    want = mesh.tag(side)
    # away from the corners (s in [0.2, 0.8]) so only one side is nearest; d from just beyond
    # the kernel's EPS to a good fraction of a cell
    for d in (1e-9, 1e-4, 0.02, 0.1):
        for s in rng.uniform(0.2, 0.8, 8):
            x, y = SIDES[side](s, d)
            start = int(rng.integers(mesh.n_cells))
            c, st, t = walk(x, y, start, mesh.inverse_maps, mesh.neighbours, MAX_STEPS)
            assert st == HIT_BOUNDARY, (side, d, s, st)
            assert t == want
            assert (-1 - want) in mesh.neighbours[c]     # it stopped at a cell on that side
            assert not naive.containing_cells(mesh.nodes, mesh.triangles, x, y)
            # the point is beyond boundary edges of that cell only: no interior edge is left to
            # cross (-1e-9: clear of the 1e-12 threshold by far more than the round-off)
            lam = naive.barycentric(mesh.nodes, mesh.triangles, c, x, y)
            assert np.all(mesh.neighbours[c][lam < -1e-9] < 0), (side, d, lam)
            if d <= 1e-6:
                # ... and at the right one: the cell whose edge on that side has the point's
                # foot on it (the walk slides along the wall instead of stopping at the first
                # wall cell it meets, else a clamped particle would jump along the wall).
                # The foot may sit off the edge by O(d · cell aspect) ≤ 1e-5 at these d.
                i = int(np.flatnonzero(mesh.neighbours[c] == -1 - want)[0])
                e = mesh.nodes[mesh.triangles[c, [(i + 1) % 3, (i + 2) % 3]]]
                k = 0 if side in ("bed", "top") else 1       # coordinate along the side
                lo, hi = sorted(e[:, k])
                assert lo - 1e-5 <= (x, y)[k] <= hi + 1e-5, (side, d, (x, y), e)


def test_locate_all_reports_boundary_tags(mesh):
    rng = np.random.default_rng(5)
    pts, want = [], []
    for side, f in SIDES.items():
        for s in rng.uniform(0.2, 0.8, 5):
            pts.append(f(s, 0.01))
            want.append(mesh.tag(side))
    pos = np.array(pts)
    cell = rng.integers(0, mesh.n_cells, pos.shape[0]).astype(np.int64)
    status = np.empty(pos.shape[0], dtype=np.int64)
    tag = np.empty(pos.shape[0], dtype=np.int64)
    locate_all(pos, cell, mesh.inverse_maps, mesh.neighbours, MAX_STEPS, status, tag)
    assert np.all(status == HIT_BOUNDARY)
    np.testing.assert_array_equal(tag, want)


def test_brute_force_locate_matches_twin(mesh):
    rng = np.random.default_rng(6)
    inside = random_points_inside(60, rng)
    outside = np.column_stack([rng.uniform(-0.5, L + 0.5, 40), rng.uniform(-0.5, H + 0.5, 40)])
    outside = outside[(outside[:, 0] < 0) | (outside[:, 0] > L)
                      | (outside[:, 1] < 0) | (outside[:, 1] > H)]
    assert len(outside) > 5
    for x, y in inside:       # the first containing cell: the same index
        got = brute_force_locate(x, y, mesh.inverse_maps)
        assert (int(got[0]), bool(got[1])) == naive.brute_force_locate(
            mesh.nodes, mesh.triangles, x, y), (x, y)
    for x, y in outside:
        # outside, "closest" (largest smallest coordinate) can be a geometric tie that only
        # round-off breaks (two cells stacked along a wall give the same value), so compare the
        # value reached rather than the index; 1e-12 is ~1e4 × the coordinates' round-off
        c, found = brute_force_locate(x, y, mesh.inverse_maps)
        assert not found
        best = max(twin_min_bary(mesh, d, x, y) for d in range(mesh.n_cells))
        assert twin_min_bary(mesh, int(c), x, y) == pytest.approx(best, abs=1e-12)


# ================================================================ sub-element interpolant

def test_subelement_weights_partition_of_unity_and_non_negative():
    rng = np.random.default_rng(8)
    lam = rng.dirichlet([1.0, 1.0, 1.0], size=2000)
    lam = np.concatenate([lam, np.eye(3), [[1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0.0], [0, 0.3, 0.7]]])
    for l0, l1, l2 in lam:
        w = np.array(subelement_weights(l0, l1, l2))
        assert np.all(w >= 0.0)                      # exact: λ_j − min λ ≥ 0 in floating point
        assert abs(w.sum() - 1.0) <= 4e-16 * 4       # a sum of four terms, each rounded once
        i = int(np.argmin([l0, l1, l2]))
        assert w[1 + i] == 0.0                       # the vertex opposite the sub-triangle
    # the barycentre carries everything; a vertex carries everything
    assert subelement_weights(1 / 3, 1 / 3, 1 / 3)[0] == pytest.approx(1.0, abs=1e-15)
    assert subelement_weights(0.0, 1.0, 0.0) == (0.0, 0.0, 1.0, 0.0)


def test_interpolate_matches_subtriangle_twin(mesh):
    rng = np.random.default_rng(9)
    cu = rng.normal(size=(mesh.n_cells, 2))
    vu = rng.normal(size=(mesh.n_nodes, 2))
    cells = rng.integers(0, mesh.n_cells, 200)
    pos, _ = points_in_cells(mesh, cells, rng)
    for c, (x, y) in zip(cells, pos):
        lam = naive.barycentric(mesh.nodes, mesh.triangles, c, x, y)
        got = interpolate(int(c), lam[0], lam[1], lam[2], mesh.triangles, cu, vu)
        want = naive.subtriangle_interpolate(mesh.nodes, mesh.triangles, c, x, y, cu[c],
                                             vu[mesh.triangles[c]])
        np.testing.assert_allclose(got, want, rtol=0, atol=TOL)


def linear_field(p):
    p = np.atleast_2d(p)
    return np.column_stack([1.0 + 2.0 * p[:, 0] - 3.0 * p[:, 1],
                            -0.5 + 0.7 * p[:, 0] + 1.1 * p[:, 1]])


def test_interpolant_reproduces_linear_fields(mesh):
    rng = np.random.default_rng(10)
    cu = linear_field(mesh.centroids)
    vu = linear_field(mesh.nodes)
    cells = rng.integers(0, mesh.n_cells, 300)
    pos, _ = points_in_cells(mesh, cells, rng)
    pos = np.concatenate([pos, mesh.centroids, mesh.nodes[mesh.triangles[:, 0]]])
    cells = np.concatenate([cells, np.arange(mesh.n_cells), np.arange(mesh.n_cells)])
    out = np.empty_like(pos)
    interpolate_at_particles(pos, cells.astype(np.int64), mesh.inverse_maps, mesh.triangles,
                             cu, vu, out)
    # |f| ≤ ~7 on the domain: 1e-12 is still ~1e3 × round-off
    np.testing.assert_allclose(out, linear_field(pos), rtol=0, atol=TOL)


def test_interpolate_at_particles_matches_twin(mesh):
    rng = np.random.default_rng(11)
    cu = rng.normal(size=(mesh.n_cells, 2))
    vu = rng.normal(size=(mesh.n_nodes, 2))
    cells = rng.integers(0, mesh.n_cells, 200).astype(np.int64)
    pos, _ = points_in_cells(mesh, cells, rng)
    out = np.empty_like(pos)
    interpolate_at_particles(pos, cells, mesh.inverse_maps, mesh.triangles, cu, vu, out)
    for p in range(pos.shape[0]):
        c = cells[p]
        want = naive.subtriangle_interpolate(mesh.nodes, mesh.triangles, c, *pos[p], cu[c],
                                             vu[mesh.triangles[c]])
        np.testing.assert_allclose(out[p], want, rtol=0, atol=TOL)


# ================================================================ particle → mesh

def particle_sample(n, n_cells, rng, skip_every=4):
    """Random particles in a subset of the cells (every ``skip_every``-th cell stays empty),
    a water/air mix of densities and O(1) velocities."""
    allowed = np.array([c for c in range(n_cells) if c % skip_every != 1])
    cell = rng.choice(allowed, n).astype(np.int64)
    rho = np.where(rng.random(n) < 0.5, 1000.0, 1.0)
    u = rng.normal(size=(n, 2))
    return cell, rho, u


@pytest.mark.parametrize("nchunks", [1, 2, 3])
@pytest.mark.parametrize("mass_weighted", [False, True])
@pytest.mark.parametrize("n", [0, 2, 7, 500])
def test_p0_sums_matches_twin(nchunks, mass_weighted, n):
    rng = np.random.default_rng(12 + n)
    n_cells = 48
    cell, rho, u = particle_sample(n, n_cells, rng)
    got = p0_sums(cell, rho, u, n_cells, nchunks, mass_weighted)
    want = naive.p0_sums(cell, rho, u, n_cells, mass_weighted)
    assert got.shape == (n_cells, 5)
    np.testing.assert_array_equal(got[:, 0], want[:, 0])          # counts are exact integers
    if nchunks == 1:
        # one chunk adds in particle order, like the twin, in IEEE double with fastmath off:
        # the same operations in the same order give the same bits
        np.testing.assert_array_equal(got, want)
    else:
        # other chunkings re-associate the sums: |error| ≤ n ε max|term| ≈ 500 · 2e-16 · 4e3
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)
    again = p0_sums(cell, rho, u, n_cells, nchunks, mass_weighted)
    assert again.tobytes() == got.tobytes()                       # bit for bit, same nchunks


def test_p0_sums_weights_column():
    rng = np.random.default_rng(13)
    cell, rho, u = particle_sample(300, 20, rng)
    plain = p0_sums(cell, rho, u, 20, 2, False)
    mass = p0_sums(cell, rho, u, 20, 2, True)
    np.testing.assert_array_equal(plain[:, 2], plain[:, 0])      # Σ1 = count
    np.testing.assert_allclose(mass[:, 2], mass[:, 1], rtol=1e-14)  # Σρ
    np.testing.assert_allclose(mass[:, :2], plain[:, :2], rtol=1e-14)


@pytest.mark.parametrize("weighting", ["unweighted", "mass"])
def test_picflip_to_mesh_means_match_twin(weighting):
    m = rectangle_mesh(L, H, NX, NY, "alternate")
    rng = np.random.default_rng(14)
    cell, rho, u = particle_sample(400, m.n_cells, rng, skip_every=9)
    pos, _ = points_in_cells(m, cell, rng)
    parts = Particles(pos=pos, vel=u, rho=rho, phase=np.zeros(len(rho), np.int8), cell=cell,
                      area=0.01)
    f = PicFlip(pic_fraction=0.02, rho_fallback=1.0, weighting=weighting).to_mesh(parts, m)
    means = naive.p0_means(cell, rho, u, m.n_cells, weighting == "mass")
    for c, (r, uu) in means.items():
        assert f.rho[c] == pytest.approx(r, rel=1e-13)
        # cell means of O(1) values; the mass-weighted ones divide by Σρ: relative 1e-12
        np.testing.assert_allclose(f.u[c], uu, rtol=1e-12, atol=1e-12)
    empty = sorted(set(range(m.n_cells)) - set(means))
    assert f.n_empty == len(empty) > 0
    np.testing.assert_array_equal(f.count, [sum(cell == c) for c in range(m.n_cells)])


# ================================================================ mesh → particle

@pytest.mark.parametrize("alpha", [0.0, 0.02, 1.0])
def test_pic_flip_update_matches_twin(mesh, alpha):
    rng = np.random.default_rng(15)
    n = 150
    cells = rng.integers(0, mesh.n_cells, n).astype(np.int64)
    pos, _ = points_in_cells(mesh, cells, rng)
    u0 = rng.normal(size=(n, 2))
    cu_old, cu_new = rng.normal(size=(2, mesh.n_cells, 2))
    vu_old, vu_new = rng.normal(size=(2, mesh.n_nodes, 2))
    u = u0.copy()
    pic_flip_update(pos, cells, u, mesh.inverse_maps, mesh.triangles, cu_old, vu_old,
                    cu_new, vu_new, alpha)
    for p in range(n):
        c, (x, y) = cells[p], pos[p]
        tri = mesh.triangles[c]
        new = naive.subtriangle_interpolate(mesh.nodes, mesh.triangles, c, x, y, cu_new[c],
                                            vu_new[tri])
        old = naive.subtriangle_interpolate(mesh.nodes, mesh.triangles, c, x, y, cu_old[c],
                                            vu_old[tri])
        want = naive.pic_flip_update(u0[p], new, old, alpha)
        np.testing.assert_allclose(u[p], want, rtol=0, atol=TOL)
    if alpha == 1.0:     # pure PIC forgets the particle velocity
        out = np.empty_like(pos)
        interpolate_at_particles(pos, cells, mesh.inverse_maps, mesh.triangles, cu_new, vu_new,
                                 out)
        np.testing.assert_allclose(u, out, rtol=0, atol=TOL)


# ================================================================ advection

def rotation(p):
    p = np.atleast_2d(p)
    return np.column_stack([-(p[:, 1] - 0.5 * H), p[:, 0] - 0.5 * L])


def cellular(p):
    """u = (∂ψ/∂y, −∂ψ/∂x), ψ = sin(πx/L) sin(πy/H): divergence-free, no flow through walls."""
    p = np.atleast_2d(p)
    x, y = p[:, 0], p[:, 1]
    return np.column_stack([np.pi / H * np.sin(np.pi * x / L) * np.cos(np.pi * y / H),
                            -np.pi / L * np.cos(np.pi * x / L) * np.sin(np.pi * y / H)])


def run_advect(mesh, pos, field, dt, is_open=None, cu=None, vu=None):
    cu = field(mesh.centroids) if cu is None else cu
    vu = field(mesh.nodes) if vu is None else vu
    cu, vu = np.ascontiguousarray(cu), np.ascontiguousarray(vu)
    rng = np.random.default_rng(16)
    cell = rng.integers(0, mesh.n_cells, pos.shape[0]).astype(np.int64)   # walk fixes these
    status = np.full(pos.shape[0], -1, dtype=np.int64)
    tag = np.empty_like(status)
    locate_all(pos, cell, mesh.inverse_maps, mesh.neighbours, MAX_STEPS, status, tag)
    assert np.all(status == FOUND)
    if is_open is None:
        is_open = np.zeros(len(mesh.boundary_names), dtype=np.bool_)
    new = pos.copy()
    advect_rk3(new, cell, mesh.inverse_maps, mesh.neighbours, mesh.triangles, mesh.nodes,
               cu, vu, dt, is_open, status)
    return new, cell, status, cu, vu


@pytest.mark.parametrize("field", [rotation, cellular], ids=["rotation", "cellular"])
def test_advect_rk3_matches_twin(mesh, field):
    rng = np.random.default_rng(17)
    pos = random_points_inside(40, rng, margin=0.15)
    # |u| ≤ π/H ≈ 3.2 (cellular) or ≤ 1.1 (rotation): dt = 0.02 moves < 0.07, a fraction of the
    # 0.15 margin, so no stage point gets near a wall; it still crosses cells and sub-triangles
    dt = 0.02
    new, cell, status, cu, vu = run_advect(mesh, pos, field, dt)
    assert np.all(status == 0)

    def vel(x):
        return naive.velocity_at(mesh.nodes, mesh.triangles, x[0], x[1], cu, vu)

    for p in range(pos.shape[0]):
        want = naive.ralston_rk3(pos[p], dt, vel)
        np.testing.assert_allclose(new[p], want, rtol=0, atol=TOL)
        assert twin_min_bary(mesh, cell[p], *new[p]) >= INSIDE
    assert np.max(np.linalg.norm(new - pos, axis=1)) > 0.2 * dt    # it did move


def test_advect_rk3_shifted_matches_twin(mesh):
    """x ← RK3(x) + δ(x): the twin's Ralston step plus the displacement field read with the
    same interpolant at the start point (the model's particle shifting, folded in)."""
    from wavetank.particles.kernels.advect import advect_rk3_shifted
    rng = np.random.default_rng(23)
    pos = random_points_inside(40, rng, margin=0.15)
    dt = 0.02
    _, cell0, status, cu, vu = run_advect(mesh, pos, cellular, 0.0)   # cells of the start
    su = np.ascontiguousarray(0.01 * rotation(mesh.centroids))
    sv = np.ascontiguousarray(0.01 * rotation(mesh.nodes))
    new, cell = pos.copy(), cell0.copy()
    is_open = np.zeros(len(mesh.boundary_names), dtype=np.bool_)
    advect_rk3_shifted(new, cell, mesh.inverse_maps, mesh.neighbours, mesh.triangles,
                       mesh.nodes, cu, vu, dt, su, sv, is_open, status)
    assert np.all(status == 0)

    def vel(x):
        return naive.velocity_at(mesh.nodes, mesh.triangles, x[0], x[1], cu, vu)

    for p in range(pos.shape[0]):
        shift = naive.velocity_at(mesh.nodes, mesh.triangles, pos[p, 0], pos[p, 1], su, sv)
        want = naive.ralston_rk3(pos[p], dt, vel) + np.asarray(shift)
        np.testing.assert_allclose(new[p], want, rtol=0, atol=TOL)
        assert twin_min_bary(mesh, cell[p], *new[p]) >= INSIDE
    # with no shift it is advect_rk3 to the last bit
    plain, _, _, _, _ = run_advect(mesh, pos, cellular, dt)
    again, cell = pos.copy(), cell0.copy()
    advect_rk3_shifted(again, cell, mesh.inverse_maps, mesh.neighbours, mesh.triangles,
                       mesh.nodes, cu, vu, dt, 0.0 * su, 0.0 * sv, is_open, status)
    np.testing.assert_array_equal(again, plain)


def test_advect_rk3_rigid_rotation_is_third_order_accurate(mesh):
    """The interpolant reproduces the linear rotation field exactly, so the only error is the
    scheme's: for x' = A x, RK3 matches exp(dt A) to O(dt³), error ≈ dt⁴ |A⁴ x| / 24
    ≈ 1e-8 · 0.4 / 24 ≈ 2e-10 at dt = 0.01, r ≤ 0.4."""
    rng = np.random.default_rng(18)
    pos = random_points_inside(30, rng, margin=0.3)
    dt = 0.01
    new, _, status, _, _ = run_advect(mesh, pos, rotation, dt)
    assert np.all(status == 0)
    c = np.array([0.5 * L, 0.5 * H])
    r = pos - c
    ct, st = np.cos(dt), np.sin(dt)
    exact = c + np.column_stack([ct * r[:, 0] - st * r[:, 1], st * r[:, 0] + ct * r[:, 1]])
    err = np.linalg.norm(new - exact, axis=1)
    assert err.max() < 1e-9
    assert err.max() > 0.0


def uniform(v):
    return lambda p: np.tile(np.asarray(v, dtype=float), (np.atleast_2d(p).shape[0], 1))


@pytest.mark.parametrize("side,vel", [("bed", (0.0, -1.0)), ("right", (1.0, 0.0)),
                                      ("top", (0.0, 1.0)), ("left", (-1.0, 0.0))])
def test_advect_clamps_at_walls(mesh, side, vel):
    """A field that does NOT vanish normal to the wall pushes particles 0.09 beyond it:
    they end inside the domain, inside their cell, with status 2. Particles far from the wall
    move freely (status 0)."""
    rng = np.random.default_rng(19)
    s = rng.uniform(0.2, 0.8, 10)
    near = np.array([SIDES[side](si, -0.01) for si in s])     # 0.01 inside the wall
    far = np.array([SIDES[side](si, -0.4 * min(L, H)) for si in s])
    pos = np.concatenate([near, far])
    dt = 0.1
    new, cell, status, _, _ = run_advect(mesh, pos, uniform(vel), dt)
    np.testing.assert_array_equal(status, [2] * 10 + [0] * 10)
    assert np.all((new[:, 0] >= 0) & (new[:, 0] <= L) & (new[:, 1] >= 0) & (new[:, 1] <= H))
    for p in range(pos.shape[0]):
        assert twin_min_bary(mesh, cell[p], *new[p]) >= INSIDE
    # clamping pulls a particle back along the line to a vertex of its cell, so it lands near
    # where it would have gone: within overshoot (0.09) × cell aspect (≤ 1.4) + the way it came
    ballistic = near + dt * np.array(vel)
    assert np.max(np.linalg.norm(new[:10] - ballistic, axis=1)) < 0.25
    # the free particles moved by exactly dt·u (a uniform field is reproduced exactly)
    np.testing.assert_allclose(new[10:], far + dt * np.array(vel), rtol=0, atol=TOL)


def test_advect_open_top_marks_particles_gone(mesh):
    rng = np.random.default_rng(20)
    s = rng.uniform(0.2, 0.8, 10)
    near_top = np.column_stack([s * L, np.full(10, H - 0.01)])
    deep = np.column_stack([s * L, np.full(10, 0.3 * H)])
    pos = np.concatenate([near_top, deep])
    is_open = np.zeros(len(mesh.boundary_names), dtype=np.bool_)
    is_open[mesh.tag("top")] = True
    new, _, status, _, _ = run_advect(mesh, pos, uniform((0.0, 1.0)), 0.1, is_open=is_open)
    np.testing.assert_array_equal(status, [1] * 10 + [0] * 10)
    assert np.all(new[:10, 1] > H)                       # left through the top, not clamped
    # and the same push against a closed top clamps instead
    _, _, status_closed, _, _ = run_advect(mesh, pos, uniform((0.0, 1.0)), 0.1)
    np.testing.assert_array_equal(status_closed, [2] * 10 + [0] * 10)


# ================================================================ vertex values

def wall_nodes(mesh):
    """{node: set of side names} for boundary nodes."""
    out: dict[int, set] = {}
    for (a, b), t in zip(mesh.boundary_edges, mesh.boundary_edge_tags):
        for v in (int(a), int(b)):
            out.setdefault(v, set()).add(mesh.boundary_names[t])
    return out


NORMAL = {"bed": (0.0, -1.0), "right": (1.0, 0.0), "top": (0.0, 1.0), "left": (-1.0, 0.0)}


@pytest.mark.parametrize("kind", ["right", "left", "alternate"])
def test_vertex_average_reproduces_linear_fields_inside(kind):
    """On the structured meshes every interior vertex patch is point-symmetric, so the
    area-weighted mean of centroid values of a linear field is its value at the vertex."""
    m = rectangle_mesh(L, H, NX, NY, kind)
    va = VertexAverager(m, np.zeros(4, dtype=bool))
    vu = va(linear_field(m.centroids), np.zeros((4, 2)))
    interior = np.setdiff1d(np.arange(m.n_nodes), list(wall_nodes(m)))
    np.testing.assert_allclose(vu[interior], linear_field(m.nodes[interior]), rtol=0, atol=TOL)


def test_vertex_average_matches_twin_inside(mesh):
    rng = np.random.default_rng(21)
    cu = rng.normal(size=(mesh.n_cells, 2))
    va = VertexAverager(mesh, np.zeros(4, dtype=bool))
    vu = va(cu, np.zeros((4, 2)))
    want = naive.vertex_average(mesh.nodes, mesh.triangles, cu)
    interior = np.setdiff1d(np.arange(mesh.n_nodes), list(wall_nodes(mesh)))
    np.testing.assert_allclose(vu[interior], want[interior], rtol=0, atol=TOL)
    # constants survive on every mesh, walls aside
    vc = va(np.tile([0.3, -0.2], (mesh.n_cells, 1)), np.zeros((4, 2)))
    np.testing.assert_allclose(vc[interior], np.tile([0.3, -0.2], (interior.size, 1)), atol=TOL)


@pytest.mark.parametrize("top_open", [False, True])
def test_vertex_average_wall_conditions(mesh, top_open):
    rng = np.random.default_rng(22)
    cu = rng.normal(size=(mesh.n_cells, 2))
    is_open = np.zeros(4, dtype=bool)
    is_open[mesh.tag("top")] = top_open
    va = VertexAverager(mesh, is_open)
    wall_v = np.zeros((4, 2))
    wall_v[mesh.tag("left")] = (0.3, 0.7)      # a moving paddle; the others are fixed walls
    vu = va(cu, wall_v)
    avg = naive.vertex_average(mesh.nodes, mesh.triangles, cu)
    for v, sides in wall_nodes(mesh).items():
        walls = {s for s in sides if not (s == "top" and top_open)}
        for s in walls:       # the normal component is the wall's normal velocity
            n = np.array(NORMAL[s])
            assert vu[v] @ n == pytest.approx(wall_v[mesh.tag(s)] @ n, abs=TOL)
        if len(walls) == 1:   # the tangential component is left as averaged
            n = np.array(NORMAL[walls.pop()])
            tang = np.array([-n[1], n[0]])
            assert vu[v] @ tang == pytest.approx(avg[v] @ tang, abs=TOL)
        elif not walls:       # on the open top nothing is imposed
            np.testing.assert_allclose(vu[v], avg[v], atol=TOL)
    corners = {(0.0, 0.0): (0.3, 0.0), (L, 0.0): (0.0, 0.0)}
    if not top_open:
        corners.update({(0.0, H): (0.3, 0.0), (L, H): (0.0, 0.0)})
    for xy, want in corners.items():
        v = int(np.argmin(np.linalg.norm(mesh.nodes - xy, axis=1)))
        np.testing.assert_allclose(vu[v], want, rtol=0, atol=TOL)   # both components imposed


# ================================================================ the twins without numba

TWIN_SCRIPT = textwrap.dedent("""
    import sys
    import numpy as np
    import numba
    sys.path.insert(0, TESTS_DIR)
    import naive
    assert numba.config.DISABLE_JIT
    from wavetank.mesh import rectangle_mesh
    from wavetank.meshquery.locate import walk, locate_all, FOUND, HIT_BOUNDARY
    from wavetank.transfer.p2m_kernels import p0_sums
    assert not isinstance(p0_sums, numba.core.dispatcher.Dispatcher)   # plain Python now
    m = rectangle_mesh(1.0, 1.0, 3, 2, "alternate")
    rng = np.random.default_rng(0)
    for x, y in rng.uniform(0, 1, (15, 2)):
        c, s, t = walk(x, y, int(rng.integers(m.n_cells)), m.inverse_maps, m.neighbours, 1000)
        assert s == FOUND and c in naive.containing_cells(m.nodes, m.triangles, x, y), (x, y)
    outside = {"bed": lambda s, d: (s, -d), "right": lambda s, d: (1 + d, s),
               "top": lambda s, d: (s, 1 + d), "left": lambda s, d: (-d, s)}
    for side, f in outside.items():
        for s_ in (0.3, 0.5, 0.7):
            for d in (1e-6, 0.05, 0.2):
                x, y = f(s_, d)
                c, s, t = walk(x, y, int(rng.integers(m.n_cells)), m.inverse_maps,
                               m.neighbours, 1000)
                assert (s, t) == (HIT_BOUNDARY, m.tag(side)), (side, x, y, s, t)
                lam = naive.barycentric(m.nodes, m.triangles, c, x, y)
                assert np.all(m.neighbours[c][lam < -1e-9] < 0), (side, x, y, lam)
    pos = rng.uniform(0, 1, (10, 2))
    cell = np.zeros(10, dtype=np.int64)
    st = np.empty(10, dtype=np.int64); tg = np.empty(10, dtype=np.int64)
    locate_all(pos, cell, m.inverse_maps, m.neighbours, 1000, st, tg)
    assert (st == FOUND).all()
    cell = rng.integers(0, m.n_cells, 40).astype(np.int64)
    rho = np.where(rng.random(40) < 0.5, 1000.0, 1.0)
    u = rng.normal(size=(40, 2))
    for nchunks in (1, 3):
        for mw in (False, True):
            got = p0_sums(cell, rho, u, m.n_cells, nchunks, mw)
            want = naive.p0_sums(cell, rho, u, m.n_cells, mw)
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-10)
    print("TWINS-OK")
""")


def test_kernels_match_twins_with_jit_disabled():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    script = TWIN_SCRIPT.replace("TESTS_DIR", repr(str(Path(__file__).parent)))
    r = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert "TWINS-OK" in r.stdout


@pytest.mark.parametrize("n, n_cells", [(0, 1), (1, 1), (1000, 7), (50_000, 6400)])
def test_counting_sort_matches_stable_argsort(n, n_cells):
    # the slow obvious twin: numpy's stable sort (equal cells keep their particle order)
    from wavetank.particles.kernels.sort import cell_order

    cell = np.random.default_rng(n).integers(0, n_cells, n).astype(np.int64)
    np.testing.assert_array_equal(cell_order(cell, n_cells), np.argsort(cell, kind="stable"))


@pytest.mark.parametrize("shape, dtype", [((999,), np.int8), ((999,), np.int64),
                                          ((999, 2), np.float64)])
def test_gather_rows_matches_fancy_indexing(shape, dtype):
    from wavetank.particles.kernels.sort import gather_rows

    rng = np.random.default_rng(3)
    a = (rng.random(shape) * 100).astype(dtype)
    order = rng.permutation(shape[0])
    out = np.empty_like(a)
    gather_rows(a, order, out)
    np.testing.assert_array_equal(out, a[order])


def test_advect_rk3_shifted_carry_matches_twin(mesh):
    """The shifted advection that carries the velocity field: the same positions as
    ``advect_rk3_shifted``, and each velocity changed by the twin's ũ(x_new) − ũ(x_new − δ)
    (ũ the interpolant of the end-of-step field), so a particle shifted in a uniform flow
    keeps its velocity and one shifted in a shear takes the shear's difference."""
    from wavetank.particles.kernels.advect import advect_rk3_shifted, advect_rk3_shifted_carry
    rng = np.random.default_rng(29)
    pos = random_points_inside(40, rng, margin=0.15)
    dt = 0.02
    _, cell0, status, cu, vu = run_advect(mesh, pos, cellular, 0.0)
    su = np.ascontiguousarray(0.01 * rotation(mesh.centroids))
    sv = np.ascontiguousarray(0.01 * rotation(mesh.nodes))
    is_open = np.zeros(len(mesh.boundary_names), dtype=np.bool_)
    ref, cref = pos.copy(), cell0.copy()
    advect_rk3_shifted(ref, cref, mesh.inverse_maps, mesh.neighbours, mesh.triangles,
                       mesh.nodes, cu, vu, dt, su, sv, is_open, status)
    new, cell = pos.copy(), cell0.copy()
    vel0 = rng.normal(size=pos.shape)
    vel = vel0.copy()
    advect_rk3_shifted_carry(new, vel, cell, mesh.inverse_maps, mesh.neighbours,
                             mesh.triangles, mesh.nodes, cu, vu, dt, su, sv, is_open, status)
    assert np.all(status == 0)
    np.testing.assert_array_equal(new, ref)
    np.testing.assert_array_equal(cell, cref)
    for p in range(pos.shape[0]):
        shift = naive.velocity_at(mesh.nodes, mesh.triangles, pos[p, 0], pos[p, 1], su, sv)
        before = np.asarray(naive.velocity_at(mesh.nodes, mesh.triangles,
                                              *(new[p] - np.asarray(shift)), cu, vu))
        after = np.asarray(naive.velocity_at(mesh.nodes, mesh.triangles, *new[p], cu, vu))
        np.testing.assert_allclose(vel[p] - vel0[p], after - before, rtol=0, atol=TOL)
    assert np.max(np.abs(vel - vel0)) > 1e-4          # the field differs across the shifts
