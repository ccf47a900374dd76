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


def running_median3(x: np.ndarray) -> np.ndarray:
    """The median of each sample and its two neighbours (the ends keep their own value): a
    single sample that jumps is replaced by its neighbours' level, a change that lasts two
    samples or more is kept."""
    x = np.asarray(x, dtype=float)
    if x.size < 3:
        return x.copy()
    m = np.median(np.stack([x[:-2], x[1:-1], x[2:]]), axis=0)
    return np.concatenate([x[:1], m, x[-1:]])


def runup_metrics(t, shoreline_x, runup) -> dict:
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


def runup_metrics_from_csv(path) -> dict:
    """:func:`runup_metrics` on a run's probes.csv (the columns ``RunupGauge.columns``)."""
    from ..output.timeseries import read_csv_series

    try:
        cols, data = read_csv_series(path)
        i, j = cols.index("runup_shoreline_x_m"), cols.index("runup_m")
    except (OSError, ValueError) as err:
        return {"runup_max": None, "runup_max_reason": f"{path}: {err}"}
    return runup_metrics(data[:, 0], data[:, i], data[:, j])
