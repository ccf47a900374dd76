"""Issue #6, item 6: property tests (hypothesis) of the kernels the solver trusts most.

* point location: on random structured meshes (each diagonal choice), and on the same meshes
  with the interior nodes moved at random, ``walk``/``locate_all``/``brute_force_locate`` find
  a cell that contains the point, from any start cell, for random points, points exactly on
  edges (interior and wall edges) and vertices (corners included); points outside are never
  "found";
* the sub-element interpolant is a partition of unity and reproduces linear fields;
* the P0 projection conserves mass and momentum, for both weightings.

Containment is judged by ``naive.barycentric`` (``numpy.linalg.solve``, sharing no code with
the kernels) with twice the kernels' own tolerance: every coordinate ≥ -2e-12. Barycentric
coordinates are dimensionless, so this is relative to the cell's size. Twice, because the two
computations round differently: hypothesis found a point on a vertex of a 0.5 × 5 cell that
the kernel puts at λ = -0.99e-12 (inside) and the twin at -1.00013e-12.
"""
from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import naive
from wavetank.mesh import TriangleMesh, rectangle_mesh
from wavetank.particles import Particles
from wavetank.meshquery.locate import (
    FOUND,
    HIT_BOUNDARY,
    brute_force_locate,
    locate_all,
    walk,
)
from wavetank.transfer import PicFlip, interpolate, subelement_weights

MAX_STEPS = 10_000
INSIDE = -2e-12
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------- meshes

@st.composite
def meshes(draw, perturbed=None):
    """A structured mesh of 1..7 × 1..5 cells on [0, L] × [0, H] with a random diagonal
    choice; ``perturbed`` (or a coin): every interior node moved by up to 0.3 of its cell, in a
    random direction. In cell-scaled coordinates that is a disk of radius 0.3, which keeps every
    triangle of every diagonal choice valid: the smallest doubled area reachable is 0.146 of the
    cell's (the worst case over three vertices moving adversarially), so none can invert;
    ``TriangleMesh`` checks it anyway. (Moving each coordinate by up to 0.3 independently would
    not be safe: beyond 0.25 per axis a cell can turn inside out.)"""
    nx = draw(st.integers(1, 7))
    ny = draw(st.integers(1, 5))
    L = draw(st.floats(0.1, 50.0))
    H = draw(st.floats(0.1, 20.0))
    diagonal = draw(st.sampled_from(["right", "left", "alternate"]))
    base = rectangle_mesh(L, H, nx, ny, diagonal)
    if perturbed is None:
        perturbed = draw(st.booleans())
    if not perturbed:
        return base
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    nodes = base.nodes.copy()
    interior = np.setdiff1d(np.arange(base.n_nodes), np.unique(base.boundary_edges))
    r = 0.3 * np.sqrt(rng.uniform(0.0, 1.0, interior.size))
    th = rng.uniform(0.0, 2 * np.pi, interior.size)
    nodes[interior] += np.column_stack([r * np.cos(th) * L / nx, r * np.sin(th) * H / ny])
    return TriangleMesh(nodes, base.triangles.copy(), base.boundary_edges.copy(),
                        base.boundary_edge_tags.copy(), base.boundary_names)


def extent(mesh):
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    return lo, hi


@st.composite
def points_on(draw, mesh, n):
    """n points of the closed domain: random interior points, points on random edges (as
    t a + (1 − t) b, t drawn, endpoints and midpoint included) and vertices, in a random mix."""
    lo, hi = extent(mesh)
    unit = st.floats(0.0, 1.0)
    out = []
    for _ in range(n):
        kind = draw(st.sampled_from(["inside", "edge", "vertex"]))
        if kind == "inside":
            s, t = draw(unit), draw(unit)
            out.append(lo + np.array([s, t]) * (hi - lo))
        elif kind == "edge":
            c = draw(st.integers(0, mesh.n_cells - 1))
            i = draw(st.integers(0, 2))
            t = draw(st.one_of(st.sampled_from([0.0, 0.5, 1.0]), unit))
            a = mesh.nodes[mesh.triangles[c, i]]
            b = mesh.nodes[mesh.triangles[c, (i + 1) % 3]]
            out.append(t * a + (1.0 - t) * b)
        else:
            out.append(mesh.nodes[draw(st.integers(0, mesh.n_nodes - 1))].copy())
    return np.array(out)


