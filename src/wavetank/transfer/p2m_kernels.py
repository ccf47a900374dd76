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
