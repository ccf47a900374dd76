"""The structured rectangle mesh and the TriangleMesh invariants every kernel relies on."""
from __future__ import annotations

import numpy as np
import pytest

import naive
from wavetank.mesh import MeshError, TriangleMesh, rectangle_mesh

DIAGONALS = ["right", "left", "alternate", "crossed"]
SIZES = [(1, 1), (2, 3), (5, 4)]
L, H = 3.0, 1.5


@pytest.fixture(params=[(d, s) for d in DIAGONALS for s in SIZES],
                ids=lambda p: f"{p[0]}-{p[1][0]}x{p[1][1]}")
def case(request):
    diag, (nx, ny) = request.param
    return rectangle_mesh(L, H, nx, ny, diag), nx, ny


def test_counts_and_area(case, request):
    m, nx, ny = case
    per = 4 if request.node.callspec.params["case"][0] == "crossed" else 2   # four about a centre
    assert m.n_cells == per * nx * ny
    assert m.n_nodes == (nx + 1) * (ny + 1) + (nx * ny if per == 4 else 0)
    # a sum of per nx ny areas of size ~L H / (per nx ny): round-off ~1e-15 relative
    assert m.areas.sum() == pytest.approx(L * H, rel=1e-13)
    np.testing.assert_allclose(m.areas, L * H / (per * nx * ny), rtol=1e-12)


def _mirrored_cells(m, length):
    """The cells of ``m`` mirrored in x = length / 2, as sets of node coordinates."""
    key = lambda xy: (round(xy[0], 9), round(xy[1], 9))
    cells = {frozenset(key(m.nodes[n]) for n in t) for t in m.triangles}
    mirror = {frozenset(key((length - m.nodes[n][0], m.nodes[n][1])) for n in t)
              for t in m.triangles}
    return cells, mirror


@pytest.mark.parametrize("diagonal, nx, symmetric", [
    ("right", 4, False), ("left", 4, False), ("alternate", 4, True), ("alternate", 3, False),
    ("crossed", 4, True), ("crossed", 3, True)])
def test_which_meshes_are_their_own_mirror_image(diagonal, nx, symmetric):
    """A wave train sees the same mesh travelling either way only on a mirror-symmetric mesh
    (the "right" one grows a kd = 2 train 3% per wavelength and the "left" one damps it 5%,
    wave_trains_sweep.json): "crossed" always is, "alternate" with an even nx."""
    cells, mirror = _mirrored_cells(rectangle_mesh(L, H, nx, 3, diagonal), L)
    assert (cells == mirror) is symmetric


def test_all_cells_counter_clockwise(case):
    m, _, _ = case
    twin = np.array([naive.signed_area(*m.nodes[t]) for t in m.triangles])
    assert np.all(twin > 0)
    np.testing.assert_allclose(m.signed_areas(), twin, rtol=1e-12)


def test_every_node_is_used_and_cells_are_distinct(case):
    m, _, _ = case
    assert set(m.triangles.ravel().tolist()) == set(range(m.n_nodes))
    assert len({tuple(sorted(t)) for t in m.triangles.tolist()}) == m.n_cells


def test_neighbours_are_symmetric_and_share_the_opposite_edge(case):
    m, _, _ = case
    nb, tri = m.neighbours, m.triangles
    for c in range(m.n_cells):
        for i in range(3):
            edge = {int(tri[c, (i + 1) % 3]), int(tri[c, (i + 2) % 3])}
            d = int(nb[c, i])
            if d >= 0:
                assert d != c
                assert c in nb[d].tolist()
                j = nb[d].tolist().index(c)
                assert {int(tri[d, (j + 1) % 3]), int(tri[d, (j + 2) % 3])} == edge
            else:
                tag = -1 - d
                assert 0 <= tag < len(m.boundary_names)
    # interior edges counted twice + boundary edges once = 3 nc
    assert np.count_nonzero(nb >= 0) + len(m.boundary_edges) == 3 * m.n_cells
    assert np.count_nonzero(nb < 0) == len(m.boundary_edges)


SIDE = {  # name: (test on the edge's two end points, outward normal)
    "bed": (lambda p: np.all(p[:, 1] == 0.0), (0.0, -1.0)),
    "right": (lambda p: np.all(p[:, 0] == L), (1.0, 0.0)),
    "top": (lambda p: np.all(p[:, 1] == H), (0.0, 1.0)),
    "left": (lambda p: np.all(p[:, 0] == 0.0), (-1.0, 0.0)),
}


