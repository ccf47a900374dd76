"""Particle advection (Eq. 11) with Ralston's third-order Runge–Kutta scheme,

    k1 = ũ(x),  k2 = ũ(x + Δt k1 / 2),  k3 = ũ(x + 3 Δt k2 / 4),
    x ← x + Δt (2 k1 + 3 k2 + 4 k3) / 9,

using the frozen end-of-step mesh velocity and the same sub-element interpolant as the velocity
update. Each stage point is located by walking from the previous cell. A stage point beyond a
wall is pulled back inside its cell (free slip: the interpolant's normal velocity vanishes on
walls, so this only catches round-off and corner overshoot). A final position beyond an *open*
boundary marks the particle as gone (``status = 1``).
"""
from __future__ import annotations

from ...jit import inline, jit_parallel, prange
from ...meshquery.interpolant import interpolate
from ...meshquery.locate import FOUND, HIT_BOUNDARY, barycentric, clamp_into, walk

MAX_STEPS = 10_000


@inline
def _velocity(x, y, c, imap, nbr, tri, nodes, cu, vu):
    c, s, t = walk(x, y, c, imap, nbr, MAX_STEPS)
    if s != FOUND:
        x, y = clamp_into(imap, tri, nodes, c, x, y)
    l0, l1, l2 = barycentric(imap, c, x, y)
    ux, uy = interpolate(c, l0, l1, l2, tri, cu, vu)
    return ux, uy, c


@inline
def _rk3(x, y, k1x, k1y, c1, imap, nbr, tri, nodes, cu, vu, dt):
    """Ralston's stages 2 and 3 from the first stage's velocity (k1, in cell c1)."""
    k2x, k2y, c2 = _velocity(x + 0.5 * dt * k1x, y + 0.5 * dt * k1y, c1,
                             imap, nbr, tri, nodes, cu, vu)
    k3x, k3y, c3 = _velocity(x + 0.75 * dt * k2x, y + 0.75 * dt * k2y, c2,
                             imap, nbr, tri, nodes, cu, vu)
    xn = x + dt * (2.0 * k1x + 3.0 * k2x + 4.0 * k3x) / 9.0
    yn = y + dt * (2.0 * k1y + 3.0 * k2y + 4.0 * k3y) / 9.0
    return xn, yn, c3


@jit_parallel
def advect_rk3(pos, cell, imap, nbr, tri, nodes, cu, vu, dt, is_open, status):
    """Moves ``pos`` in place and updates ``cell``; ``status[p]``: 0 inside, 1 left through an
    open boundary, 2 clamped back at a wall, 3 walk lost (needs the brute-force fallback)."""
    n = pos.shape[0]
    for p in prange(n):
        x = pos[p, 0]
        y = pos[p, 1]
        k1x, k1y, c1 = _velocity(x, y, cell[p], imap, nbr, tri, nodes, cu, vu)
        xn, yn, c3 = _rk3(x, y, k1x, k1y, c1, imap, nbr, tri, nodes, cu, vu, dt)
        _land(p, xn, yn, c3, pos, cell, imap, nbr, tri, nodes, is_open, status)


@jit_parallel
def advect_rk3_shifted(pos, cell, imap, nbr, tri, nodes, cu, vu, dt, su, sv, is_open, status):
    """``advect_rk3`` plus a displacement field (``su`` on cells, ``sv`` on vertices: particle
    shifting) read with the interpolant at the start point, x ← RK3(x) + δ(x): the shift costs
    one more interpolation in the first stage's cell instead of a pass of its own."""
    n = pos.shape[0]
    for p in prange(n):
        xn, yn, c3, dx, dy = _rk3_and_shift(pos[p, 0], pos[p, 1], cell[p], imap, nbr, tri,
                                            nodes, cu, vu, dt, su, sv)
        _land(p, xn + dx, yn + dy, c3, pos, cell, imap, nbr, tri, nodes, is_open, status)


@inline
def _rk3_and_shift(x, y, c0, imap, nbr, tri, nodes, cu, vu, dt, su, sv):
    """RK3(x) (in the third stage's cell) and the shift δ(x) read in the start point's cell."""
    c, s, t = walk(x, y, c0, imap, nbr, MAX_STEPS)
    xq, yq = x, y
    if s != FOUND:
        xq, yq = clamp_into(imap, tri, nodes, c, x, y)
    l0, l1, l2 = barycentric(imap, c, xq, yq)
    k1x, k1y = interpolate(c, l0, l1, l2, tri, cu, vu)
    dx, dy = interpolate(c, l0, l1, l2, tri, su, sv)
    xn, yn, c3 = _rk3(x, y, k1x, k1y, c, imap, nbr, tri, nodes, cu, vu, dt)
    return xn, yn, c3, dx, dy


@jit_parallel
def advect_rk3_shifted_carry(pos, vel, cell, imap, nbr, tri, nodes, cu, vu, dt, su, sv,
                             is_open, status):
    """``advect_rk3_shifted`` that also carries the mesh's velocity field along the shift:
    u_p ← u_p + ũ(RK3(x) + δ) − ũ(RK3(x)) (the end-of-step interpolant ũ), the first-order
    Taylor correction that SPH applies to shifted particles (Xu et al. 2009, Lind et al.
    2012). Without it a shifted particle takes its velocity to where the flow differs, and
    the next transfer advects the mesh's momentum by the shift. Particles that left through
    an open boundary (status 1) are not corrected."""
    n = pos.shape[0]
    for p in prange(n):
        xn, yn, c3, dx, dy = _rk3_and_shift(pos[p, 0], pos[p, 1], cell[p], imap, nbr, tri,
                                            nodes, cu, vu, dt, su, sv)
        ux0, uy0, cn = _velocity(xn, yn, c3, imap, nbr, tri, nodes, cu, vu)
        _land(p, xn + dx, yn + dy, cn, pos, cell, imap, nbr, tri, nodes, is_open, status)
        if status[p] != 1:
            ux1, uy1, _ = _velocity(pos[p, 0], pos[p, 1], cell[p], imap, nbr, tri, nodes,
                                    cu, vu)
            vel[p, 0] += ux1 - ux0
            vel[p, 1] += uy1 - uy0


@inline
def _land(p, xn, yn, c_guess, pos, cell, imap, nbr, tri, nodes, is_open, status):
    """Locate the particle's new position from ``c_guess`` and store it with its status."""
    c, s, t = walk(xn, yn, c_guess, imap, nbr, MAX_STEPS)
    st = 0
    if s == HIT_BOUNDARY:
        if is_open[t]:
            st = 1
        else:
            xn, yn = clamp_into(imap, tri, nodes, c, xn, yn)
            st = 2
    elif s != FOUND:
        st = 3
    pos[p, 0] = xn
    pos[p, 1] = yn
    cell[p] = c
    status[p] = st


@jit_parallel
def displace(pos, cell, imap, nbr, tri, nodes, cu, vu, is_open, status):
    """Moves every particle by the displacement field ũ(x_p) (one stage: the field is a small
    fraction of a cell), with the statuses of ``advect_rk3``."""
    n = pos.shape[0]
    for p in prange(n):
        x = pos[p, 0]
        y = pos[p, 1]
        dx, dy, c = _velocity(x, y, cell[p], imap, nbr, tri, nodes, cu, vu)
        _land(p, x + dx, y + dy, c, pos, cell, imap, nbr, tri, nodes, is_open, status)
