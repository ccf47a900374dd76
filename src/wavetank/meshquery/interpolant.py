"""The sub-element velocity interpolant of Fig. 1 (Ando et al. 2013), written once.

A cell's value sits at its barycentre; vertex values come from averaging the cells around each
vertex. The cell is split into three sub-triangles sharing the barycentre, and the velocity is
linear on each. For barycentric coordinates (λ0, λ1, λ2) with smallest λ_i = m the point lies in
the sub-triangle opposite vertex i, and the weights are

    w_cell = 3 m,   w_j = λ_j − m  (j = 0, 1, 2; the weight of vertex i is 0).

They sum to one and reproduce linear fields whose cell value is the barycentre value.
Both transfers (mesh → particle update, advection) call these functions.
"""
from __future__ import annotations

from ..jit import inline


@inline
def subelement_weights(l0, l1, l2):
    m = l0
    if l1 < m:
        m = l1
    if l2 < m:
        m = l2
    return 3.0 * m, l0 - m, l1 - m, l2 - m


@inline
def interpolate(c, l0, l1, l2, tri, cell_u, vert_u):
    """Velocity at the point with barycentric coordinates (λ0, λ1, λ2) of cell c."""
    wc, w0, w1, w2 = subelement_weights(l0, l1, l2)
    a, b, d = tri[c, 0], tri[c, 1], tri[c, 2]
    ux = wc * cell_u[c, 0] + w0 * vert_u[a, 0] + w1 * vert_u[b, 0] + w2 * vert_u[d, 0]
    uy = wc * cell_u[c, 1] + w0 * vert_u[a, 1] + w1 * vert_u[b, 1] + w2 * vert_u[d, 1]
    return ux, uy
