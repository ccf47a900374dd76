"""Particle → mesh: least-squares projection onto P0 (Eqs. 4–5), which for piecewise-constant
basis functions is the mean of the particles in each cell.

With ``mass_weighted`` the velocity is the ρ-weighted least-squares fit instead,
Σ ρ_p u_p / Σ ρ_p: the cell's momentum over its mass (the usual PIC/FLIP/MPM choice). In cells cut
by the 1000:1 interface the plain mean gives air particles the same say as water particles, which
couples the water's surface layer to the counter-flowing air (see ``pic_flip.py``).

Race-free by design: particles are split into ``nchunks`` contiguous blocks, each block
accumulates into its own row of a buffer, and the rows are summed in a fixed order, so the result
is the same bit for bit for the same chunk count."""
from __future__ import annotations

import numpy as np

from ..jit import jit, jit_parallel, prange
from ..meshquery.locate import barycentric
from ..meshquery.interpolant import subelement_weights


@jit_parallel
def p0_sums(cell, rho, u, n_cells, nchunks, mass_weighted):
    """Per-cell sums (n_cells, 5): count, Σρ, Σw, Σw u_x, Σw u_y with w = ρ or 1."""
    n = cell.shape[0]
    buf = np.zeros((nchunks, n_cells, 5))
    size = (n + nchunks - 1) // nchunks
    for k in prange(nchunks):
        lo = k * size
        hi = min(n, lo + size)
        for p in range(lo, hi):
            c = cell[p]
            w = rho[p] if mass_weighted else 1.0
            buf[k, c, 0] += 1.0
            buf[k, c, 1] += rho[p]
            buf[k, c, 2] += w
            buf[k, c, 3] += w * u[p, 0]
            buf[k, c, 4] += w * u[p, 1]
    out = np.zeros((n_cells, 5))
    for k in range(nchunks):
        for c in prange(n_cells):
            for j in range(5):
                out[c, j] += buf[k, c, j]
    return out


