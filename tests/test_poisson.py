"""The P1 pressure problem (Eq. 8) and the gradient projection (Eq. 12).

Convergence on manufactured solutions, exactness on fields the space contains, and the
hydrostatic balance of a two-fluid tank at rest.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

import naive
from wavetank.fem import (
    GradientProjector,
    Pattern,
    PressureSolver,
    cell_gradient,
    mass_elements,
    stiffness_elements,
)
from wavetank.mesh import TriangleMesh, rectangle_mesh

LEVELS = [8, 16, 32, 64]

# Dunavant's 7-point rule, exact for degree-5 polynomials: (barycentric point, weight)
_A1, _B1, _W1 = 0.0597158717897698, 0.4701420641051151, 0.1323941527885062
_A2, _B2, _W2 = 0.7974269853530873, 0.1012865073234563, 0.1259391805448271
QUAD_L = np.array([[1 / 3, 1 / 3, 1 / 3],
                   [_A1, _B1, _B1], [_B1, _A1, _B1], [_B1, _B1, _A1],
                   [_A2, _B2, _B2], [_B2, _A2, _B2], [_B2, _B2, _A2]])
QUAD_W = np.array([0.225, _W1, _W1, _W1, _W2, _W2, _W2])


def quad_points(m):
    """(nc, 7, 2) physical quadrature points."""
    return np.einsum("qk,ekd->eqd", QUAD_L, m.nodes[m.triangles])


def l2_error(m, ph, exact):
    xq = quad_points(m)
    uh = np.einsum("qk,ek->eq", QUAD_L, ph[m.triangles])
    ue = exact(xq[..., 0], xq[..., 1])
    return np.sqrt(np.sum(m.areas[:, None] * QUAD_W * (uh - ue) ** 2))


def h1_error(m, ph, grad_exact):
    xq = quad_points(m)
    gh = cell_gradient(ph, m.triangles, m.shape_gradients)          # (nc, 2)
    gx, gy = grad_exact(xq[..., 0], xq[..., 1])
    return np.sqrt(np.sum(m.areas[:, None] * QUAD_W
                          * ((gh[:, None, 0] - gx) ** 2 + (gh[:, None, 1] - gy) ** 2)))


def load_vector(m, f):
    """F_i = ∫ f φ_i with the 7-point rule (φ_i at a point = its barycentric coordinate)."""
    xq = quad_points(m)
    fq = f(xq[..., 0], xq[..., 1])                                   # (nc, 7)
    contrib = np.einsum("e,q,eq,qk->ek", m.areas, QUAD_W, fq, QUAD_L)
    return np.bincount(m.triangles.ravel(), weights=contrib.ravel(), minlength=m.n_nodes)


def rates(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def unit_square(n, diagonal="right"):
    return rectangle_mesh(1.0, 1.0, n, n, diagonal)


def perturbed_unit_square(n, seed=3, frac=0.12):
    base = unit_square(n, "alternate")
    nodes = base.nodes.copy()
    interior = np.setdiff1d(np.arange(base.n_nodes), np.unique(base.boundary_edges))
    nodes[interior] += np.random.default_rng(seed).uniform(-frac, frac, (interior.size, 2)) / n
    return TriangleMesh(nodes, base.triangles, base.boundary_edges, base.boundary_edge_tags,
                        base.boundary_names)


def all_boundary_nodes(m):
    return np.unique(m.boundary_edges)


# ---------------------------------------------------------------- assembly

def test_pattern_assembles_the_stiffness_matrix():
    m = perturbed_unit_square(4)
    pat = Pattern(m.triangles, m.n_nodes)
    K = pat.assemble(stiffness_elements(m.areas, m.shape_gradients)).toarray()
    np.testing.assert_allclose(K, naive.dense_stiffness(m.nodes, m.triangles), atol=1e-12)
    np.testing.assert_allclose(K, K.T, atol=1e-14)
    np.testing.assert_allclose(K.sum(axis=1), 0.0, atol=1e-12)       # constants in the kernel
    M = pat.assemble(mass_elements(m.areas)).toarray()
    assert M.sum() == pytest.approx(1.0, rel=1e-13)                   # ∫ 1 · 1 = |Ω|


def test_dirichlet_mask_zeroes_rows_and_columns_only():
    m = unit_square(3)
    pat = Pattern(m.triangles, m.n_nodes)
    K = pat.assemble(stiffness_elements(m.areas, m.shape_gradients))
    d = np.array([0, 5, 15])
    zero, diag = pat.dirichlet_mask(d)
    K.data[zero] = 0.0
    K.data[diag] = 1.0
    A = K.toarray()
    K0 = pat.assemble(stiffness_elements(m.areas, m.shape_gradients)).toarray()
    free = np.setdiff1d(np.arange(m.n_nodes), d)
    np.testing.assert_array_equal(A[np.ix_(d, d)], np.eye(d.size))
    np.testing.assert_array_equal(A[np.ix_(d, free)], 0.0)
    np.testing.assert_array_equal(A[np.ix_(free, d)], 0.0)
    np.testing.assert_array_equal(A[np.ix_(free, free)], K0[np.ix_(free, free)])


# ---------------------------------------------------------------- manufactured P1 Poisson

def p_sin(x, y):
    return np.sin(np.pi * x) * np.sin(np.pi * y)


def f_sin(x, y):
    return 2.0 * np.pi ** 2 * p_sin(x, y)


def grad_sin(x, y):
    return (np.pi * np.cos(np.pi * x) * np.sin(np.pi * y),
            np.pi * np.sin(np.pi * x) * np.cos(np.pi * y))


def solve_own(m, f):
    """−Δp = f, p = 0 on ∂Ω, assembled with Pattern + stiffness_elements, solved with scipy."""
    pat = Pattern(m.triangles, m.n_nodes)
    K = pat.assemble(stiffness_elements(m.areas, m.shape_gradients))
    d = all_boundary_nodes(m)
    zero, diag = pat.dirichlet_mask(d)
    K.data[zero] = 0.0
    K.data[diag] = 1.0
    b = load_vector(m, f)
    b[d] = 0.0
    return spla.spsolve(K.tocsc(), b)


def poisson_convergence(diagonal):
    el2, eh1 = [], []
    for n in LEVELS:
        m = unit_square(n, diagonal)
        ph = solve_own(m, f_sin)
        el2.append(l2_error(m, ph, p_sin))
        eh1.append(h1_error(m, ph, grad_sin))
    return np.array(el2), np.array(eh1)


@pytest.mark.parametrize("diagonal", ["right", "alternate"])
def test_p1_poisson_converges_at_second_order(diagonal):
    el2, eh1 = poisson_convergence(diagonal)
    r2, r1 = rates(el2), rates(eh1)
    print(f"\nP1 Poisson ({diagonal}) L2 errors {el2} rates {r2}; H1 rates {r1}")
    # theory: O(h²) in L2, O(h) in H1; the asymptotic regime is reached by n = 8 here
    assert np.all(r2 > 1.8), r2
    assert np.all(r1 > 0.9), r1
    assert el2[-1] < 1e-3


def test_pressure_solver_solves_the_manufactured_problem():
    """The same problem through PressureSolver: ρ = 1, Δt = 1, u* = 0, and the load ∫ f q fed
    through the boundary-flux slot (b = ∫u*·∇q − flux, so flux = −F); it must agree with the
    hand-assembled solve to solver round-off."""
    errs = []
    for n in LEVELS[:3]:
        m = unit_square(n, "alternate")
        ps = PressureSolver(m, all_boundary_nodes(m))
        p = ps.solve(np.ones(m.n_cells), np.zeros((m.n_cells, 2)), 1.0,
                     boundary_flux=-load_vector(m, f_sin))
        np.testing.assert_allclose(p, solve_own(m, f_sin), rtol=0, atol=1e-12)
        np.testing.assert_array_equal(p[all_boundary_nodes(m)], 0.0)
        errs.append(l2_error(m, p, p_sin))
    assert np.all(rates(errs) > 1.8), rates(errs)


# ---------------------------------------------------------------- PressureSolver with a P0 u*

def top_nodes(m):
    return m.boundary_nodes("top")


def top_left_node(m):
    return np.array([int(np.argmin(np.sum((m.nodes - (0.0, 1.0)) ** 2, axis=1)))])


def p0_grad(m, grad):
    g = grad(m.centroids[:, 0], m.centroids[:, 1])
    return np.ascontiguousarray(np.column_stack([np.broadcast_to(g[0], m.n_cells),
                                                 np.broadcast_to(g[1], m.n_cells)]))


@pytest.mark.parametrize("mesh_kind", ["right", "alternate", "perturbed"])
def test_pressure_reproduces_a_linear_field(mesh_kind):
    """u* = ∇p at the centroids, ρ = Δt = 1: the weak form is then satisfied by p itself,
    which P1 contains, so the solve returns it exactly (up to the LU's round-off; the matrix
    condition number is ~1e2 here, 1e-10 is generous)."""
    m = perturbed_unit_square(8) if mesh_kind == "perturbed" else unit_square(8, mesh_kind)

    def p(x, y):
        return 1.0 + 3.0 * x - 2.0 * y

    grad = lambda x, y: (3.0, -2.0)  # noqa: E731
    # closed basin: one reference node (the top-left corner, as the model does), p = 0 there
    ref = top_left_node(m)
    got = PressureSolver(m, ref).solve(np.ones(m.n_cells), p0_grad(m, grad), 1.0)
    want = p(*m.nodes.T) - p(0.0, 1.0)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)
    # open top: p = 0 on y = 1; p = 2.5 (1 − y) vanishes there
    got = PressureSolver(m, top_nodes(m)).solve(np.ones(m.n_cells),
                                                p0_grad(m, lambda x, y: (0.0, -2.5)), 1.0)
    np.testing.assert_allclose(got, 2.5 * (1.0 - m.nodes[:, 1]), rtol=0, atol=1e-10)
    # (Δt/ρ) scales the operator: ρ = 2, Δt = 0.5 gives (ρ/Δt) p
    got = PressureSolver(m, ref).solve(np.full(m.n_cells, 2.0), p0_grad(m, grad), 0.5)
    np.testing.assert_allclose(got, 4.0 * want, rtol=0, atol=1e-9)


def test_hydrostatic_two_fluid_tank_at_rest():
    """Eq. 7–8 for a tank at rest: u* = Δt g in every cell, ρ = 1000 below y = 0.5 and 1 above,
    open top (p = 0). The exact pressure is hydrostatic, piecewise linear with its kink on the
    mesh line y = 0.5, so P1 holds it and the solve must return it to round-off
    (|p| ~ 5e3: 1e-8 relative is still 1e4 × the LU's accuracy)."""
    m = rectangle_mesh(2.0, 1.0, 8, 6, "alternate")
    g, dt = 9.81, 0.01
    rho = np.where(m.centroids[:, 1] < 0.5, 1000.0, 1.0)
    ustar = np.tile([0.0, -g * dt], (m.n_cells, 1))
    p = PressureSolver(m, m.boundary_nodes("top")).solve(rho, ustar, dt)
    y = m.nodes[:, 1]
    want = np.where(y >= 0.5, g * 1.0 * (1.0 - y), g * (1.0 * 0.5 + 1000.0 * (0.5 - y)))
    np.testing.assert_allclose(p, want, rtol=1e-8, atol=1e-8)
    # and the corrected velocity u* − Δt ∇p / ρ is zero in every cell
    u = ustar - dt * cell_gradient(p, m.triangles, m.shape_gradients) / rho[:, None]
    np.testing.assert_allclose(u, 0.0, atol=1e-10)


def p_quad(x, y):
    return (1.0 - y) * (x + 2.0 * y)


def grad_quad(x, y):
    return (1.0 - y, 2.0 - x - 4.0 * y)


def pressure_p0_convergence(exact, grad, dirichlet):
    """L2 errors of p, and of p modulo a constant (the pressure level does not act on u)."""
    errs, errs_mod = [], []
    for n in LEVELS:
        m = unit_square(n, "alternate")
        d = dirichlet(m)
        p = PressureSolver(m, d).solve(np.ones(m.n_cells), p0_grad(m, grad), 1.0)
        shift = exact(*m.nodes[d[0]])          # p = 0 at the Dirichlet node(s)
        errs.append(l2_error(m, p, lambda x, y: exact(x, y) - shift))
        # the best constant for the L2 error is the mean of the error: take it off
        xq = quad_points(m)
        ph_q = np.einsum("qk,ek->eq", QUAD_L, p[m.triangles])
        mean = np.sum(m.areas[:, None] * QUAD_W * (ph_q - exact(xq[..., 0], xq[..., 1])))
        errs_mod.append(l2_error(m, p - mean, exact))
    return np.array(errs), np.array(errs_mod)


@pytest.mark.parametrize("dirichlet", [top_nodes, top_left_node], ids=["open_top", "reference"])
@pytest.mark.parametrize("exact,grad", [(p_quad, grad_quad), (p_sin, grad_sin)],
                         ids=["quadratic", "sine"])
def test_pressure_with_p0_gradient_converges(exact, grad, dirichlet):
    """u* = ∇p at the centroids: for a quadratic p the midpoint rule makes ∫u*·∇q exact, so the
    solve is the Ritz projection of p (L2 error O(h²)); for the sine it adds an O(h²)
    quadrature error. Either way the L2 rate must approach 2.

    With a single reference node (closed basin) the level is pinned by one nodal value, whose
    error decays only like h² |log h| (measured rates for n = 8..64: 1.53, 1.61, 1.68 quadratic,
    1.54, 1.66, 1.73 sine; the log factor alone predicts 1.58, 1.68, 1.74), so there the rate
    is checked modulo a constant (which the velocity never sees), and the pinned rate only for
    its upward trend."""
    errs, errs_mod = pressure_p0_convergence(exact, grad, dirichlet)
    r, r_mod = rates(errs), rates(errs_mod)
    print(f"\nPressureSolver, P0 u* = ∇p ({exact.__name__}, {dirichlet.__name__}): "
          f"L2 errors {errs} rates {r}; modulo a constant: rates {r_mod}")
    if dirichlet is top_nodes:
        assert np.all(r > 1.8), r
    else:
        assert np.all(r_mod > 1.8), r_mod
        assert np.all(r > 1.4) and np.all(np.diff(r) > 0), r


def test_pressure_solver_needs_a_dirichlet_node():
    with pytest.raises(ValueError, match="Dirichlet"):
        PressureSolver(unit_square(2), np.array([], dtype=np.int64))


# ---------------------------------------------------------------- gradient projection

@pytest.mark.parametrize("mesh_kind", ["right", "alternate", "perturbed"])
def test_projection_of_a_constant_gradient_is_exact(mesh_kind):
    m = perturbed_unit_square(6) if mesh_kind == "perturbed" else unit_square(6, mesh_kind)
    p = 1.0 + 3.0 * m.nodes[:, 0] - 2.0 * m.nodes[:, 1]
    g = cell_gradient(p, m.triangles, m.shape_gradients)
    np.testing.assert_allclose(g, np.tile([3.0, -2.0], (m.n_cells, 1)), atol=1e-12)
    r = GradientProjector(m).project(g)
    assert r.shape == (m.n_nodes, 2)
    # the mass matrix has condition number ~10: 1e-10 is far above its round-off
    np.testing.assert_allclose(r, np.tile([3.0, -2.0], (m.n_nodes, 1)), rtol=0, atol=1e-10)


def test_cell_gradient_matches_twin():
    m = perturbed_unit_square(4)
    p = np.random.default_rng(4).normal(size=m.n_nodes)
    g = cell_gradient(p, m.triangles, m.shape_gradients)
    for c in range(m.n_cells):
        want = naive.p1_gradients(*m.nodes[m.triangles[c]]).T @ p[m.triangles[c]]
        np.testing.assert_allclose(g[c], want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("mesh_kind", ["alternate", "perturbed"])
def test_l2_projection_conserves_the_integral(mesh_kind):
    """Σφ_i = 1, so summing the rows of M r = ∫ v φ gives ∫ r = ∫ v."""
    m = perturbed_unit_square(6) if mesh_kind == "perturbed" else unit_square(6, mesh_kind)
    v = np.random.default_rng(5).normal(size=(m.n_cells, 2))
    r = GradientProjector(m).project(v)
    int_r = (m.areas[:, None] * r[m.triangles].mean(axis=1)).sum(axis=0)
    int_v = (m.areas[:, None] * v).sum(axis=0)
    np.testing.assert_allclose(int_r, int_v, rtol=1e-12, atol=1e-13)
    # and it is the L2 projection: the residual is orthogonal to every P1 test function
    pat = Pattern(m.triangles, m.n_nodes)
    M = pat.assemble(mass_elements(m.areas))
    rhs = np.stack([np.bincount(m.triangles.ravel(),
                                weights=np.repeat(m.areas * v[:, k] / 3.0, 3), minlength=m.n_nodes)
                    for k in range(2)], axis=1)
    np.testing.assert_allclose(M @ r, rhs, atol=1e-13)


def test_projector_follows_a_moved_mesh():
    m = unit_square(4, "alternate")
    gp = GradientProjector(m)
    nodes = m.nodes.copy()
    interior = np.setdiff1d(np.arange(m.n_nodes), np.unique(m.boundary_edges))
    nodes[interior] += 0.03
    m.moved(nodes)
    gp.refresh_geometry()
    p = 0.5 * m.nodes[:, 0] + 4.0 * m.nodes[:, 1]
    r = gp.project(cell_gradient(p, m.triangles, m.shape_gradients))
    np.testing.assert_allclose(r, np.tile([0.5, 4.0], (m.n_nodes, 1)), atol=1e-10)


def test_reused_factorisation_cg_matches_the_direct_solve():
    """solver.refactor_every > 1: CG preconditioned with an older factorisation gives the direct
    solution to the CG tolerance, and renews the factorisation on schedule."""
    from wavetank import build_model, load_case

    m1 = build_model(load_case(None, ["solver.refactor_every=1"]))
    m5 = build_model(load_case(None, ["solver.refactor_every=5"]))
    for _ in range(12):
        m1.step(0.005)
        m5.step(0.005)
        p1, p5 = m1.last.pressure, m5.last.pressure
        assert np.max(np.abs(p5 - p1)) <= 1e-8 * np.max(np.abs(p1))
    assert m1.pressure_solver.n_factorisations == 12
    assert m5.pressure_solver.n_factorisations == 3          # steps 1, 6, 11
    assert m5.pressure_solver.total_iterations > 0
