"""Free-surface noise: how much the surface and the air above it jitter about their smooth
motion.

Per gauge, the noise of η is the RMS of η minus its low-pass, a cubic Savitzky–Golay fit over a
sliding window (``window`` seconds): a wave whose period is several windows passes the filter
(a cubic fit over T/4 leaves under 0.1% of a sinusoid), while sample-to-sample jitter does not.
The air's speed just above the surface is sampled beside each gauge: the mean speed of the air
particles within the gauge's half-width in x and less than ``band`` above the surface the
gauge reads; its noise is measured the same way, and its RMS is reported too (at rest the air
should not move at all).
"""
from __future__ import annotations

import numpy as np

from ..jit import jit
from ..particles.state import AIR

NOISE_WINDOW = 0.5    # s: the low-pass window of the noise figures in summary.json


@jit
def air_speed_above(pos, vel, phase, xg, half_width, level, band):
    """Mean |u| of the air particles with |x − x_g| < half_width and level < y < level + band,
    per gauge (0 where there are none). Each particle visits only the gauges whose strip holds
    it (the gauges sorted by x)."""
    ng = xg.shape[0]
    order = np.argsort(xg)
    xs = xg[order]
    s = np.zeros(ng)
    n = np.zeros(ng)
    for p in range(pos.shape[0]):
        if phase[p] != AIR:
            continue
        x, y = pos[p, 0], pos[p, 1]
        j = np.searchsorted(xs, x - half_width)
        while j < ng and xs[j] < x + half_width:
            g = order[j]
            if level[g] < y < level[g] + band:
                s[g] += np.sqrt(vel[p, 0] ** 2 + vel[p, 1] ** 2)
                n[g] += 1.0
            j += 1
    for g in range(ng):
        if n[g] > 0:
            s[g] /= n[g]
    return s


def high_pass_rms(t: np.ndarray, v: np.ndarray, window: float) -> float | None:
    """RMS of v minus its cubic Savitzky–Golay low-pass over ``window`` seconds (uniform
    sampling assumed, as the output interval gives); None if the record is shorter than two
    windows or the window holds fewer than 5 samples."""
    from scipy.signal import savgol_filter

    t, v = np.asarray(t, dtype=float), np.asarray(v, dtype=float)
    if len(t) < 2:
        return None
    dt = float(np.median(np.diff(t)))
    n = int(round(window / dt)) | 1            # odd
    if n < 5 or len(t) < 2 * n:
        return None
    low = savgol_filter(v, n, 3, mode="interp")
    return float(np.sqrt(np.mean((v - low) ** 2)))


class SurfaceNoise:
    """Samples the air speed above each gauge with the gauges' η; ``summary`` gives the
    noise figures for summary.json."""

    def __init__(self, gauge_x, half_width: float, band: float, window: float):
        self.x = np.asarray(gauge_x, dtype=np.float64)
        self.half_width, self.band, self.window = float(half_width), float(band), float(window)
        self.t: list[float] = []        # the air's samples (since the start or the restart)
        self.air: list[np.ndarray] = []

    def sample(self, t: float, particles, eta: np.ndarray, still_level: float) -> None:
        level = np.asarray(eta, dtype=np.float64) + still_level
        self.t.append(float(t))
        self.air.append(air_speed_above(particles.pos, particles.vel, particles.phase, self.x,
                                        self.half_width, level, self.band))

    def summary(self, t_eta: np.ndarray, eta: np.ndarray) -> dict:
        """The figures from the gauges' whole record (t_eta, eta (n, n_gauges)) and the air
        samples taken by this object (from ``air_from_t``: a restart begins them anew)."""
        t = np.array(self.t)
        air = np.array(self.air, dtype=float).reshape(len(t), len(self.x))
        eta = np.asarray(eta, dtype=float).reshape(len(t_eta), len(self.x))
        keys = [f"x{x:g}" for x in self.x]
        return {"surface_noise": {
            "window_s": self.window, "air_band_m": self.band,
            "air_from_t": float(t[0]) if len(t) else None,
            "eta_rms_m": {k: high_pass_rms(t_eta, eta[:, i], self.window)
                          for i, k in enumerate(keys)},
            "air_speed_noise_m_s": {k: high_pass_rms(t, air[:, i], self.window)
                                    for i, k in enumerate(keys)},
            "air_speed_rms_m_s": {k: float(np.sqrt(np.mean(air[:, i] ** 2))) if len(t)
                                  else None for i, k in enumerate(keys)},
        }}