def test_boundary_edges_tagged_and_normals_outward(case):
    m, nx, ny = case
    assert m.boundary_names == ("bed", "right", "top", "left")
    normals = m.boundary_edge_normals()
    counts = {name: 0 for name in SIDE}
    for e, t, n in zip(m.boundary_edges, m.boundary_edge_tags, normals):
        name = m.boundary_names[t]
        on_side, normal = SIDE[name]
        assert on_side(m.nodes[e]), (name, m.nodes[e])
        np.testing.assert_allclose(n, normal, atol=1e-14)
        counts[name] += 1
    assert counts == {"bed": nx, "right": ny, "top": nx, "left": ny}
    # the neighbour codes name the same sides: each cell's boundary edge lies on its tag's side
    nb, tri = m.neighbours, m.triangles
    for c, i in zip(*np.nonzero(nb < 0)):
        name = m.boundary_names[-1 - nb[c, i]]
        pts = m.nodes[[tri[c, (i + 1) % 3], tri[c, (i + 2) % 3]]]
        assert SIDE[name][0](pts)
    # boundary_nodes gives every node of the side
    for name, (on_side, _) in SIDE.items():
        got = m.boundary_nodes(name)
        want = [v for v in range(m.n_nodes) if on_side(m.nodes[[v]])]
        np.testing.assert_array_equal(np.sort(got), want)


def test_normals_outward_on_a_skewed_boundary():
    """Outward orientation is decided from the adjacent cell, not from the side's name: move the
    top-right corner so the right wall leans, and the normal must still point out."""
    m = rectangle_mesh(L, H, 3, 2, "alternate")
    nodes = m.nodes.copy()
    corner = int(np.argmin(np.linalg.norm(nodes - (L, H), axis=1)))
    nodes[corner] += (0.5, 0.0)
    m.moved(nodes)
    for e, n in zip(m.boundary_edges, m.boundary_edge_normals()):
        mid = m.nodes[e].mean(axis=0)
        centre = np.array([0.5 * L, 0.5 * H])
        assert n @ (mid - centre) > 0
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-14)


def test_node_cells_lists_the_cells_around_each_node(case):
    m, _, _ = case
    off, cells = m.node_cells
    for v in range(m.n_nodes):
        got = sorted(cells[off[v]:off[v + 1]].tolist())
        want = [c for c in range(m.n_cells) if v in m.triangles[c]]
        assert got == want


def test_shape_gradients_match_twin(case):
    m, _, _ = case
    for c in range(m.n_cells):
        want = naive.p1_gradients(*m.nodes[m.triangles[c]])
        np.testing.assert_allclose(m.shape_gradients[c], want, rtol=1e-12, atol=1e-12)


def test_inverting_move_raises_and_leaves_the_mesh_alone():
    m = rectangle_mesh(2.0, 1.0, 2, 2, "right")
    before_nodes = m.nodes.copy()
    before_areas = m.areas.copy()
    centre = int(np.argmin(np.linalg.norm(m.nodes - (1.0, 0.5), axis=1)))
    bad = m.nodes.copy()
    bad[centre] = (2.5, 0.5)            # past the right wall: cells on the left turn over
    twin = np.array([naive.signed_area(*bad[t]) for t in m.triangles])
    first = int(np.flatnonzero(twin <= 0)[0])
    with pytest.raises(MeshError, match=rf"\bcell {first}\b"):
        m.moved(bad)
    np.testing.assert_array_equal(m.nodes, before_nodes)
    np.testing.assert_array_equal(m.areas, before_areas)
    # and the mesh can still be moved properly afterwards, caches refreshed
    ok = before_nodes.copy()
    ok[centre] = (1.2, 0.6)
    m.moved(ok)
    np.testing.assert_array_equal(m.nodes, ok)
    assert m.areas.sum() == pytest.approx(2.0, rel=1e-13)
    np.testing.assert_allclose(m.centroids, ok[m.triangles].mean(axis=1))


def test_degenerate_move_raises():
    m = rectangle_mesh(1.0, 1.0, 1, 1, "right")
    bad = m.nodes.copy()
    bad[3] = bad[0]                     # a zero-area cell is as unusable as an inverted one
    with pytest.raises(MeshError, match="cell"):
        m.moved(bad)
    np.testing.assert_array_equal(m.nodes, rectangle_mesh(1.0, 1.0, 1, 1).nodes)


def test_clockwise_cells_rejected_at_construction():
    m = rectangle_mesh(1.0, 1.0, 2, 1, "right")
    tri = m.triangles.copy()
    tri[1] = tri[1, ::-1]
    with pytest.raises(MeshError, match=r"\bcell 1\b"):
        TriangleMesh(m.nodes, tri, m.boundary_edges, m.boundary_edge_tags, m.boundary_names)


