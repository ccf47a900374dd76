"""Run-up gauge on a sloping bed: where the water's edge is on the beach, and how high.

The shoreline is the landward end of the water that touches the bed, found from the water
particles within ``layer`` of the bed (y − z_b(x) < layer, a couple of particle spacings): the
bed is cut into bins of ``bin_width`` along x, and walking landward from a bin that is always
wet (``x_wet``, seaward of the beach), the shoreline is the landward edge of the last wet bin
before two empty ones in a row (so one empty bin in a thin swash tongue does not end it, and a
drop left high on the beach does not count); ``x_wet`` defaults to the landward-most point where
the still water is half its greatest depth. The run-up is the bed's height there above the
still-water level: R = z_b(x_s) − y_s (negative in the run-down).

On an emerged beach's wet–dry line this is what a capacitance run-up wire laid on the slope
reads, to within one bin (the bin width sets the resolution: R to bin_width · slope).
"""
from __future__ import annotations

import math

import numpy as np

from ..particles.state import WATER


class RunupGauge:
    def __init__(self, bed, still_level: float, layer: float, bin_width: float,
                 x_wet: float | None = None, length: float | None = None):
        self.bed = bed
        self.still = float(still_level)
        self.layer, self.w = float(layer), float(bin_width)
        x = bed.x
        L = float(x[-1]) if length is None else float(length)
        xx = np.linspace(0.0, L, 4001)
        depth = self.still - bed(xx)
        dry = np.flatnonzero(depth <= 0.0)
        if dry.size == 0:
            raise ValueError("probes.runup needs a beach: the bed never rises above the still "
                             "water (initial.depth); add a [bed] that emerges at the far end")
        self.x_still_shore = float(xx[dry[0]])
        # always wet: the landward-most point still half as deep as the deepest water
        deep = np.flatnonzero((depth >= 0.5 * depth.max()) & (xx < self.x_still_shore))
        self.x_wet = float(x_wet) if x_wet is not None else float(xx[deep[-1]])
        self.L = L

    def columns(self) -> list[str]:
        return ["runup_shoreline_x_m", "runup_m"]

    def shoreline(self, particles) -> float:
        """x (m) of the water's edge on the bed."""
        water = particles.phase == WATER
        p = particles.pos[water]
        near = p[:, 1] - self.bed(p[:, 0]) < self.layer
        x = p[near, 0]
        x = x[x >= self.x_wet]
        n = int(np.ceil((self.L - self.x_wet) / self.w)) + 1
        wet = np.zeros(n, dtype=bool)
        wet[np.minimum(((x - self.x_wet) / self.w).astype(np.int64), n - 1)] = True
        empty = ~wet
        gap = np.flatnonzero(empty[:-1] & empty[1:])
        last = (gap[0] - 1) if gap.size else n - 1
        if last < 0:
            return self.x_wet
        # the landward edge of the last wet bin, but no further than its farthest particle
        in_last = x[((x - self.x_wet) / self.w).astype(np.int64) == last]
        return float(in_last.max()) if in_last.size else self.x_wet + (last + 1) * self.w

    def sample(self, particles) -> list[float]:
        xs = self.shoreline(particles)
        return [xs, float(self.bed(np.array([xs]))[0]) - self.still]


def synolakis(height_over_depth: float, cot_beta: float) -> float:
    """R/d of a non-breaking solitary wave on a plane beach (Synolakis 1987, Eq. 28)."""
    return 2.831 * math.sqrt(cot_beta) * height_over_depth ** 1.25


