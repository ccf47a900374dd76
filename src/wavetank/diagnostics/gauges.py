"""Free-surface gauges measured from the particles.

η at gauge x_g is the water column height: the water area per unit length near x_g, found with a
hat kernel W(s) = (1 − |s|/h)/h of half-width h, η + d = Σ_water A_p W(x_p − x_g) / ∫_Ω W. The
division by the part of the kernel inside the flume keeps gauges on the walls unbiased. A
particle crossing the kernel's edge changes η smoothly, so the gauge has no counting noise.

Over a bed z_b(x) (``bed``, a :class:`wavetank.mesh.bed.BedProfile`) the column holds water
from the bed up: η = column height + z̄_b(x_g) − still level, with z̄_b the bed's mean under
the same kernel and the still level measured from y = 0 (for a flat bed at 0 it is the still
depth, and nothing changes).

That count reads any change of the water's particle density as elevation: where the particles
crowd under the surface (a long wave can pack them to twice their seeded density) the column
holds more particle area than its height. The **water-fraction gauge** (``method =
"fraction"``, :func:`surface_level`) does not: it measures where the water is, not how much
particle area there is. On nodes y_j = y_0 + j Δy it forms the water fraction

    φ_j = Σ_water W(x_p − x_g) T_j(y_p) / Σ_all W(x_p − x_g) T_j(y_p)

(W the same hat in x, T_j the hat of half-width Δy at y_j; air and water particles both count
in the denominator), and integrates it: level = y_0 + Σ_j φ_j m_j, m_j = ∫T_j (Δy, Δy/2 at the
ends), η = level − still level. Where the particle density is uniform across each node's
support the sum is exact for any level, so the gauge has no quantisation; a uniform change of
density cancels in the ratio. Where a gap with no particles, wider than a node's support,
separates the water from the air (seen at the reduced standing wave's antinode: 0.076 m at
Δy = 0.05 m), φ jumps from 1 to 0 between two nodes and the level reads the gap's middle
to within Δy/2. Nodes no particle reaches count as solid (φ = 1) below the lowest
reached node, else as their lower neighbour: under a bed the column is solid. The paddle and
the walls cut both sums alike, so no edge correction is needed.
"""
from __future__ import annotations

import numpy as np

from ..jit import inline, jit
from ..particles.state import WATER


@jit
def _column_heights(pos, phase, area, xg, h, length):
    out = np.zeros(xg.shape[0])
    for p in range(pos.shape[0]):
        if phase[p] != WATER:
            continue
        x = pos[p, 0]
        for g in range(xg.shape[0]):
            s = abs(x - xg[g])
            if s < h:
                out[g] += area * (1.0 - s / h) / h
    for g in range(xg.shape[0]):
        # ∫ W over [0, L] ∩ [x_g - h, x_g + h]
        lo = max(0.0, xg[g] - h) - xg[g]
        hi = min(length, xg[g] + h) - xg[g]
        w = _hat_integral(hi, h) - _hat_integral(lo, h)
        out[g] /= w
    return out


@jit
def _hat_integral(s, h):
    """∫_0^s (1 − |r|/h)/h dr for |s| ≤ h (odd in s)."""
    a = abs(s)
    v = (a - 0.5 * a * a / h) / h
    return v if s >= 0 else -v


def surface_elevation(particles, x_gauges, half_width: float, length: float,
                      still_depth: float, bed=None, bed_mean=None, *,
                      fraction: tuple[float, float, float] | None = None) -> np.ndarray:
    """η at each gauge (m above still water). With a ``bed``, ``still_depth`` is the still
    level above y = 0; ``bed_mean`` may pass the kernel means of the bed at the gauges (they
    depend on the gauges only). ``fraction = (y_bottom, y_top, Δy)`` measures with the
    water-fraction gauge (:func:`surface_level`) instead of the particle count."""
    xg = np.asarray(x_gauges, dtype=np.float64)
    if xg.size == 0:
        return np.zeros(0)
    if fraction is not None:
        return surface_level(particles, xg, half_width, *fraction) - still_depth
    col = _column_heights(particles.pos, particles.phase, particles.area, xg, half_width, length)
    if bed is None:
        return col - still_depth
    if bed_mean is None:
        bed_mean = bed.kernel_mean(xg, half_width, 0.0, length)
    return col + bed_mean - still_depth


@inline
def _node_row(y, y0, dy, ny):
    """The lower node j of the pair whose hats T_j, T_{j+1} hold height y, and y's fraction f
    of the way to the upper one (clamped to the nodes' range)."""
    r = (y - y0) / dy
    j = int(np.floor(r))
    if j < 0:
        return 0, 0.0
    if j > ny - 2:
        return ny - 2, 1.0
    return j, r - j


@inline
def _deposit(ww, wa, g, j, f, wx, water):
    wa[g, j] += wx * (1.0 - f)
    wa[g, j + 1] += wx * f
    if water:
        ww[g, j] += wx * (1.0 - f)
        ww[g, j + 1] += wx * f


@jit
def _fraction_sums(pos, phase, xg, h, y0, dy, ny):
    """Σ_water and Σ_all of W(x_p − x_g) T_j(y_p) on ny nodes per gauge."""
    ng = xg.shape[0]
    ww = np.zeros((ng, ny))
    wa = np.zeros((ng, ny))
    for p in range(pos.shape[0]):
        x = pos[p, 0]
        j, f = _node_row(pos[p, 1], y0, dy, ny)
        water = phase[p] == WATER
        for g in range(ng):
            s = abs(x - xg[g])
            if s < h:
                _deposit(ww, wa, g, j, f, 1.0 - s / h, water)
    return ww, wa


