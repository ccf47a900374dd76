"""Wave-train analysis of gauge records: wave heights, spectra, incident and reflected waves.

* ``zero_crossing_heights(t, eta)``: the height (crest − trough) of every wave between
  successive zero up-crossings; ``mean_height`` their mean over a time window.
* ``harmonic_heights(t, eta, period, t_from, t_to)``: a least-squares fit of the mean, the
  first and the second harmonic over the whole periods of a window. 2|a₁| is the height
  linear wavemaker theory predicts; a crest-to-trough height also carries the second
  harmonics (bound and free), which at kd = 0.5, H/d = 0.1 are 15–30% of a₁.
* ``spectrum(t, eta)``: the one-sided variance density S(f) (m² s) of a uniformly sampled
  record (periodogram, Hann window, averaged over ``segments``); ``spectral_hs`` = 4 √m0.
* ``incident_reflected(t, etas, xs, depth)``: the least-squares split of an array of ≥ 2
  gauges into an incident (+x) and a reflected (−x) wave, frequency by frequency (Goda &
  Suzuki 1976 for two gauges; with more it is the Mansard & Funke 1980 least-squares fit). Each
  gauge's complex amplitude A_g(ω) of η = Re(A e^{iωt}) is fitted by
  a_I e^{−i k x_g} + a_R e^{+i k x_g}; the reflection coefficient is
  K_r = √(Σ|a_R|² / Σ|a_I|²) over the frequencies with energy. Frequencies where the gauge
  spacing is close to a multiple of half a wavelength (|sin kΔx| < 0.1 for two gauges) are
  left out: there the split is singular.
"""
from __future__ import annotations

import numpy as np

from ..waves.linear import wavenumber


def zero_crossing_heights(t, eta):
    """(times of the up-crossings that start each wave, heights)."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    eta = eta - eta.mean()
    up = np.flatnonzero((eta[:-1] < 0.0) & (eta[1:] >= 0.0))
    if up.size < 2:
        return np.zeros(0), np.zeros(0)
    tc = t[up] - eta[up] * (t[up + 1] - t[up]) / (eta[up + 1] - eta[up])
    H = np.array([eta[a:b + 1].max() - eta[a:b + 1].min() for a, b in zip(up[:-1], up[1:])])
    return tc[:-1], H


def mean_height(t, eta, t_from: float, t_to: float) -> float | None:
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    sel = (t >= t_from) & (t <= t_to)
    _, H = zero_crossing_heights(t[sel], eta[sel])
    return float(H.mean()) if H.size else None


def harmonic_heights(t, eta, period: float, t_from: float, t_to: float) -> dict | None:
    """{"first": 2|a₁|, "second": 2|a₂|, "mean": the mean level} of η over the whole periods
    in [t_from, t_to] (least squares on 1, cos/sin ωt, cos/sin 2ωt); None under one period."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    n_per = int((t_to - t_from) / period)
    if n_per < 1:
        return None
    sel = (t >= t_to - n_per * period) & (t <= t_to)
    if sel.sum() < 10:
        return None
    w = 2.0 * np.pi / period
    ts = t[sel]
    A = np.stack([np.ones_like(ts), np.cos(w * ts), np.sin(w * ts),
                  np.cos(2 * w * ts), np.sin(2 * w * ts)], axis=1)
    c, *_ = np.linalg.lstsq(A, eta[sel], rcond=None)
    return {"first": float(2.0 * np.hypot(c[1], c[2])),
            "second": float(2.0 * np.hypot(c[3], c[4])), "mean": float(c[0]),
            "periods": n_per}


def spectrum(t, eta, segments: int = 1):
    """(f, S(f)) one-sided, m² s; ∫ S df = the variance of η."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    dt = float(np.mean(np.diff(t)))
    n = eta.size // segments
    if n < 8:
        raise ValueError("the record is too short for a spectrum")
    w = np.hanning(n)
    acc = 0.0
    for s in range(segments):
        x = eta[s * n:(s + 1) * n]
        X = np.fft.rfft((x - x.mean()) * w)
        acc = acc + np.abs(X) ** 2
    S = 2.0 * dt * acc / segments / np.sum(w * w)
    S[0] *= 0.5
    return np.fft.rfftfreq(n, dt), S


def spectral_hs(f, S, f_min: float = 0.0, f_max: float = np.inf) -> float:
    sel = (f >= f_min) & (f <= f_max)
    return float(4.0 * np.sqrt(np.trapezoid(S[sel], f[sel])))


def incident_reflected(t, etas, xs, depth: float, g: float = 9.81,
                       f_min: float = 0.0, f_max: float = np.inf) -> dict:
    """Split gauges at ``xs`` (records ``etas``, shape (n_gauges, n_t), uniform t) into incident
    and reflected waves. Returns K_r, the incident and reflected spectra and the
    incident/reflected significant heights."""
    t = np.asarray(t, float)
    E = np.asarray(etas, float)
    xs = np.asarray(xs, float)
    if E.shape[0] < 2 or E.shape[0] != xs.size:
        raise ValueError("incident_reflected needs at least two gauges and one x per record")
    n = t.size
    dt = float(np.mean(np.diff(t)))
    A = np.fft.rfft(E - E.mean(axis=1, keepdims=True), axis=1) * (2.0 / n)
    f = np.fft.rfftfreq(n, dt)
    keep = (f > 0) & (f >= f_min) & (f <= f_max)
    aI = np.zeros(f.size, complex)
    aR = np.zeros(f.size, complex)
    ok = np.zeros(f.size, bool)
    for j in np.flatnonzero(keep):
        k = wavenumber(2 * np.pi * f[j], depth, g)
        M = np.stack([np.exp(-1j * k * xs), np.exp(1j * k * xs)], axis=1)
        if xs.size == 2 and abs(np.sin(k * (xs[1] - xs[0]))) < 0.1:
            continue
        sol, *_ = np.linalg.lstsq(M, A[:, j], rcond=None)
        aI[j], aR[j] = sol
        ok[j] = True
    eI, eR = np.abs(aI[ok]) ** 2, np.abs(aR[ok]) ** 2
    if eI.sum() == 0:
        raise ValueError("no incident energy in the frequency band")
    df = f[1] - f[0]
    return {"reflection_coefficient": float(np.sqrt(eR.sum() / eI.sum())),
            "hs_incident": float(4.0 * np.sqrt(0.5 * eI.sum())),
            "hs_reflected": float(4.0 * np.sqrt(0.5 * eR.sum())),
            "f": f[ok], "S_incident": 0.5 * eI / df, "S_reflected": 0.5 * eR / df}
