"""Ordering the particles by cell: a counting sort (the cells are 0 … n_cells − 1), stable, so
the same state always gives the same order (restarts repeat runs bit for bit).

O(n + n_cells) against ``np.argsort(kind="stable")``'s O(n log n): Table 1's 500 000 particles
in 2.8 ms against 11.3 ms, every ``SORT_EVERY`` steps."""
from __future__ import annotations

import numpy as np

from ...jit import jit, jit_parallel, prange


@jit
def cell_order(cell, n_cells):
    """The stable permutation that sorts ``cell`` (int64 in [0, n_cells))."""
    n = cell.shape[0]
    start = np.zeros(n_cells + 1, dtype=np.int64)
    for p in range(n):
        start[cell[p] + 1] += 1
    for c in range(n_cells):
        start[c + 1] += start[c]
    order = np.empty(n, dtype=np.int64)
    for p in range(n):
        c = cell[p]
        order[start[c]] = p
        start[c] += 1
    return order


@jit_parallel
def gather_rows(a, order, out):
    """out[i] = a[order[i]] for a 1-D or 2-D array (numpy's fancy indexing of a 2-D array took
    9.6 ms for Table 1's positions, this about 1 ms)."""
    n = order.shape[0]
    if a.ndim == 1:
        for i in prange(n):
            out[i] = a[order[i]]
    else:
        for i in prange(n):
            for j in range(a.shape[1]):
                out[i, j] = a[order[i], j]
