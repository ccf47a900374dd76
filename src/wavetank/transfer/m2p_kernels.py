"""Mesh → particle: the blended PIC/FLIP velocity update of Eq. 10,

    u_p ← α ũ^{n+1}(x_p) + (1 − α) (u_p + ũ^{n+1}(x_p) − ũ^n(x_p)),

with ũ the sub-element interpolant (``interpolant.py``)."""
from __future__ import annotations

from ..jit import jit_parallel, prange
from ..meshquery.locate import barycentric
from ..meshquery.interpolant import interpolate


@jit_parallel
def pic_flip_update(pos, cell, u, imap, tri, cu_old, vu_old, cu_new, vu_new, alpha):
    n = pos.shape[0]
    for p in prange(n):
        c = cell[p]
        l0, l1, l2 = barycentric(imap, c, pos[p, 0], pos[p, 1])
        ox, oy = interpolate(c, l0, l1, l2, tri, cu_old, vu_old)
        nx, ny = interpolate(c, l0, l1, l2, tri, cu_new, vu_new)
        u[p, 0] = alpha * nx + (1.0 - alpha) * (u[p, 0] + nx - ox)
        u[p, 1] = alpha * ny + (1.0 - alpha) * (u[p, 1] + ny - oy)


@jit_parallel
def interpolate_at_particles(pos, cell, imap, tri, cu, vu, out):
    """ũ(x_p) for every particle (used for diagnostics and the tests)."""
    n = pos.shape[0]
    for p in prange(n):
        c = cell[p]
        l0, l1, l2 = barycentric(imap, c, pos[p, 0], pos[p, 1])
        out[p, 0], out[p, 1] = interpolate(c, l0, l1, l2, tri, cu, vu)


@jit_parallel
def pic_flip_update_filtered(pos, cell, u, imap, tri, cu_old, vu_old, cu_new, vu_new,
                             cu_pic, vu_pic, alpha):
    """Eq. 10 with the PIC part read from its own field (XPIC: a filtered end-of-step field):
    u_p ← α ũ_pic(x_p) + (1 − α) (u_p + ũ^{n+1}(x_p) − ũ^n(x_p))."""
    n = pos.shape[0]
    for p in prange(n):
        c = cell[p]
        l0, l1, l2 = barycentric(imap, c, pos[p, 0], pos[p, 1])
        ox, oy = interpolate(c, l0, l1, l2, tri, cu_old, vu_old)
        nx, ny = interpolate(c, l0, l1, l2, tri, cu_new, vu_new)
        px, py = interpolate(c, l0, l1, l2, tri, cu_pic, vu_pic)
        u[p, 0] = alpha * px + (1.0 - alpha) * (u[p, 0] + nx - ox)
        u[p, 1] = alpha * py + (1.0 - alpha) * (u[p, 1] + ny - oy)