@jit
def _fraction_sums_grid(pos, phase, x0, dx, n, h, y0, dy, ny):
    """:func:`_fraction_sums` for gauges x0 + g dx, g < n (a profile): each particle visits
    only the gauges its hat reaches."""
    ww = np.zeros((n, ny))
    wa = np.zeros((n, ny))
    for p in range(pos.shape[0]):
        x = pos[p, 0]
        j, f = _node_row(pos[p, 1], y0, dy, ny)
        water = phase[p] == WATER
        lo = max(0, int(np.ceil((x - h - x0) / dx)))
        hi = min(n - 1, int(np.floor((x + h - x0) / dx)))
        for g in range(lo, hi + 1):
            s = abs(x - (x0 + g * dx))
            if s < h:
                _deposit(ww, wa, g, j, f, 1.0 - s / h, water)
    return ww, wa


def _integrate_fraction(ww, wa, y0, dy):
    """level = y_0 + Σ_j φ_j m_j for each row of the sums (see the module's docstring)."""
    ng, ny = wa.shape
    level = np.full(ng, y0)
    m = np.full(ny, dy)
    m[0] = m[-1] = 0.5 * dy
    for g in range(ng):
        reached = wa[g] > 0.0
        phi = np.ones(ny)
        prev = 1.0
        for j in range(ny):
            if reached[j]:
                prev = ww[g, j] / wa[g, j]
            phi[j] = prev
        level[g] += float(phi @ m)
    return level


def surface_level(particles, x_gauges, half_width: float, y_bottom: float, y_top: float,
                  dy: float) -> np.ndarray:
    """The free surface's level (m above y = 0) at each gauge from the water fraction on nodes
    Δy apart from ``y_bottom`` to ``y_top`` (the module's docstring)."""
    xg = np.asarray(x_gauges, dtype=np.float64)
    if xg.size == 0:
        return np.zeros(0)
    ny = max(2, int(np.ceil((y_top - y_bottom) / dy)) + 1)
    ww, wa = _fraction_sums(particles.pos, particles.phase, xg, float(half_width),
                            float(y_bottom), float(dy), ny)
    return _integrate_fraction(ww, wa, float(y_bottom), float(dy))


@jit
def _profile(pos, phase, area, x0, dx, n, h):
    out = np.zeros(n)
    for p in range(pos.shape[0]):
        if phase[p] != WATER:
            continue
        x = pos[p, 0]
        lo = int(np.ceil((x - h - x0) / dx))
        hi = int(np.floor((x + h - x0) / dx))
        if lo < 0:
            lo = 0
        if hi > n - 1:
            hi = n - 1
        for g in range(lo, hi + 1):
            s = abs(x - (x0 + g * dx))
            if s < h:
                out[g] += area * (1.0 - s / h) / h
    return out


def surface_profile(particles, x_start: float, x_end: float, spacing: float,
                    half_width: float, still_depth: float, bed=None, *,
                    fraction: tuple[float, float, float] | None = None):
    """η(x) on a uniform grid from ``x_start`` to ``x_end`` (the same hat kernel as the gauges,
    normalised by its part inside [x_start, x_end]). Returns (x, η). With a ``bed``,
    ``still_depth`` is the still level above y = 0. ``fraction = (y_bottom, y_top, Δy)``
    measures with the water fraction, as :func:`surface_level`."""
    n = int(np.floor((x_end - x_start) / spacing)) + 1
    x = x_start + spacing * np.arange(n)
    if fraction is not None:
        y0, y1, dy = (float(v) for v in fraction)
        ny = max(2, int(np.ceil((y1 - y0) / dy)) + 1)
        ww, wa = _fraction_sums_grid(particles.pos, particles.phase, float(x_start),
                                     float(spacing), n, float(half_width), y0, dy, ny)
        return x, _integrate_fraction(ww, wa, y0, dy) - still_depth
    col = _profile(particles.pos, particles.phase, particles.area, x_start, spacing, n,
                   half_width)
    lo = np.maximum(x_start, x - half_width) - x
    hi = np.minimum(x_end, x + half_width) - x
    w = _hat_cdf(hi, half_width) - _hat_cdf(lo, half_width)
    if bed is None:
        return x, col / w - still_depth
    return x, col / w + bed.kernel_mean(x, half_width, x_start, x_end) - still_depth


def _hat_cdf(s, h):
    a = np.abs(s)
    v = (a - 0.5 * a * a / h) / h
    return np.sign(s) * v


@jit
def _column_tops(pos, phase, x0, width, n):
    top = np.full(n, -np.inf)
    for p in range(pos.shape[0]):
        if phase[p] != WATER:
            continue
        b = int((pos[p, 0] - x0) / width)
        if 0 <= b < n and pos[p, 1] > top[b]:
            top[b] = pos[p, 1]
    return top


def surface_volume(particles, x_start: float, x_end: float, width: float, bed=None) -> float:
    """Water area under the free surface (m² per m width, flat bed at y = 0, else above
    ``bed``) from the highest water particle in columns of ``width``: unlike the particle count
    (n A_p), it falls when the water's particles crowd together, so it measures the volume the
    water really fills. (Under an overturning jet it counts the trapped air as water.)"""
    n = max(1, int(np.floor((x_end - x_start) / width)))
    w = (x_end - x_start) / n
    top = _column_tops(particles.pos, particles.phase, x_start, w, n)
    if bed is None:
        top = np.where(np.isfinite(top), top, 0.0)
        return float(top.sum() * w)
    edges = x_start + w * np.arange(n + 1)
    zb = bed.integral(edges[:-1], edges[1:]) / w          # the bed's mean in each column
    top = np.where(np.isfinite(top), np.maximum(top, zb), zb)
    return float(np.sum(top - zb) * w)
