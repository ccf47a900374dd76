"""Transfers: invariants of the particle → mesh → particle round trip."""
from __future__ import annotations

import numpy as np
import pytest

import naive

from wavetank.mesh import rectangle_mesh
from wavetank.particles import AIR, WATER, Particles
from wavetank.particles.seeding import initial_cells
from wavetank.transfer import PicFlip, VertexAverager, make_transfer


def cloud(mesh, n=4000, seed=0):
    rng = np.random.default_rng(seed)
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    pos = rng.uniform(lo, hi, size=(n, 2))
    phase = np.where(pos[:, 1] < 0.5 * (lo[1] + hi[1]), WATER, AIR).astype(np.int8)
    return Particles(pos=pos, vel=rng.normal(size=(n, 2)),
                     rho=np.where(phase == WATER, 1000.0, 1.0), phase=phase,
                     cell=initial_cells(mesh, pos), area=1.0)


@pytest.mark.parametrize("weighting", ["unweighted", "mass"])
def test_constant_velocity_survives_the_round_trip(weighting):
    mesh = rectangle_mesh(2.0, 1.0, 8, 4, "alternate")
    p = cloud(mesh)
    p.vel[:] = (0.3, -0.7)
    t = PicFlip(0.3, 1.0, weighting)
    f = t.to_mesh(p, mesh)
    assert np.allclose(f.u, (0.3, -0.7), atol=1e-14)
    av = VertexAverager(mesh, np.ones(4, bool))          # all boundaries open: no wall condition
    vu = av(f.u, np.zeros((4, 2)))
    t.to_particles(p, mesh, f.u, vu, f.u, vu)
    assert np.allclose(p.vel, (0.3, -0.7), atol=1e-14)


def test_mass_weighted_projection_conserves_momentum_and_mass():
    mesh = rectangle_mesh(2.0, 1.0, 8, 4)
    p = cloud(mesh, seed=2)
    f = make_transfer("pic_flip", pic_fraction=0.02, rho_fallback=1.0,
                      weighting="mass").to_mesh(p, mesh)
    cell_mass = f.rho * f.count                           # Σ ρ_p per cell (area 1 each)
    assert cell_mass.sum() == pytest.approx(p.rho.sum(), rel=1e-13)
    mom = (cell_mass[:, None] * f.u).sum(axis=0)
    assert np.allclose(mom, (p.rho[:, None] * p.vel).sum(axis=0), rtol=1e-12)


def test_unweighted_projection_is_the_plain_mean():
    mesh = rectangle_mesh(2.0, 1.0, 8, 4)
    p = cloud(mesh, seed=3)
    f = PicFlip(0.02, 1.0, "unweighted").to_mesh(p, mesh)
    for c in (0, 17, 63):
        assert np.allclose(f.u[c], p.vel[p.cell == c].mean(axis=0), rtol=1e-12)


def test_empty_cells_take_their_neighbours_mean():
    mesh = rectangle_mesh(2.0, 1.0, 8, 4)
    p = cloud(mesh, seed=4)
    hole = 20
    p.keep(p.cell != hole)
    f = PicFlip(0.02, 1.0, "unweighted").to_mesh(p, mesh)
    assert f.n_empty == 1 and f.count[hole] == 0
    nb = [c for c in mesh.neighbours[hole] if c >= 0]
    assert np.allclose(f.u[hole], f.u[nb].mean(axis=0))
    assert f.rho[hole] == pytest.approx(f.rho[nb].mean())


def test_unknown_transfer_is_named():
    with pytest.raises(ValueError, match="unknown transfer 'apic'"):
        make_transfer("apic", pic_fraction=0.0, rho_fallback=1.0)


