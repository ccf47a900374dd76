"""Particle → mesh: least-squares projection onto P0 (Eqs. 4–5), which for piecewise-constant
basis functions is the mean of the particles in each cell.

Race-free by design: particles are split into ``nchunks`` contiguous blocks, each block
accumulates into its own row of a buffer, and the rows are summed in a fixed order, so the result
is the same bit for bit for the same chunk count."""
from __future__ import annotations

import numpy as np

from ..jit import jit_parallel, prange


@jit_parallel
def p0_sums(cell, rho, u, n_cells, nchunks):
    """(nchunks-reduced) per-cell sums: count, Σρ, Σu_x, Σu_y → array (n_cells, 4)."""
    n = cell.shape[0]
    buf = np.zeros((nchunks, n_cells, 4))
    size = (n + nchunks - 1) // nchunks
    for k in prange(nchunks):
        lo = k * size
        hi = min(n, lo + size)
        for p in range(lo, hi):
            c = cell[p]
            buf[k, c, 0] += 1.0
            buf[k, c, 1] += rho[p]
            buf[k, c, 2] += u[p, 0]
            buf[k, c, 3] += u[p, 1]
    out = np.zeros((n_cells, 4))
    for k in range(nchunks):
        for c in prange(n_cells):
            for j in range(4):
                out[c, j] += buf[k, c, j]
    return out