@jit_parallel
def adjoint_sums(pos, cell, rho, u, imap, tri, n_cells, n_nodes, nchunks, gram):
    """The particle → mesh transfer that is the transpose of the interpolant: each particle
    scatters its mass ρ_p, momentum ρ_p u_p and weight 1 with its sub-element weights, w_cell to
    its cell and w_j to its cell's vertices. Returns (cells (n_cells, 6): count, Σρ, Σ w ρ,
    Σ w ρ u_x, Σ w ρ u_y, Σ w; vertices (n_nodes, 5): Σ w ρ, Σ w ρ u_x, Σ w ρ u_y, Σ w, and
    the P1 count Σ λ_v that particle shifting reads, three more sums in the same pass; with
    ``gram``, cells (n_cells, 10): the mass-weighted Gram matrix of the cell's four weights
    Q_ij = Σ_p ρ_p w_i w_j, i, j ∈ (cell, v0, v1, v2), upper triangle row by row, which
    ``apply_gram`` uses to scatter any field read at the particles without another pass).

    The particles are sorted by cell (``Particles.sort_by_cell``), so consecutive particles
    mostly share a cell: the sums are kept in registers along each run of one cell and added
    to the chunk's buffer when the cell changes (the sums do not depend on the order, only
    their round-off does, and that is fixed for a given order and chunk count)."""
    n = cell.shape[0]
    bc = np.zeros((nchunks, n_cells, 6))
    bv = np.zeros((nchunks, n_nodes, 5))
    bg = np.zeros((nchunks, n_cells if gram else 0, 10))
    size = (n + nchunks - 1) // nchunks
    for k in prange(nchunks):
        lo = k * size
        hi = min(n, lo + size)
        cur = -1
        g0 = g1 = g2 = g3 = g4 = g5 = g6 = g7 = g8 = g9 = 0.0
        c0 = c1 = c2 = c3 = c4 = c5 = 0.0
        a0 = a1 = a2 = a3 = a4 = 0.0
        b0 = b1 = b2 = b3 = b4 = 0.0
        d0 = d1 = d2 = d3 = d4 = 0.0
        for p in range(lo, hi + 1):
            c = cell[p] if p < hi else -2
            if c != cur:
                if cur >= 0:
                    bc[k, cur, 0] += c0
                    bc[k, cur, 1] += c1
                    bc[k, cur, 2] += c2
                    bc[k, cur, 3] += c3
                    bc[k, cur, 4] += c4
                    bc[k, cur, 5] += c5
                    va, vb, vd = tri[cur, 0], tri[cur, 1], tri[cur, 2]
                    bv[k, va, 0] += a0
                    bv[k, va, 1] += a1
                    bv[k, va, 2] += a2
                    bv[k, va, 3] += a3
                    bv[k, va, 4] += a4
                    bv[k, vb, 0] += b0
                    bv[k, vb, 1] += b1
                    bv[k, vb, 2] += b2
                    bv[k, vb, 3] += b3
                    bv[k, vb, 4] += b4
                    bv[k, vd, 0] += d0
                    bv[k, vd, 1] += d1
                    bv[k, vd, 2] += d2
                    bv[k, vd, 3] += d3
                    bv[k, vd, 4] += d4
                    if gram:
                        bg[k, cur, 0] += g0
                        bg[k, cur, 1] += g1
                        bg[k, cur, 2] += g2
                        bg[k, cur, 3] += g3
                        bg[k, cur, 4] += g4
                        bg[k, cur, 5] += g5
                        bg[k, cur, 6] += g6
                        bg[k, cur, 7] += g7
                        bg[k, cur, 8] += g8
                        bg[k, cur, 9] += g9
                if p == hi:
                    break
                cur = c
                g0 = g1 = g2 = g3 = g4 = g5 = g6 = g7 = g8 = g9 = 0.0
                c0 = c1 = c2 = c3 = c4 = c5 = 0.0
                a0 = a1 = a2 = a3 = a4 = 0.0
                b0 = b1 = b2 = b3 = b4 = 0.0
                d0 = d1 = d2 = d3 = d4 = 0.0
            l0, l1, l2 = barycentric(imap, c, pos[p, 0], pos[p, 1])
            wc, w0, w1, w2 = subelement_weights(l0, l1, l2)
            m = rho[p]
            mx = m * u[p, 0]
            my = m * u[p, 1]
            c0 += 1.0
            c1 += m
            c2 += wc * m
            c3 += wc * mx
            c4 += wc * my
            c5 += wc
            a0 += w0 * m
            a1 += w0 * mx
            a2 += w0 * my
            a3 += w0
            a4 += l0
            b0 += w1 * m
            b1 += w1 * mx
            b2 += w1 * my
            b3 += w1
            b4 += l1
            d0 += w2 * m
            d1 += w2 * mx
            d2 += w2 * my
            d3 += w2
            d4 += l2
            if gram:
                mc = m * wc
                m0 = m * w0
                m1 = m * w1
                g0 += mc * wc
                g1 += mc * w0
                g2 += mc * w1
                g3 += mc * w2
                g4 += m0 * w0
                g5 += m0 * w1
                g6 += m0 * w2
                g7 += m1 * w1
                g8 += m1 * w2
                g9 += m * w2 * w2
    oc = np.zeros((n_cells, 6))
    ov = np.zeros((n_nodes, 5))
    og = np.zeros((n_cells if gram else 0, 10))
    for k in range(nchunks):
        for c in prange(n_cells):
            for j in range(6):
                oc[c, j] += bc[k, c, j]
        for v in prange(n_nodes):
            for j in range(5):
                ov[v, j] += bv[k, v, j]
        for c in prange(og.shape[0]):
            for j in range(10):
                og[c, j] += bg[k, c, j]
    return oc, ov, og


@jit
def apply_gram(og, tri, cu, vu, n_nodes):
    """Gᵀ(ρ G U) at the sub-element level from ``adjoint_sums``' Gram matrices: for the field
    (cu on cells, vu on vertices) read at the particles with the interpolant and scattered
    back with the same weights, cell c gets Σ_j Q_cj L_j and its vertex i gets Σ_j Q_ij L_j,
    with L = (cu_c, vu_v0, vu_v1, vu_v2). Mesh work only: no pass over the particles.
    Returns (cells (n_cells, 2), vertices (n_nodes, 2))."""
    nc = tri.shape[0]
    oc = np.zeros((nc, 2))
    ov = np.zeros((n_nodes, 2))
    for c in range(nc):
        a, b, d = tri[c, 0], tri[c, 1], tri[c, 2]
        q = og[c]
        for k in range(2):
            lc, la, lb, ld = cu[c, k], vu[a, k], vu[b, k], vu[d, k]
            oc[c, k] += q[0] * lc + q[1] * la + q[2] * lb + q[3] * ld
            ov[a, k] += q[1] * lc + q[4] * la + q[5] * lb + q[6] * ld
            ov[b, k] += q[2] * lc + q[5] * la + q[7] * lb + q[8] * ld
            ov[d, k] += q[3] * lc + q[6] * la + q[8] * lb + q[9] * ld
    return oc, ov