def test_mass_weighted_vertex_average_matches_its_definition_and_takes_the_water_value():
    m = rectangle_mesh(2.0, 1.0, 8, 4)
    av = VertexAverager(m, np.zeros(len(m.boundary_names), dtype=bool))
    rng = np.random.default_rng(2)
    rho = np.where(m.centroids[:, 1] < 0.5, 1000.0, 1.0)     # water below y = 0.5, air above
    u = rng.normal(size=(m.n_cells, 2))
    still = np.zeros((len(m.boundary_names), 2))
    got = av(u, still, rho)
    off, cells = m.node_cells
    interior = np.setdiff1d(np.arange(m.n_nodes), np.unique(m.boundary_edges))
    for v in interior:                                     # walls change the normal component
        cs = cells[off[v]:off[v + 1]]
        w = rho[cs] * m.areas[cs]
        np.testing.assert_allclose(got[v], (w[:, None] * u[cs]).sum(0) / w.sum(), atol=1e-12)
    # a constant field survives; on the interface the air's say is ρ_air/ρ_water
    np.testing.assert_allclose(av(np.tile([0.3, -0.1], (m.n_cells, 1)), still, rho)[interior],
                               np.tile([0.3, -0.1], (interior.size, 1)), atol=1e-12)
    surface = [v for v in interior if abs(m.nodes[v, 1] - 0.5) < 1e-12]
    water_u = np.where((rho > 500)[:, None], 1.0, -1.0) * np.array([1.0, 0.0])
    assert np.all(av(water_u, still, rho)[surface, 0] > 0.99)     # water +1, air −1
    assert np.all(np.abs(av(water_u, still)[surface, 0]) < 0.5)   # by area: about their mean


@pytest.mark.parametrize("averaging", ["area", "moments", None])
def test_adjoint_transfer_is_the_transpose_of_the_interpolant(averaging):
    """pic_flip_adjoint: Σ_p m_p u_p·ũ(x_p) = Σ_c U_c·(Gᵀ m u)_c for any cell field U, with ũ
    the interpolant of U through the vertex averages (no wall conditions; ``None``: the
    area averaging a transfer uses unbound), and the same for the mass (Gᵀ m) and weight
    (Gᵀ 1) sums."""
    from wavetank.mesh.structured import rectangle_mesh
    from wavetank.particles import Particles
    from wavetank.particles.seeding import initial_cells
    from wavetank.transfer.m2p_kernels import interpolate_at_particles
    from wavetank.transfer.pic_flip import adjoint_cell_sums, area_averaging
    mesh = rectangle_mesh(2.0, 1.0, 8, 5)
    rng = np.random.default_rng(11)
    n = 900
    pos = np.ascontiguousarray(rng.uniform([0.01, 0.01], [1.99, 0.99], size=(n, 2)))
    cell = initial_cells(mesh, pos)
    rho = np.where(rng.uniform(size=n) < 0.5, 1000.0, 1.0)
    vel = rng.normal(size=(n, 2))
    phase = np.where(rho > 2, WATER, AIR).astype(np.int8)
    parts = Particles(pos=pos, vel=vel, rho=rho, phase=phase, cell=cell, area=1e-3)
    if averaging is None:
        A, AT = area_averaging(mesh), None
    else:
        av = VertexAverager(mesh, np.ones(4, bool), averaging)
        A, AT = av.matrix, av.matrix_T
    count, mass, mom, weight, p1, gram = adjoint_cell_sums(parts, mesh, True, AT)
    np.testing.assert_allclose(p1, naive.p1_counts(mesh.nodes, mesh.triangles, cell, pos),
                               rtol=1e-12, atol=1e-12)
    U = rng.normal(size=(mesh.n_cells, 2))
    ui = np.empty((n, 2))
    interpolate_at_particles(pos, cell, mesh.inverse_maps, mesh.triangles, U,
                             A @ U, ui)
    lhs = np.sum(rho[:, None] * vel * ui)
    assert np.sum(U * mom) == pytest.approx(lhs, rel=1e-12)
    s = rng.normal(size=mesh.n_cells)
    si = np.empty((n, 2))
    S = np.stack([s, s], axis=1)
    interpolate_at_particles(pos, cell, mesh.inverse_maps, mesh.triangles, S,
                             A @ S, si)
    assert np.sum(s * mass) == pytest.approx(np.sum(rho * si[:, 0]), rel=1e-12)
    assert np.sum(s * weight) == pytest.approx(np.sum(si[:, 0]), rel=1e-12)
    assert count.sum() == n and weight.sum() == pytest.approx(n, rel=1e-12)
    # XPIC's second scatter from the Gram matrices: Gᵀ(ρ G U) equals the momentum sums of
    # the same particles moving with ũ = G U
    from wavetank.transfer.p2m_kernels import apply_gram
    oc, ov = apply_gram(gram, mesh.triangles, U, A @ U, mesh.n_nodes)
    fused = oc + A.T @ ov
    moved = Particles(pos=pos, vel=ui, rho=rho, phase=phase, cell=cell, area=1e-3)
    np.testing.assert_allclose(fused, adjoint_cell_sums(moved, mesh, False, AT)[2], rtol=1e-12,
                               atol=1e-9)
