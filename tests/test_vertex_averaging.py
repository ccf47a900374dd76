"""The cell → vertex averaging's geometric weights ('area', 'moments'), and why 'moments'.

On a structured mesh whose rectangles are all split along the same diagonal, the centroids
of the six cells about an interior vertex have the cross moment Σ A δx δy = (dx dy / 9) ΣA
(right diagonals; minus that on left ones). The area mean of centroid values is then biased by
(dx dy / 9) ∂²u/∂x∂y, which for a potential flow turns the velocity vector by k² dx dy / 9;
``validation/direction_bias.py`` measures what that does to a wave. 'moments' removes the
first moments and the cross moment."""
from __future__ import annotations

import numpy as np
import pytest

import naive
from wavetank.mesh import TriangleMesh, rectangle_mesh
from wavetank.transfer import VertexAverager
from wavetank.transfer.vertex_values import averaging_weights

L, H, NX, NY = 2.0, 1.0, 8, 5


def interior(mesh):
    inner = np.ones(mesh.n_nodes, bool)
    inner[mesh.boundary_edges.ravel()] = False
    return np.flatnonzero(inner)


def moments(mesh, W):
    """Per vertex: Σ w, Σ w δx, Σ w δy, Σ w δx δy, Σ w δx², Σ w δy² (rows normalised)."""
    W = W.tocoo()
    d = mesh.centroids[W.col] - mesh.nodes[W.row]
    f = np.stack([np.ones_like(W.data), d[:, 0], d[:, 1], d[:, 0] * d[:, 1], d[:, 0] ** 2,
                  d[:, 1] ** 2], axis=1)
    out = np.zeros((mesh.n_nodes, 6))
    for j in range(6):
        out[:, j] = np.bincount(W.row, weights=W.data * f[:, j], minlength=mesh.n_nodes)
    return out / out[:, :1]


def jittered(seed=3, amount=0.1):
    m = rectangle_mesh(L, H, NX, NY, "right")
    rng = np.random.default_rng(seed)
    nodes = m.nodes.copy()
    inner = interior(m)
    nodes[inner] += rng.uniform(-amount, amount, (inner.size, 2)) * [L / NX, H / NY]
    return TriangleMesh(nodes, m.triangles, m.boundary_edges, m.boundary_edge_tags,
                        m.boundary_names)


@pytest.mark.parametrize("diagonal", ["right", "left"])
def test_area_weights_have_the_diagonal_cross_moment(diagonal):
    """The cause, checked: the area mean's cross moment is ± dx dy / 9 at every interior
    vertex, of the diagonal's sign, and its first moments vanish."""
    m = rectangle_mesh(L, H, NX, NY, diagonal)
    mo = moments(m, averaging_weights(m, "area"))[interior(m)]
    dx, dy = L / NX, H / NY
    sign = 1.0 if diagonal == "right" else -1.0
    np.testing.assert_allclose(mo[:, 3], sign * dx * dy / 9, rtol=1e-12)
    np.testing.assert_allclose(mo[:, 1:3], 0.0, atol=1e-14)


@pytest.mark.parametrize("diagonal", ["right", "left", "alternate", "crossed"])
def test_moment_weights_remove_first_and_cross_moments(diagonal):
    m = rectangle_mesh(L, H, NX, NY, diagonal)
    W = averaging_weights(m, "moments")
    assert W.data.min() > 0.0
    mo = moments(m, W)[interior(m)]
    scale = (L / NX) * (H / NY)
    np.testing.assert_allclose(mo[:, 1:3] / np.sqrt(scale), 0.0, atol=1e-12)
    np.testing.assert_allclose(mo[:, 3] / scale, 0.0, atol=1e-12)
    # the right mesh: the two cells off the diagonal take 4 times the weight of the other four
    if diagonal == "right":
        v = interior(m)[0]
        row = np.sort(W.getrow(v).data)
        np.testing.assert_allclose(row / row[0], [1, 1, 1, 1, 4, 4], rtol=1e-12)


@pytest.mark.parametrize("which", ["right", "jittered"])
def test_moment_weights_match_twin(which):
    m = rectangle_mesh(L, H, NX, NY, "right") if which == "right" else jittered()
    W = averaging_weights(m, "moments").tocsr()
    want = naive.moment_vertex_weights(m.nodes, m.triangles)
    for v, cells in want.items():
        row = W.getrow(v)
        got = dict(zip(row.indices.tolist(), row.data.tolist()))
        assert set(got) == set(cells)
        for c, w in cells.items():
            assert got[c] == pytest.approx(w, rel=1e-9, abs=1e-14)


def test_boundary_vertices_keep_area_weights():
    m = jittered(amount=0.3)
    Wa = averaging_weights(m, "area").tocsr()
    Wm = averaging_weights(m, "moments").tocsr()
    bnd = np.unique(m.boundary_edges)
    np.testing.assert_array_equal(Wa[bnd].toarray(), Wm[bnd].toarray())


@pytest.mark.parametrize("averaging", ["area", "moments"])
def test_averaging_reproduces_linear_fields_inside(averaging):
    """Exact for linear fields at interior vertices, on a jittered mesh too (there only with
    'moments': the area mean's first moment is no longer zero)."""
    m = jittered()
    av = VertexAverager(m, np.zeros(4, bool), averaging)
    f = lambda x: np.stack([0.3 + 1.2 * x[:, 0] - 0.7 * x[:, 1], -0.4 + 0.5 * x[:, 0]], 1)
    vu = av(f(m.centroids), np.zeros((4, 2)))
    err = np.abs(vu - f(m.nodes))[interior(m)].max()
    if averaging == "moments":
        assert err < 1e-12
    else:
        assert err > 1e-3          # the jitter's first moments: the reason for the twin test


