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

from ..jit import jit_parallel, prange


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
def adjoint_sums(pos, cell, rho, u, imap, tri, n_cells, n_nodes, nchunks):
    """The particle → mesh transfer that is the transpose of the interpolant: each particle
    scatters its mass ρ_p, momentum ρ_p u_p and weight 1 with its sub-element weights, w_cell to
    its cell and w_j to its cell's vertices. Returns (cells (n_cells, 6): count, Σρ, Σ w ρ,
    Σ w ρ u_x, Σ w ρ u_y, Σ w; vertices (n_nodes, 4): Σ w ρ, Σ w ρ u_x, Σ w ρ u_y, Σ w)."""
    n = cell.shape[0]
    bc = np.zeros((nchunks, n_cells, 6))
    bv = np.zeros((nchunks, n_nodes, 4))
    size = (n + nchunks - 1) // nchunks
    for k in prange(nchunks):
        lo = k * size
        hi = min(n, lo + size)
        for p in range(lo, hi):
            c = cell[p]
            dx = pos[p, 0] - imap[c, 0]
            dy = pos[p, 1] - imap[c, 1]
            l1 = imap[c, 2] * dx + imap[c, 3] * dy
            l2 = imap[c, 4] * dx + imap[c, 5] * dy
            l0 = 1.0 - l1 - l2
            mn = l0
            if l1 < mn:
                mn = l1
            if l2 < mn:
                mn = l2
            m = rho[p]
            mx = m * u[p, 0]
            my = m * u[p, 1]
            wc = 3.0 * mn
            bc[k, c, 0] += 1.0
            bc[k, c, 1] += m
            bc[k, c, 2] += wc * m
            bc[k, c, 3] += wc * mx
            bc[k, c, 4] += wc * my
            bc[k, c, 5] += wc
            for j in range(3):
                lj = l0 if j == 0 else (l1 if j == 1 else l2)
                w = lj - mn
                v = tri[c, j]
                bv[k, v, 0] += w * m
                bv[k, v, 1] += w * mx
                bv[k, v, 2] += w * my
                bv[k, v, 3] += w
    oc = np.zeros((n_cells, 6))
    ov = np.zeros((n_nodes, 4))
    for k in range(nchunks):
        for c in prange(n_cells):
            for j in range(6):
                oc[c, j] += bc[k, c, j]
        for v in prange(n_nodes):
            for j in range(4):
                ov[v, j] += bv[k, v, j]
    return oc, ov