def runup_metrics(run_dir, case) -> tuple[dict, tuple]:
    """Run-up figures of a finished beach run against Synolakis's law: the largest run-up R
    from ``probes.csv`` (``probes.runup``), the incident height at the toe gauge (the last
    one in ``gauges.csv``, on the wave's first passage), the reading of the tank at rest, and
    R/d over the law for the target height and for the toe height. Returns the figures and
    the series ``(t, R, shoreline x)``."""
    from pathlib import Path

    from ..output.timeseries import read_csv_series

    run_dir = Path(run_dir)
    cols, pr = read_csv_series(run_dir / "probes.csv")
    t = pr[:, 0]
    R = pr[:, cols.index("runup_m")]
    xs = pr[:, cols.index("runup_shoreline_x_m")]
    gcols, g = read_csv_series(run_dir / "gauges.csv")
    d = case.initial.depth
    bed = np.asarray(case.bed.points, dtype=float)
    slope = (bed[-1, 1] - bed[-2, 1]) / (bed[-1, 0] - bed[-2, 0])
    cot = 1.0 / slope
    toe = gcols[-1]
    H = case.wavemaker.height
    # the incident wave at the toe: its first passage (later the beach's reflection adds to it)
    eta = g[:, -1]
    first = int(np.flatnonzero(eta > 0.5 * H)[0])
    K = math.sqrt(3 * H / (4 * d ** 3))
    c = math.sqrt(9.81 * (d + H))
    win = (g[:, 0] >= g[first, 0]) & (g[:, 0] <= g[first, 0] + 2.0 / (K * c))
    H_toe = float(eta[win].max())
    t_toe = float(g[first, 0])
    # the shoreline before any wave: what the tank at rest reads (its creep up the slope)
    rest = (t >= 1.0) & (t <= t_toe - 0.5)
    baseline = float(np.mean(R[rest])) if rest.any() else float("nan")
    i = int(np.argmax(R))
    out = {"depth": d, "cot_beta": cot, "target_height": H, "toe_gauge": toe,
           "height_at_toe": H_toe, "height_at_toe_over_target": H_toe / H,
           "runup_max": float(R[i]), "runup_max_over_depth": float(R[i]) / d,
           "runup_time": float(t[i]), "shoreline_x_max": float(xs[i]),
           "runup_at_rest": baseline, "runup_at_rest_seeded": float(R[0]),
           "runup_max_above_rest_over_depth": (float(R[i]) - baseline) / d,
           "synolakis_target": synolakis(H / d, cot),
           "synolakis_toe": synolakis(H_toe / d, cot)}
    out["runup_over_synolakis_target"] = out["runup_max_over_depth"] / out["synolakis_target"]
    out["runup_over_synolakis_toe"] = out["runup_max_over_depth"] / out["synolakis_toe"]
    out["runup_above_rest_over_synolakis_toe"] = (out["runup_max_above_rest_over_depth"]
                                                  / out["synolakis_toe"])
    out["breaking_limit_height_over_depth"] = 0.818 * cot ** (-10.0 / 9.0)
    return out, (t, R, xs)


def running_median3(x: np.ndarray) -> np.ndarray:
    """The median of each sample and its two neighbours (the ends keep their own value): a
    single sample that jumps is replaced by its neighbours' level, a change that lasts two
    samples or more is kept."""
    x = np.asarray(x, dtype=float)
    if x.size < 3:
        return x.copy()
    m = np.median(np.stack([x[:-2], x[1:-1], x[2:]]), axis=0)
    return np.concatenate([x[:1], m, x[-1:]])


def runup_maximum(t, shoreline_x, runup) -> dict:
    """The summary's run-up figures from the gauge's record: the maximum run-up and its time
    and shoreline, taken from the 3-sample running median (one sample that jumps, as the
    shoreline does when a thin swash tongue drops out of the layer for a sample, cannot set
    the maximum); the raw maximum and the samples the median replaced are kept alongside."""
    t = np.asarray(t, dtype=float)
    R = np.asarray(runup, dtype=float)
    xs = np.asarray(shoreline_x, dtype=float)
    ok = np.isfinite(R) & np.isfinite(xs) & np.isfinite(t)
    t, R, xs = t[ok], R[ok], xs[ok]
    if t.size < 3:
        return {"runup_max": None,
                "runup_max_reason": f"{t.size} run-up samples (at least 3 are needed)"}
    Rm = running_median3(R)
    k = int(np.argmax(Rm))
    xm = running_median3(xs)
    return {"runup_max": float(Rm[k]), "runup_max_time": float(t[k]),
            "runup_max_shoreline_x": float(xm[k]), "runup_max_raw": float(R.max()),
            "runup_samples_replaced_by_median": int(np.count_nonzero(Rm != R))}


def runup_maximum_from_csv(path) -> dict:
    """:func:`runup_maximum` on a run's probes.csv (the columns ``RunupGauge.columns``)."""
    from ..output.timeseries import read_csv_series

    try:
        cols, data = read_csv_series(path)
        i, j = cols.index("runup_shoreline_x_m"), cols.index("runup_m")
    except (OSError, ValueError) as err:
        return {"runup_max": None, "runup_max_reason": f"{path}: {err}"}
    return runup_maximum(data[:, 0], data[:, i], data[:, j])
