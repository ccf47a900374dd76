"""Wave breaking from the particles: where and when the free surface becomes multi-valued.

Criterion (geometric, the one reported as ``breaking_*``): the water is binned into columns of
width 2 Δx_p and rows of height Δx_p. A column is *multi-valued* when, going up from the bed,
water is followed by a gap of at least ``gap`` (default: one cell, h = the mesh's median
√(2A), and at least 4 Δx_p) holding no water but at least ``min_air`` (2) air particles, with
at least ``min_above`` (10) water particles above it: water over air over water, i.e. an
overturned surface or a jet over a trapped air pocket. An event needs adjacent multi-valued
columns at least ``min_width`` wide (default: one cell h, at least 3 columns) within
``window`` of the crest (default 4 × the still-water depth at the paddle). Particle noise does
not count: a void inside the water holds no air, spray is fewer than 10 particles, and both are
smaller than a cell, which the mesh cannot resolve anyway. Breaking is the first sample with an
event; its position is the middle of the multi-valued region.

Why this one: the multi-valued surface is what the issue asks to see (a plunging jet), it is
unambiguous on particles (no interface reconstruction), and it needs no celerity estimate. The
kinematic criterion (crest particle speed u > crest celerity c) is recorded too, for
comparison: it fires at the instant the crest starts to overturn, a little before the surface is
multi-valued, but c comes from a straight-line fit to the crest track (±0.2 s) and is noisier.

Grilli, Svendsen & Subramanya (1997), J. Waterway Port Coastal Ocean Eng. 123(3), 102–112:
slope parameter S0 = 1.521 tan β / √(H0/h0) for a solitary wave of height H0 in depth h0
meeting a slope tan β; spilling S0 < 0.025, plunging 0.025 < S0 < 0.30, surging (collapsing)
0.30 < S0 < 0.37, no breaking beyond. Their fits of the breaking point,
H_b/h_b = 0.841 exp(6.421 S0) and h_b/h0 = 0.149 / S0^0.523, are quoted as recalled here.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import jit
from ..particles.state import WATER

#: columns of the per-sample record (``BreakingDetector.rows``)
ROW_FIELDS = ("t", "n_multivalued", "x_lo", "x_hi", "gap_max", "crest_x", "crest_eta",
              "crest_u")


@jit
def _columns(pos, vel, phase, x0, width, n_col, y0, dy, n_row, water, air, usum):
    """Per (column, row) counts of water and air particles and the sum of the water's
    horizontal velocity."""
    for p in range(pos.shape[0]):
        c = int(np.floor((pos[p, 0] - x0) / width))
        r = int(np.floor((pos[p, 1] - y0) / dy))
        if c < 0 or c >= n_col or r < 0 or r >= n_row:
            continue
        if phase[p] == WATER:
            water[c, r] += 1
            usum[c, r] += vel[p, 0]
        else:
            air[c, r] += 1


@jit
def _multivalued(water, air, gap_rows, min_air, min_above, bridge_rows, flag, gap_height,
                 surface):
    """flag[c] = 1 where column c has water, then ≥ gap_rows rows of no water holding
    ≥ min_air air particles, then ≥ min_above water particles above; gap_height[c] the largest
    such gap (rows). surface[c]: the top row of the water connected to the bottom of the
    column (gaps shorter than bridge_rows bridged), -1 if the column is dry: the free surface
    without the spray or a jet above it."""
    n_col, n_row = water.shape
    for c in range(n_col):
        above = np.zeros(n_row + 1, dtype=np.int64)      # water in rows r.. (suffix sums)
        for r in range(n_row - 1, -1, -1):
            above[r] = above[r + 1] + water[c, r]
        seen_water = False
        connected = True
        top = -1
        run = 0
        run_air = 0
        best = 0
        for r in range(n_row):
            if water[c, r] > 0:
                if seen_water and run >= gap_rows and run_air >= min_air \
                        and above[r] >= min_above:
                    if run > best:
                        best = run
                if connected:
                    top = r
                seen_water = True
                run = 0
                run_air = 0
            elif seen_water:
                run += 1
                run_air += air[c, r]
                if run >= bridge_rows:
                    connected = False
        surface[c] = top
        if best > 0:
            flag[c] = 1
            gap_height[c] = best


def _clusters(flag: np.ndarray, min_columns: int) -> list[tuple[int, int]]:
    """(first, last) column of each run of ≥ min_columns flagged columns."""
    out = []
    c, n = 0, flag.size
    while c < n:
        if flag[c]:
            s = c
            while c + 1 < n and flag[c + 1]:
                c += 1
            if c - s + 1 >= min_columns:
                out.append((s, c))
        c += 1
    return out


class BreakingDetector:
    """Samples the particles on a fixed column grid over [0, L] and keeps one row per sample
    (``ROW_FIELDS``): the multi-valued region, the crest (its elevation: the highest water
    connected to the bed, 5-column median, so spray does not count; its position: the middle of
    the columns within 90 % of that) and the crest's particle speed (the water in its top two
    rows)."""

    def __init__(self, length: float, height: float, spacing: float, bed, still_level: float,
                 cell_size: float | None = None, window: float | None = None,
                 min_air: int = 2, min_above: int = 10):
        self.width = 2.0 * spacing
        self.dy = spacing
        self.n_col = max(1, int(math.floor(length / self.width)))
        self.width = length / self.n_col
        self.n_row = max(1, int(math.ceil(height / self.dy)))
        h = cell_size if cell_size is not None else 4.0 * spacing
        self.gap_rows = max(4, int(math.ceil(h / self.dy)))
        self.min_columns = max(3, int(math.ceil(h / self.width)))
        self.min_air, self.min_above = min_air, min_above
        self.window = window if window is not None else 4.0 * (still_level - float(bed(0.0)))
        self.x = (np.arange(self.n_col) + 0.5) * self.width
        self.still_level = float(still_level)
        self.bed = bed
        self.rows: list[tuple] = []

    def sample(self, t: float, particles) -> tuple:
        """One row from the particles (water and air)."""
        return self._sample(t, particles.pos, particles.vel, particles.phase, self.min_air)

    def sample_water(self, t: float, water_pos, water_u=None) -> tuple:
        """One row from the water particles alone (e.g. saved frames): the gap is then only
        required to hold no water, which on a mesh without empty cells means it holds air."""
        pos = np.ascontiguousarray(water_pos, dtype=np.float64)
        vel = np.zeros_like(pos)
        if water_u is not None:
            vel[:, 0] = water_u
        return self._sample(t, pos, vel, np.full(pos.shape[0], WATER, np.int8), 0)

    def connected_area(self, water_pos, x_start: float = 0.0) -> float:
        """Water area (m² per m) under the bed-connected surface (spray, and a jet over a
        cavity, left out), from the columns' top rows over [x_start, L]: like the surface
        volume, it falls when the particles crowd, but spray does not raise it."""
        pos = np.ascontiguousarray(water_pos, dtype=np.float64)
        water = np.zeros((self.n_col, self.n_row), dtype=np.int32)
        usum = np.zeros((self.n_col, self.n_row))
        _columns(pos, np.zeros_like(pos), np.full(pos.shape[0], WATER, np.int8), 0.0,
                 self.width, self.n_col, 0.0, self.dy, self.n_row, water, np.zeros_like(water),
                 usum)
        surf = np.zeros(self.n_col, dtype=np.int64)
        _multivalued(water, np.zeros_like(water), self.gap_rows, 0, self.min_above, 3,
                     np.zeros(self.n_col, np.int8), np.zeros(self.n_col, np.int64), surf)
        edges = self.width * np.arange(self.n_col + 1)
        zb = self.bed.integral(edges[:-1], edges[1:]) / self.width
        top = np.where(surf >= 0, (surf + 1) * self.dy, zb)
        keep = edges[:-1] >= x_start - 1e-12
        return float(np.sum(np.maximum(top - zb, 0.0)[keep]) * self.width)

    def _sample(self, t, pos, vel, phase, min_air) -> tuple:
        water = np.zeros((self.n_col, self.n_row), dtype=np.int32)
        air = np.zeros_like(water)
        usum = np.zeros((self.n_col, self.n_row))
        _columns(pos, vel, phase, 0.0, self.width, self.n_col, 0.0, self.dy, self.n_row,
                 water, air, usum)
        flag = np.zeros(self.n_col, dtype=np.int8)
        gap_h = np.zeros(self.n_col, dtype=np.int64)
        surf = np.zeros(self.n_col, dtype=np.int64)
        _multivalued(water, air, self.gap_rows, min_air, self.min_above, 3, flag, gap_h, surf)
        # crest: the highest bed-connected water (spray and detached drops above a gap of
        # 3 rows do not count), 5-column median, at the middle of its row
        ty = np.where(surf >= 0, (surf + 0.5) * self.dy, -1e30)
        pad = np.concatenate([ty[:1], ty[:1], ty, ty[-1:], ty[-1:]])
        med = np.median(np.stack([pad[i:i + self.n_col] for i in range(5)]), axis=0)
        k = int(np.argmax(med))
        # the crest's particle speed: the water in the top two rows of the 5 columns
        lo, hi = max(0, k - 2), min(self.n_col, k + 3)
        num = den = 0.0
        for c in range(lo, hi):
            if surf[c] >= 0:
                r0 = max(0, surf[c] - 1)
                num += usum[c, r0:surf[c] + 1].sum()
                den += water[c, r0:surf[c] + 1].sum()
        crest_u = num / den if den > 0 else 0.0
        # the crest's position: the middle of the columns around the highest one that reach
        # 90 % of its elevation (the highest point alone wanders over a broad crest)
        cut = self.still_level + 0.9 * (med[k] - self.still_level)
        a, b = k, k
        while a > 0 and med[a - 1] >= cut:
            a -= 1
        while b < self.n_col - 1 and med[b + 1] >= cut:
            b += 1
        crest_x = 0.5 * (self.x[a] + self.x[b])
        flag[np.abs(self.x - crest_x) > self.window] = 0
        cl = _clusters(flag, self.min_columns)
        n_mv = int(sum(b - a + 1 for a, b in cl))
        if cl:
            a, b = max(cl, key=lambda ab: ab[1] - ab[0])
            x_lo, x_hi = float(self.x[a] - 0.5 * self.width), float(self.x[b] + 0.5 * self.width)
            gap_max = float(gap_h[a:b + 1].max() * self.dy)
        else:
            x_lo = x_hi = gap_max = float("nan")
        row = (float(t), n_mv, x_lo, x_hi, gap_max, float(crest_x),
               float(med[k] - self.still_level), float(crest_u))
        self.rows.append(row)
        return row

    def array(self) -> np.ndarray:
        return np.array(self.rows, dtype=float).reshape(-1, len(ROW_FIELDS))


def breaker_type(S0: float) -> str:
    """Grilli et al. (1997): the breaker type their slope parameter predicts."""
    if S0 < 0.025:
        return "spilling"
    if S0 < 0.30:
        return "plunging"
    if S0 < 0.37:
        return "surging"
    return "none"


def slope_parameter(tan_beta: float, H: float, d: float) -> float:
    """S0 = 1.521 tan β / √(H/d)."""
    return 1.521 * tan_beta / math.sqrt(H / d)


def breaking_metrics(rows: np.ndarray, bed, still_level: float, height: float,
                     depth: float, celerity_window: float = 0.2) -> dict:
    """The summary's breaking entries from a detector's rows (``ROW_FIELDS``).

    height, depth: the incident solitary wave's H and the still-water depth it starts in
    (at the paddle). tan β is the bar's front face (the first run of rising bed segments)."""
    tan_b, x_toe, x_top = bed.front_slope()
    out = {"breaking_criterion": "multi-valued free surface near the crest: water over an air "
                                 "gap of at least one cell over water, at least one cell wide",
           "breaking_time": None, "breaking_position": None, "breaking_depth": None,
           "breaking_extent": None, "breaking_crest_height": None,
           "max_crest_height_before_breaking": None,
           "kinematic_breaking_time": None, "kinematic_breaking_position": None,
           "front_slope_tan_beta": tan_b, "front_slope_x": [x_toe, x_top],
           "slope_parameter_S0": None, "breaker_type_predicted": None,
           "breaker_type_observed": None, "cavity_max_width": None, "cavity_max_height": None}
    if tan_b > 0.0 and height > 0.0 and depth > 0.0:
        S0 = slope_parameter(tan_b, height, depth)
        out["slope_parameter_S0"] = S0
        out["breaker_type_predicted"] = breaker_type(S0)
        if S0 < 0.37:                  # the fits cover the breaking waves (S0 below 0.37)
            out["breaking_depth_grilli_fit"] = 0.149 / S0 ** 0.523 * depth
            out["breaking_index_grilli_fit"] = 0.841 * math.exp(6.421 * S0)
        else:
            out["breaking_grilli_fit_reason"] = (f"S0 = {S0:.3g} > 0.37: Grilli et al. "
                                                 "predict no breaking, their fits do not "
                                                 "apply")
    else:
        out["slope_parameter_S0_reason"] = ("no rising front slope" if tan_b <= 0.0 else
                                            "no incident solitary wave height")
    rows = np.asarray(rows, dtype=float).reshape(-1, len(ROW_FIELDS))
    if rows.shape[0] == 0:
        out["breaking_time_reason"] = "no samples"
        return out
    t, n_mv, x_lo, x_hi, gap, cx, ceta, cu = rows.T
    hit = np.flatnonzero(n_mv > 0)
    if hit.size:
        i = int(hit[0])
        xb = 0.5 * (x_lo[i] + x_hi[i])
        out.update(breaking_time=float(t[i]), breaking_position=float(xb),
                   breaking_depth=float(still_level - bed(xb)),
                   breaking_extent=[float(x_lo[i]), float(x_hi[i])],
                   breaking_crest_height=float(ceta[max(i - 1, 0)]),
                   max_crest_height_before_breaking=float(ceta[:i + 1].max()))
        d_crest = float(still_level - bed(cx[int(np.argmax(ceta[:i + 1]))]))
        if d_crest > 0.0:
            out["breaking_index_observed"] = out["max_crest_height_before_breaking"] / d_crest
        else:
            out["breaking_index_observed"] = None
            out["breaking_index_observed_reason"] = "the highest crest was over a dry bed"
        # the size of the multi-valued region over the next 0.5 s: an overturned jet encloses
        # a cavity comparable with the wave height; spilling leaves only a frothy crest
        after = (t >= t[i]) & (t <= t[i] + 0.5) & (n_mv > 0)
        width = float(np.nanmax(x_hi[after] - x_lo[after]))
        cav_h = float(np.nanmax(gap[after]))
        out["cavity_max_width"], out["cavity_max_height"] = width, cav_h
        plunged = width >= 0.25 * height and cav_h >= 0.1 * height
        out["breaker_type_observed"] = "plunging" if plunged else "spilling"
    else:
        out["breaking_time_reason"] = (
            f"no multi-valued surface in {t.size} samples to t = {t[-1]:.4g} s (water over "
            "an air gap of at least one cell, at least one cell wide, within the crest's "
            "window); a breaker thinner than a cell, as in the swash, is not seen")
        out["breaker_type_observed_reason"] = out["breaking_time_reason"]
    # kinematic: crest particle speed beyond the crest celerity, on the bar (the paddle's
    # forming crest does not count), for two samples in a row; c is the slope of a straight-line
    # fit to the crest track over ± celerity_window
    over = cx >= (x_toe if np.isfinite(x_toe) else 0.0)
    c = np.full(t.size, np.nan)
    for k in range(t.size):
        w = np.abs(t - t[k]) <= celerity_window
        if w.sum() >= 5:
            c[k] = np.polyfit(t[w], cx[w], 1)[0]
    fast = np.isfinite(c) & (c > 0.0) & (ceta > 0.5 * height) & (cu > c) & over
    k2 = np.flatnonzero(fast[:-1] & fast[1:])
    if k2.size:
        k = int(k2[0])
        out["kinematic_breaking_time"] = float(t[k])
        out["kinematic_breaking_position"] = float(cx[k])
        out["kinematic_breaking_depth"] = float(still_level - bed(cx[k]))
    return out