@pytest.mark.parametrize("diagonal", ["right", "left"])
def test_wave_velocity_is_not_turned(diagonal):
    """Vertex values of a potential wave u = (cosh ky cos kx, sinh ky sin kx) from its
    centroid values: the area mean turns it by k² dx dy / 9 (to 10%; the sign of the
    diagonal), the moment mean by under 2% of that."""
    k = 2.0 * np.pi / L
    m = rectangle_mesh(L, H, 40, 25, diagonal)
    f = lambda x: np.stack([np.cosh(k * x[:, 1]) * np.cos(k * x[:, 0]),
                            np.sinh(k * x[:, 1]) * np.sin(k * x[:, 0])], 1)
    inner = interior(m)
    ex = f(m.nodes[inner])
    ze = ex[:, 0] + 1j * ex[:, 1]
    want = k * k * (L / 40) * (H / 25) / 9 * (1.0 if diagonal == "right" else -1.0)
    turn = {}
    for averaging in ("area", "moments"):
        vu = VertexAverager(m, np.zeros(4, bool), averaging)(f(m.centroids), np.zeros((4, 2)))
        z = vu[inner, 0] + 1j * vu[inner, 1]
        turn[averaging] = np.angle(np.sum(z * np.conj(ze)) / np.sum(np.abs(ze) ** 2))
    assert turn["area"] == pytest.approx(want, rel=0.1)
    assert abs(turn["moments"]) < 0.02 * abs(want)


def test_distorted_patches_fall_back_to_area_weights():
    """Where the smallest change would make a weight non-positive (strong jitter), the vertex
    keeps its area weights: every weight stays positive."""
    m = jittered(amount=0.3)
    Wa = averaging_weights(m, "area").tocsr()
    Wm = averaging_weights(m, "moments").tocsr()
    assert Wm.data.min() > 0.0
    kept = [v for v in interior(m) if np.array_equal(Wa[v].toarray(), Wm[v].toarray())]
    assert 0 < len(kept) < interior(m).size


def test_stretched_mesh_keeps_moment_factors():
    """A piston's stretch scales x: refreshing with the kept factors w / A gives the weights
    solved afresh on the stretched mesh (a uniform stretch of the whole patch)."""
    m = rectangle_mesh(L, H, NX, NY, "right")
    av = VertexAverager(m, np.zeros(4, bool), "moments")
    nodes = m.nodes.copy()
    nodes[:, 0] = 0.3 + nodes[:, 0] * (L - 0.3) / L
    m.moved(nodes)
    av.refresh_geometry(constraints=False)
    fresh = VertexAverager(m, np.zeros(4, bool), "moments")
    np.testing.assert_allclose(av.matrix.toarray(), fresh.matrix.toarray(), rtol=1e-10,
                               atol=1e-14)


def test_mass_weighting_uses_the_geometric_weights():
    """cell_rho given: Σ ρ w u / Σ ρ w with the same geometric weights; equal densities give
    the plain average."""
    m = jittered()
    rng = np.random.default_rng(5)
    cu = rng.normal(size=(m.n_cells, 2))
    av = VertexAverager(m, np.ones(4, bool), "moments")
    np.testing.assert_allclose(av(cu, np.zeros((4, 2)), np.full(m.n_cells, 7.0)),
                               av(cu, np.zeros((4, 2))), rtol=1e-12, atol=1e-13)
    rho = rng.uniform(1, 1000, m.n_cells)
    W = averaging_weights(m, "moments")
    want = (W @ (rho[:, None] * cu)) / (W @ rho)[:, None]
    np.testing.assert_allclose(av(cu, np.zeros((4, 2)), rho), want, rtol=1e-12)


def test_unknown_averaging_is_refused():
    m = rectangle_mesh(L, H, NX, NY)
    with pytest.raises(ValueError, match="vertex_averaging = 'volume'"):
        VertexAverager(m, np.zeros(4, bool), "volume")


def test_moments_inside_switches_by_phase():
    """'moments_inside': the moment weights at vertices whose cells are all water or all air,
    the area weights at a vertex with any cell of the surface (0.01 ≤ φ ≤ 0.99)."""
    m = rectangle_mesh(L, H, NX, NY, "right")
    av = VertexAverager(m, np.zeros(4, bool), "moments_inside")
    Wa = VertexAverager(m, np.zeros(4, bool), "area").matrix.toarray()
    Wm = VertexAverager(m, np.zeros(4, bool), "moments").matrix.toarray()
    phi = (m.centroids[:, 1] < 0.5).astype(float)        # water below, air above
    phi[np.abs(m.centroids[:, 1] - 0.5) < 0.5 * H / NY] = 0.5   # the row 0.4–0.6: mixed
    av.update_phase(phi)
    got = av.matrix.toarray()
    tri = m.triangles
    for v in interior(m):
        cells = np.flatnonzero((tri == v).any(axis=1))
        pure = phi[cells].min() > 0.99 or phi[cells].max() < 0.01
        np.testing.assert_allclose(got[v], (Wm if pure else Wa)[v], rtol=1e-12, atol=1e-15)
    assert not np.allclose(Wm[interior(m)], Wa[interior(m)])   # the two choices differ
    np.testing.assert_allclose(av.matrix_T.toarray(), got.T, rtol=0, atol=0)
    np.testing.assert_allclose(got.sum(axis=1), 1.0, rtol=1e-12)