def test_untagged_boundary_edge_is_an_error():
    m = rectangle_mesh(1.0, 1.0, 2, 1, "right")
    keep = m.boundary_edge_tags != m.tag("top")
    bad = TriangleMesh(m.nodes, m.triangles, m.boundary_edges[keep], m.boundary_edge_tags[keep],
                       m.boundary_names)
    with pytest.raises(MeshError, match="without a boundary tag"):
        bad.neighbours


def test_moved_does_not_alias_the_callers_array():
    m = rectangle_mesh(2.0, 1.0, 2, 2, "right")
    buf = m.nodes.copy()
    buf[4] = (1.1, 0.5)
    m.moved(buf)
    buf[4] = (2.5, 0.5)                 # the caller reuses its buffer for the next motion
    assert np.all(m.signed_areas() > 0), "the mesh is inverted without any MeshError"


# ---- a structured mesh refined about the still-water line ---------------------------------
def test_graded_rows_put_the_still_water_line_on_a_row_of_fine_rows():
    from wavetank.mesh.structured import graded_rows

    ys = graded_rows(0.7, 28, 0.5, 0.0125, 0.045)       # band rounded up to 4 rows = 0.05 m
    h = np.diff(ys)
    assert ys[0] == 0.0 and abs(ys[-1] - 0.7) < 1e-15 and np.all(h > 0)
    assert np.min(np.abs(ys - 0.5)) < 1e-12                       # the line is a row of nodes
    fine = np.abs(h - 0.0125) < 1e-12
    centres = 0.5 * (ys[1:] + ys[:-1])
    assert fine.sum() == 8 and np.all(np.abs(centres[fine] - 0.5) < 0.05)
    np.testing.assert_allclose(h[~fine], 0.025, rtol=1e-12)      # 0.45 / 18, 0.15 / 6
    m = rectangle_mesh(2.0, 0.7, 10, 28, ys=ys)
    assert m.triangles.shape[0] == 2 * 10 * 32
    np.testing.assert_allclose(m.areas.sum(), 2.0 * 0.7, rtol=1e-12)
    assert np.all(m.areas > 0)


def test_graded_rows_refuse_a_band_that_reaches_the_top():
    from wavetank.mesh.structured import graded_rows

    with pytest.raises(MeshError, match="use a smaller mesh.surface_band"):
        graded_rows(0.7, 28, 0.5, 0.0125, 0.2)


def test_a_case_builds_the_graded_mesh_and_checks_its_keys():
    from wavetank.build import build_mesh
    from wavetank.case import CaseError, load_case
    from pathlib import Path

    path = Path(__file__).parents[1] / "cases" / "regular_deep.toml"
    # the rows of the former 1× resolution (0.025 m), refined to 0.0125 m near the surface
    c = load_case(path, ["mesh.ny=28", "mesh.size_surface=0.0125", "mesh.surface_band=0.05"])
    ys = np.unique(build_mesh(c).nodes[:, 1])
    assert ys.size - 1 == 32 and np.min(np.abs(ys - c.initial.depth)) < 1e-12
    with pytest.raises(CaseError, match="mesh.size_surface = 0.03 is coarser than the rows"):
        load_case(path, ["mesh.size_surface=0.03"])
    with pytest.raises(CaseError, match="mesh.surface_band = 0.05 needs mesh.size_surface"):
        load_case(path, ["mesh.surface_band=0.05"])
    with pytest.raises(CaseError, match="mesh.size = 0.03 is only used with mesh.kind = 'gmsh'"):
        load_case(path, ["mesh.size=0.03"])
    with pytest.raises(CaseError, match="particles.spacing = 0.005 is coarser"):
        load_case(path, ["mesh.size_surface=0.004"])


def test_a_crossed_mesh_needs_enough_particles_per_triangle():
    from wavetank.build import build_mesh
    from wavetank.case import CaseError, load_case

    # 20 x 10 rectangles of 0.1 x 0.1 m: 0.0025 m² per triangle, 0.02 m particles: 6.25 each
    base = ["domain.length=2", "domain.height=1", "initial.depth=0.5", "initial.amplitude=0.05",
            "gauges.x=[0.0, 1.0]",
            "mesh.nx=20", "mesh.ny=10", "mesh.diagonal='crossed'"]
    c = load_case(None, base + ["particles.spacing=0.02"])
    assert build_mesh(c).n_cells == 4 * 20 * 10
    with pytest.raises(CaseError, match=r"seeds 4 particles per triangle; the crossed mesh "
                                        r"needs 6 or more .* use particles\.spacing ≤ 0\.02041"):
        load_case(None, base + ["particles.spacing=0.025"])
