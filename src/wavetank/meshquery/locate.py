"""Point location on a triangle mesh by walking across neighbours.

``walk`` starts from a guess cell and steps across the edge opposite the most negative
barycentric coordinate until all three are non-negative. It never uses index arithmetic, so it
works on any triangle mesh. Return codes (``status``):

* ``FOUND`` (0): the point is inside ``cell``;
* ``HIT_BOUNDARY`` (1): the walk reached a boundary edge of ``cell`` and the point lies beyond
  it; ``tag`` says which boundary;
* ``LOST`` (2): no convergence in ``max_steps`` (a cycle on a bad mesh): call the fallback.
"""
from __future__ import annotations

import numpy as np

from ..jit import inline, jit, jit_parallel, prange

FOUND, HIT_BOUNDARY, LOST = 0, 1, 2
EPS = 1e-12


@inline
def barycentric(imap, c, x, y):
    dx = x - imap[c, 0]
    dy = y - imap[c, 1]
    l1 = imap[c, 2] * dx + imap[c, 3] * dy
    l2 = imap[c, 4] * dx + imap[c, 5] * dy
    return 1.0 - l1 - l2, l1, l2


@inline
def walk(x, y, c, imap, nbr, max_steps):
    """Returns (cell, status, tag)."""
    for _ in range(max_steps):
        l0, l1, l2 = barycentric(imap, c, x, y)
        if l0 >= -EPS and l1 >= -EPS and l2 >= -EPS:
            return c, FOUND, -1
        # leave across the edge opposite the most negative coordinate
        i = 0
        m = l0
        if l1 < m:
            i = 1
            m = l1
        if l2 < m:
            i = 2
        nxt = nbr[c, i]
        if nxt < 0:
            # a boundary edge: try the other negative edge first (corner cases), else stop
            j = -1
            if i != 0 and l0 < -EPS and nbr[c, 0] >= 0:
                j = 0
            elif i != 1 and l1 < -EPS and nbr[c, 1] >= 0:
                j = 1
            elif i != 2 and l2 < -EPS and nbr[c, 2] >= 0:
                j = 2
            if j < 0:
                return c, HIT_BOUNDARY, -1 - nxt
            nxt = nbr[c, j]
        c = nxt
    return c, LOST, -1


@inline
def clamp_into(imap, tri, nodes, c, x, y):
    """The point of cell ``c`` nearest-ish to (x, y): negative barycentric coordinates are cut
    to zero and the result is pulled a hair towards the centroid, so it lies strictly inside."""
    l0, l1, l2 = barycentric(imap, c, x, y)
    if l0 < 0.0:
        l0 = 0.0
    if l1 < 0.0:
        l1 = 0.0
    if l2 < 0.0:
        l2 = 0.0
    s = l0 + l1 + l2
    shrink = 1e-9
    l0 = (1.0 - shrink) * l0 / s + shrink / 3.0
    l1 = (1.0 - shrink) * l1 / s + shrink / 3.0
    l2 = (1.0 - shrink) * l2 / s + shrink / 3.0
    a, b, d = tri[c, 0], tri[c, 1], tri[c, 2]
    xn = l0 * nodes[a, 0] + l1 * nodes[b, 0] + l2 * nodes[d, 0]
    yn = l0 * nodes[a, 1] + l1 * nodes[b, 1] + l2 * nodes[d, 1]
    return xn, yn


@jit_parallel
def locate_all(pos, cell, imap, nbr, max_steps, status, tag):
    """Walk every particle from its current cell; writes cell, status and boundary tag."""
    n = pos.shape[0]
    for p in prange(n):
        c, s, t = walk(pos[p, 0], pos[p, 1], cell[p], imap, nbr, max_steps)
        cell[p] = c
        status[p] = s
        tag[p] = t


@jit
def brute_force_locate(x, y, imap):
    """Slow fallback: (cell, True) for the first cell containing the point, else
    (closest cell by barycentric coordinate, False)."""
    best = 0
    best_min = -np.inf
    for c in range(imap.shape[0]):
        l0, l1, l2 = barycentric(imap, c, x, y)
        m = min(l0, min(l1, l2))
        if m >= -EPS:
            return c, True
        if m > best_min:
            best_min = m
            best = c
    return best, False