def contains(mesh, c, x, y) -> bool:
    return naive.barycentric(mesh.nodes, mesh.triangles, int(c), x, y).min() >= INSIDE


def check_found(mesh, pos, cells, status):
    for p in range(pos.shape[0]):
        assert status[p] == FOUND, (pos[p], status[p])
        assert contains(mesh, cells[p], *pos[p]), (
            pos[p], cells[p], naive.barycentric(mesh.nodes, mesh.triangles, cells[p], *pos[p]))


# ---------------------------------------------------------------- locate

@settings(max_examples=120, **SETTINGS)
@given(data=st.data(), mesh=meshes())
def test_locate_all_finds_a_containing_cell(data, mesh):
    pos = data.draw(points_on(mesh, 12), label="points")
    start = np.array(data.draw(st.lists(st.integers(0, mesh.n_cells - 1), min_size=len(pos),
                                        max_size=len(pos)), label="start cells"), dtype=np.int64)
    cell = start.copy()
    status = np.full(len(pos), -7, dtype=np.int64)
    tag = np.full(len(pos), -7, dtype=np.int64)
    locate_all(np.ascontiguousarray(pos), cell, mesh.inverse_maps, mesh.neighbours, MAX_STEPS,
               status, tag)
    check_found(mesh, pos, cell, status)
    assert np.all(tag == -1)


@settings(max_examples=80, **SETTINGS)
@given(data=st.data(), mesh=meshes(perturbed=True))
def test_walk_and_brute_force_find_a_containing_cell_on_perturbed_meshes(data, mesh):
    pos = data.draw(points_on(mesh, 6), label="points")
    for x, y in pos:
        start = data.draw(st.integers(0, mesh.n_cells - 1), label="start")
        c, s, t = walk(x, y, start, mesh.inverse_maps, mesh.neighbours, MAX_STEPS)
        assert (s, t) == (FOUND, -1), (x, y, s, t)
        assert contains(mesh, c, x, y)
        c, found = brute_force_locate(x, y, mesh.inverse_maps)
        assert found and contains(mesh, c, x, y)


@settings(max_examples=60, **SETTINGS)
@given(data=st.data(), mesh=meshes())
def test_points_outside_are_never_found(data, mesh):
    lo, hi = extent(mesh)
    size = float(max(hi - lo))
    side = data.draw(st.sampled_from(["bed", "right", "top", "left"]), label="side")
    s = data.draw(st.floats(0.0, 1.0), label="along")
    d = data.draw(st.floats(1e-9, 1.0), label="out by") * size
    x = {"bed": lo[0] + s * (hi[0] - lo[0]), "top": lo[0] + s * (hi[0] - lo[0]),
         "left": lo[0] - d, "right": hi[0] + d}[side]
    y = {"left": lo[1] + s * (hi[1] - lo[1]), "right": lo[1] + s * (hi[1] - lo[1]),
         "bed": lo[1] - d, "top": hi[1] + d}[side]
    start = data.draw(st.integers(0, mesh.n_cells - 1), label="start")
    c, st_, tag = walk(x, y, start, mesh.inverse_maps, mesh.neighbours, MAX_STEPS)
    assert st_ == HIT_BOUNDARY, (x, y, st_)
    assert (-1 - tag) in mesh.neighbours[c]          # it stopped at a cell on that boundary
    assert not brute_force_locate(x, y, mesh.inverse_maps)[1]


# ---------------------------------------------------------------- the sub-element interpolant

barycentric_coords = st.one_of(
    st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)).map(
        lambda ab: (1.0 - max(ab), max(ab) - min(ab), min(ab))),          # uniform on the simplex
    st.sampled_from([(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.5, 0.5, 0.0),
                     (0.0, 0.5, 0.5), (1 / 3, 1 / 3, 1 / 3)]),
    st.tuples(st.floats(0.0, 1.0)).map(lambda t: (t[0], 1.0 - t[0], 0.0)),   # on an edge
).flatmap(lambda lam: st.permutations(list(lam)))


@settings(max_examples=300, **SETTINGS)
@given(lam=barycentric_coords)
def test_subelement_weights_are_a_partition_of_unity(lam):
    l0, l1, l2 = lam
    w = np.array(subelement_weights(l0, l1, l2))
    assert np.all(w >= 0.0)
    assert abs(w.sum() - (l0 + l1 + l2)) <= 8 * np.finfo(float).eps
    assert w[1 + int(np.argmin(lam))] == 0.0        # the vertex opposite the sub-triangle


