"""The numba kernels of the mesh geometry and the P1 assembly against their slow twins, the
banded Cholesky against SuperLU, and the particle arrays' in-place remove / append / sort."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

import naive
from test_kernels import make_mesh, MESH_KINDS
from wavetank.fem import (PressureSolver, cell_gradient, load_grad_test, load_p0_test_p1,
                          stiffness_elements, vertex_mean)
from wavetank.fem.banded import BandedCholesky, BandOrdering
from wavetank.fem.pressure import banded_is_cheaper
from wavetank.mesh.structured import rectangle_mesh
from wavetank.particles import Particles

TOL = 1e-12


@pytest.fixture(params=MESH_KINDS)
def mesh(request):
    return make_mesh(request.param)


def test_cell_geometry_matches_twins(mesh):
    for c, t in enumerate(mesh.triangles):
        v = [mesh.nodes[k] for k in t]
        assert mesh.areas[c] == pytest.approx(naive.signed_area(*v), abs=TOL)
        np.testing.assert_allclose(mesh.centroids[c], np.mean(v, axis=0), atol=TOL)
        np.testing.assert_allclose(mesh.shape_gradients[c], naive.p1_gradients(*v), atol=1e-10)
        # the inverse map gives the barycentric coordinates of any point
        x, y = 0.2 * v[0] + 0.3 * v[1] + 0.5 * v[2]
        m = mesh.inverse_maps[c]
        l1 = m[2] * (x - m[0]) + m[3] * (y - m[1])
        l2 = m[4] * (x - m[0]) + m[5] * (y - m[1])
        np.testing.assert_allclose([1 - l1 - l2, l1, l2],
                                   naive.barycentric(mesh.nodes, mesh.triangles, c, x, y),
                                   atol=1e-10)


def test_geometry_follows_a_move_and_a_refused_move_keeps_the_old_one():
    m = rectangle_mesh(2.0, 1.0, 4, 2)
    a0 = m.areas.copy()
    nodes = m.nodes.copy()
    nodes[:, 0] *= 1.5
    m.moved(nodes)
    np.testing.assert_allclose(m.areas, 1.5 * a0, rtol=1e-14)
    bad = m.nodes.copy()
    bad[:, 0] *= -1.0                      # every cell inverted
    with pytest.raises(Exception, match="inverted"):
        m.moved(bad)
    np.testing.assert_allclose(m.areas, 1.5 * a0, rtol=1e-14)   # the caches were restored


def test_assembly_kernels_match_twins(mesh):
    rng = np.random.default_rng(3)
    K = PressureSolver(mesh, np.array([0])).pattern.assemble(
        stiffness_elements(mesh.areas, mesh.shape_gradients)).toarray()
    np.testing.assert_allclose(K, naive.dense_stiffness(mesh.nodes, mesh.triangles), atol=1e-10)
    v = rng.normal(size=(mesh.n_cells, 2))
    np.testing.assert_allclose(
        load_grad_test(mesh.areas, mesh.shape_gradients, v, mesh.triangles, mesh.n_nodes),
        naive.grad_test_load(mesh.nodes, mesh.triangles, v), atol=1e-10)
    np.testing.assert_allclose(load_p0_test_p1(mesh.areas, v, mesh.triangles, mesh.n_nodes),
                               naive.p1_load(mesh.nodes, mesh.triangles, v), atol=TOL)
    p = rng.normal(size=mesh.n_nodes)
    np.testing.assert_allclose(cell_gradient(p, mesh.triangles, mesh.shape_gradients),
                               naive.p1_cell_gradient(mesh.nodes, mesh.triangles, p), atol=1e-9)
    r = rng.normal(size=(mesh.n_nodes, 2))
    np.testing.assert_allclose(vertex_mean(r, mesh.triangles),
                               r[mesh.triangles].mean(axis=1), atol=TOL)


@pytest.mark.parametrize("nx,ny", [(40, 4), (12, 12)])
def test_banded_cholesky_matches_superlu(nx, ny):
    m = rectangle_mesh(10.0, 1.0, nx, ny)
    ps = PressureSolver(m, m.boundary_nodes("top"), method="banded")
    rho = np.where(m.centroids[:, 1] < 0.5, 1000.0, 1.0)
    K = ps.matrix(rho, 0.01)
    o = ps.ordering
    assert o.kd <= 2 * (min(nx, ny) + 2)        # RCM finds the narrow band of a flume
    b = np.random.default_rng(0).normal(size=m.n_nodes)
    b[ps.dirichlet] = 0.0
    x_band = BandedCholesky(o, K.data).solve(b)
    x_lu = spla.splu(K.tocsc()).solve(b)
    np.testing.assert_allclose(x_band, x_lu, rtol=1e-10, atol=1e-12 * np.abs(x_lu).max())
    B = np.stack([b, 2 * b], axis=1)            # several right-hand sides at once
    np.testing.assert_allclose(BandedCholesky(o, K.data).solve(B)[:, 1], 2 * x_band, rtol=1e-12)


def test_auto_picks_banded_for_a_flume_and_superlu_for_a_wide_square():
    flume = rectangle_mesh(15.0, 0.6, 500, 20)
    assert PressureSolver(flume, flume.boundary_nodes("top")).method == "banded"
    square = rectangle_mesh(1.0, 1.0, 200, 200)
    o = BandOrdering(*_pattern_rows_cols(square))
    assert not banded_is_cheaper(o)
    assert PressureSolver(square, square.boundary_nodes("top")).method == "superlu"
    with pytest.raises(ValueError, match="pressure_method"):
        PressureSolver(flume, flume.boundary_nodes("top"), method="cholmod")


def _pattern_rows_cols(mesh):
    ps = PressureSolver(mesh, np.array([0]), method="superlu")
    return ps.pattern.rows, ps.pattern.cols, mesh.n_nodes, ps.matrix(np.ones(mesh.n_cells), 1.0)


def _particles(n, seed=0):
    rng = np.random.default_rng(seed)
    return Particles(pos=rng.random((n, 2)), vel=rng.random((n, 2)), rho=np.arange(n, dtype=float),
                     phase=(np.arange(n) % 2).astype(np.int8),
                     cell=rng.integers(0, 50, n).astype(np.int64), area=1e-4)


def test_particles_keep_append_sort_preserve_the_set_of_particles():
    p = _particles(1000)
    rows = {float(r): (tuple(p.pos[i]), tuple(p.vel[i]), int(p.phase[i]), int(p.cell[i]))
            for i, r in enumerate(p.rho)}            # rho = the particle's id here
    mask = np.random.default_rng(1).random(1000) > 0.1
    p.keep(mask)
    assert p.n == mask.sum()
    assert set(p.rho.tolist()) == {float(i) for i in np.flatnonzero(mask)}
    base = p.pos.base
    p.append(pos=np.zeros((5, 2)), vel=np.ones((5, 2)), rho=np.arange(2000, 2005.0),
             phase=np.ones(5, np.int8), cell=np.zeros(5, np.int64))
    for _ in range(3):                               # later appends fit the spare capacity
        p.append(pos=np.zeros((2, 2)), vel=np.ones((2, 2)), rho=np.full(2, -1.0),
                 phase=np.ones(2, np.int8), cell=np.zeros(2, np.int64))
    assert p.pos.base is base                       # no reallocation: capacity was spare
    assert p.n == mask.sum() + 11
    for name in ("pos", "vel", "rho", "phase", "cell"):
        assert getattr(p, name).flags.c_contiguous and getattr(p, name).shape[0] == p.n
    p.sort_by_cell()
    assert np.all(np.diff(p.cell) >= 0)
    for i, r in enumerate(p.rho):
        if r in rows:
            assert (tuple(p.pos[i]), tuple(p.vel[i]), int(p.phase[i]), int(p.cell[i])) == rows[r]
    p.keep(p.rho >= 0)                               # drop the six −1 particles again
    assert p.n == mask.sum() + 5 and np.all(p.rho >= 0)


def test_keep_is_deterministic_and_writes_nothing_outside_the_particles():
    a, b = _particles(300), _particles(300)
    mask = np.arange(300) % 7 != 3
    a.keep(mask)
    b.keep(mask)
    np.testing.assert_array_equal(a.pos, b.pos)
    src = np.random.default_rng(5).random((100, 2))
    p = Particles(pos=src[::1][:50], vel=np.zeros((50, 2)), rho=np.zeros(50),
                  phase=np.zeros(50, np.int8), cell=np.zeros(50, np.int64), area=1.0)
    before = src.copy()
    p.keep(np.arange(50) % 2 == 0)                   # pos is a view of someone else's array
    np.testing.assert_array_equal(src, before)


def test_health_kernels_match_numpy():
    from wavetank.particles.kernels.health import fastest, first_non_finite
    rng = np.random.default_rng(4)
    v = rng.normal(size=(1000, 2))
    assert first_non_finite(v) == -1
    for bad in (np.nan, np.inf, -np.inf):
        w = v.copy()
        w[[417, 600], 1] = bad
        assert first_non_finite(w) == int(np.flatnonzero(~np.isfinite(w).all(axis=1))[0]) == 417
    v2, p = fastest(v)
    speeds = np.einsum("ij,ij->i", v, v)
    assert p == int(np.argmax(speeds)) and v2 == speeds.max()
    assert fastest(np.zeros((0, 2))) == (0.0, -1)
    assert fastest(np.zeros((3, 2)))[1] == 0                 # all at rest: any row, not -1


@pytest.mark.parametrize("kind", MESH_KINDS)
def test_mass_weighted_projection_keeps_a_uniform_field_and_equals_eq12_for_uniform_rho(kind):
    from wavetank.fem import GradientProjector
    mesh = make_mesh(kind)
    proj = GradientProjector(mesh)
    rng = np.random.default_rng(2)
    rho = np.where(rng.uniform(size=mesh.n_cells) < 0.5, 1000.0, 1.0)
    g = np.tile([0.0, -9.81], (mesh.n_cells, 1))
    # hydrostatic balance: (1/ρ)∇p = g in every cell whatever ρ is; the projection keeps it
    expected = np.tile([0.0, -9.81], (mesh.n_nodes, 1))
    np.testing.assert_allclose(proj.project(g, weight=rho), expected, atol=1e-9)
    v = rng.normal(size=(mesh.n_cells, 2))
    uniform = np.full(mesh.n_cells, 7.0)
    np.testing.assert_allclose(proj.project(v, weight=uniform), proj.project(v), atol=1e-10)


@pytest.mark.parametrize("kind", MESH_KINDS)
def test_weighted_mass_cg_matches_a_direct_solve_within_its_iteration_bound(kind):
    """The matrix-free Jacobi-CG of the ρ-weighted mass matrix against scipy's direct solve of
    the assembled matrix, with densities 1 and 1000 scattered at random (the worst case for the
    weights): same answer to round-off, in at most the 28 iterations that κ(D⁻¹M) ≤ 4 allows."""
    import scipy.sparse.linalg as spla
    from wavetank.fem import Pattern, mass_elements
    from wavetank.fem.mass_cg import weighted_mass_solve
    mesh = make_mesh(kind)
    rng = np.random.default_rng(8)
    rho = np.where(rng.uniform(size=mesh.n_cells) < 0.5, 1000.0, 1.0)
    b = rng.normal(size=(mesh.n_nodes, 2))
    x, its = weighted_mass_solve(rho, mesh.areas, mesh.triangles, b, 1e-13)
    M = Pattern(mesh.triangles, mesh.n_nodes).assemble(rho[:, None, None]
                                                       * mass_elements(mesh.areas))
    want = spla.spsolve(M.tocsc(), b)
    assert 0 < its <= 28
    np.testing.assert_allclose(x, want, rtol=0, atol=1e-10 * np.abs(want).max())
    # a folded cell (negative area) breaks the bound: reported, not looped on or returned
    areas = mesh.areas.copy()
    areas[: mesh.n_cells // 2] *= -1.0
    assert weighted_mass_solve(rho, areas, mesh.triangles, b, 1e-13)[1] == -1
