"""The wavemaker's own reading of the surface: η just in front of the paddle, for active
absorption (``waves.active_absorption``)."""
from __future__ import annotations

from ..jit import jit
from ..particles.state import WATER


@jit
def _paddle_column(pos, phase, area, X, h):
    out = 0.0
    for p in range(pos.shape[0]):
        if phase[p] != WATER:
            continue
        s = pos[p, 0] - X
        if 0.0 <= s < h:
            out += area * 2.0 * (1.0 - s / h) / h
    return out


def paddle_elevation(particles, X: float, width: float, still_depth: float) -> float:
    """η just in front of the paddle at x = X: the water column under the one-sided hat
    kernel W(s) = 2 (1 − s/h)/h on 0 ≤ s = x − X < h (flat bed at the paddle), for the
    paddle's active absorption. Particles do not cross the paddle, and the kernel's far edge
    goes to zero, so the reading has no counting noise."""
    return float(_paddle_column(particles.pos, particles.phase, particles.area, float(X),
                                float(width))) - still_depth
