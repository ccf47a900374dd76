"""The bed z_b(x): a polyline of (x, z) points with x strictly increasing (a profile that turns
back would cross itself), from the flume's start to its far wall. Flat (z = 0) by default.

Everything a bed-aware diagnostic needs is here and exact for the polyline: the height at x,
its integral and mean over an interval, the still-water level that holds a given water area,
and the potential energy of that still state.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class BedProfile:
    x: np.ndarray            # (n,) strictly increasing, x[0] = 0, x[-1] = L
    z: np.ndarray            # (n,) bed height above y = 0

    def __post_init__(self):
        x = np.ascontiguousarray(self.x, dtype=np.float64)
        z = np.ascontiguousarray(self.z, dtype=np.float64)
        if x.ndim != 1 or x.shape != z.shape or x.size < 2:
            raise ValueError("a bed needs at least two (x, z) points")
        if np.any(np.diff(x) <= 0.0):
            raise ValueError("the bed's x must increase strictly")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z", z)

    @classmethod
    def flat(cls, length: float, z: float = 0.0) -> "BedProfile":
        return cls(np.array([0.0, float(length)]), np.array([float(z), float(z)]))

    # ---- shape ----------------------------------------------------------------------------
    @property
    def length(self) -> float:
        return float(self.x[-1])

    @property
    def is_flat(self) -> bool:
        return bool(np.all(self.z == self.z[0]))

    def __call__(self, x):
        """z_b at x (array-friendly; constant beyond the ends)."""
        return np.interp(x, self.x, self.z)

    def slopes(self) -> np.ndarray:
        """dz/dx of each segment."""
        return np.diff(self.z) / np.diff(self.x)

    def range_on(self, a: float, b: float) -> tuple[float, float]:
        """(min z, max z) over [a, b]."""
        inside = (self.x > a) & (self.x < b)
        zs = np.concatenate([self(np.array([a, b])), self.z[inside]])
        return float(zs.min()), float(zs.max())

    def front_slope(self) -> tuple[float, float, float]:
        """The first rising face seen from x = 0: (tan β, x_toe, x_top) of the first run of
        consecutive rising segments, tan β their mean slope (rise / run). (0, nan, nan) if the
        bed never rises."""
        s = self.slopes()
        up = np.flatnonzero(s > 0.0)
        if up.size == 0:
            return 0.0, float("nan"), float("nan")
        i0 = int(up[0])
        i1 = i0
        while i1 + 1 < s.size and s[i1 + 1] > 0.0:
            i1 += 1
        x0, x1 = self.x[i0], self.x[i1 + 1]
        return float((self.z[i1 + 1] - self.z[i0]) / (x1 - x0)), float(x0), float(x1)

    # ---- integrals ------------------------------------------------------------------------
    def _knots(self, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
        inside = (self.x > a) & (self.x < b)
        xs = np.concatenate([[a], self.x[inside], [b]])
        return xs, self(xs)

    def integral(self, a, b):
        """∫_a^b z_b dx (exact for the polyline; a, b scalars or arrays of equal shape)."""
        a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
        # the antiderivative at the knots, then linear pieces between
        F = np.concatenate([[0.0], np.cumsum(0.5 * (self.z[1:] + self.z[:-1]) * np.diff(self.x))])

        def prim(t):
            t = np.clip(t, self.x[0], self.x[-1])
            i = np.clip(np.searchsorted(self.x, t, side="right") - 1, 0, self.x.size - 2)
            zt = self(t)
            return F[i] + 0.5 * (self.z[i] + zt) * (t - self.x[i])

        # beyond the ends the bed is constant
        lo_ext = np.minimum(b, self.x[0]) - np.minimum(a, self.x[0])
        hi_ext = np.maximum(b, self.x[-1]) - np.maximum(a, self.x[-1])
        out = prim(b) - prim(a) + self.z[0] * lo_ext + self.z[-1] * hi_ext
        return out if out.ndim else float(out)

    def mean(self, a, b):
        """The bed's mean height over [a, b] (a < b)."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        return self.integral(a, b) / (b - a)

    def water_area(self, level: float, a: float = 0.0, b: float | None = None) -> float:
        """∫_a^b (level − z_b)₊ dx: the area of still water at ``level`` over [a, b]."""
        b = self.length if b is None else b
        xs, zs = self._refined(level, a, b)
        h = np.maximum(level - zs, 0.0)
        return float(np.sum(0.5 * (h[1:] + h[:-1]) * np.diff(xs)))

    def still_level(self, area: float, a: float = 0.0, b: float | None = None) -> float:
        """The level η_s whose still water over [a, b] has this area (bisection where the bed
        rises above it; exact (area + ∫ z_b)/(b − a) where it does not)."""
        b = self.length if b is None else b
        zmin, zmax = self.range_on(a, b)
        level = (area + self.integral(a, b)) / (b - a)
        if level >= zmax:
            return float(level)
        lo, hi = zmin, level + (zmax - zmin) + area / (b - a) + 1.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if self.water_area(mid, a, b) < area:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-15 * max(1.0, abs(hi)):
                break
        return float(0.5 * (lo + hi))

    def still_potential(self, level: float, a: float = 0.0, b: float | None = None) -> float:
        """∫_a^b ∫_{z_b}^{level} y dy dx over the wet part: Σ m g y of still water is
        ρ g times this (m³ per m width)."""
        b = self.length if b is None else b
        xs, zs = self._refined(level, a, b)
        z0, z1, dx = zs[:-1], zs[1:], np.diff(xs)
        wet = 0.5 * (z0 + z1) < level               # (crossings are knots: all or nothing)
        # ∫ ½(level² − z²) dx with z linear: ½ level² Δx − ⅙ (z0² + z0 z1 + z1²) Δx
        seg = 0.5 * level * level * dx - (z0 * z0 + z0 * z1 + z1 * z1) * dx / 6.0
        return float(np.sum(seg[wet]))

    def _refined(self, level: float, a: float, b: float):
        """Knots on [a, b] plus the points where the bed crosses ``level``."""
        xs, zs = self._knots(a, b)
        d0, d1 = zs[:-1] - level, zs[1:] - level
        cross = np.flatnonzero(d0 * d1 < 0.0)
        if cross.size:
            t = d0[cross] / (d0[cross] - d1[cross])
            xc = xs[cross] + t * (xs[cross + 1] - xs[cross])
            xs = np.sort(np.concatenate([xs, xc]))
            zs = self(xs)
        return xs, zs

    def kernel_mean(self, centres, half_width: float, lo: float, hi: float,
                    n: int = 33) -> np.ndarray:
        """The hat-kernel mean of z_b about each centre, over [c − h, c + h] ∩ [lo, hi]
        (what the gauges' column height is measured against). Simpson on n points."""
        c = np.asarray(centres, dtype=float)
        s = np.linspace(-1.0, 1.0, n)
        w = np.ones(n)
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        xs = c[..., None] + half_width * s
        k = (1.0 - np.abs(s)) * w * ((xs >= lo) & (xs <= hi))
        return np.sum(k * self(xs), axis=-1) / np.sum(k, axis=-1)