coef = st.floats(-100.0, 100.0)


@settings(max_examples=150, **SETTINGS)
@given(data=st.data(), mesh=meshes(), a=st.tuples(coef, coef), b=st.tuples(coef, coef),
       c=st.tuples(coef, coef))
def test_interpolant_reproduces_linear_fields(data, mesh, a, b, c):
    a, b, c = np.array(a), np.array(b), np.array(c)

    def f(p):
        p = np.atleast_2d(p)
        return a + np.outer(p[:, 0], b) + np.outer(p[:, 1], c)

    cu = np.ascontiguousarray(f(mesh.centroids))     # the cell value: f at the barycentre
    vu = np.ascontiguousarray(f(mesh.nodes))         # exact vertex values
    lo, hi = extent(mesh)
    scale = np.abs(a) + np.abs(b) * np.abs(hi[0]) + np.abs(c) * np.abs(hi[1]) + 1e-300
    for _ in range(5):
        cell = data.draw(st.integers(0, mesh.n_cells - 1), label="cell")
        lam = np.array(data.draw(barycentric_coords, label="λ"))
        x = lam @ mesh.nodes[mesh.triangles[cell]]
        got = np.array(interpolate(cell, lam[0], lam[1], lam[2], mesh.triangles, cu, vu))
        err = np.abs(got - f(x)[0])
        assert np.all(err <= 1e-12 * scale), (err, scale, lam)
        # a constant field comes back exactly (up to the rounding of a 4-term sum)
        one = np.ones_like(cu), np.ones_like(vu)
        k = np.array(interpolate(cell, lam[0], lam[1], lam[2], mesh.triangles, *one))
        assert np.all(np.abs(k - 1.0) <= 8 * np.finfo(float).eps)


# ---------------------------------------------------------------- P0 projection

@st.composite
def particle_sets(draw):
    n_cells = draw(st.integers(1, 40))
    n = draw(st.integers(1, 300))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    occupied = rng.choice(n_cells, size=draw(st.integers(1, n_cells)), replace=False)
    cell = rng.choice(occupied, n).astype(np.int64)
    mix = draw(st.sampled_from(["water_air", "random"]))
    rho = (np.where(rng.random(n) < 0.5, 1000.0, 1.0) if mix == "water_air"
           else rng.uniform(0.5, 2000.0, n))
    vel = rng.normal(scale=draw(st.sampled_from([1e-3, 1.0, 30.0])), size=(n, 2))
    return n_cells, cell, rho, vel


class _Mesh:                                         # to_mesh needs n_cells and neighbours only
    def __init__(self, n_cells):
        self.n_cells = n_cells
        self.neighbours = np.full((n_cells, 3), -1, dtype=np.int64)


@settings(max_examples=150, **SETTINGS)
@given(ps=particle_sets(), weighting=st.sampled_from(["mass", "unweighted"]))
def test_p0_projection_conserves_mass_and_momentum(ps, weighting):
    n_cells, cell, rho, vel = ps
    parts = Particles(pos=np.zeros((len(cell), 2)), vel=vel, rho=rho,
                      phase=np.zeros(len(cell), np.int8), cell=cell, area=1.0)
    f = PicFlip(pic_fraction=0.02, rho_fallback=1.0, weighting=weighting).to_mesh(
        parts, _Mesh(n_cells))
    full = f.count > 0
    np.testing.assert_array_equal(f.count, np.bincount(cell, minlength=n_cells))
    assert f.n_empty == int((~full).sum())
    cell_mass = f.rho[full] * f.count[full]
    assert abs(cell_mass.sum() - rho.sum()) <= 1e-12 * rho.sum()
    if weighting == "mass":
        got = (cell_mass[:, None] * f.u[full]).sum(axis=0)
        want = (rho[:, None] * vel).sum(axis=0)
        scale = (rho[:, None] * np.abs(vel)).sum(axis=0)
    else:
        got = (f.count[full][:, None] * f.u[full]).sum(axis=0)
        want = vel.sum(axis=0)
        scale = np.abs(vel).sum(axis=0)
    assert np.all(np.abs(got - want) <= 1e-12 * scale), (got, want, scale)
