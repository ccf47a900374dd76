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
  left out: there the split is singular. With three or more gauges the residual of the fit
  measures what neither wave explains, and so what it adds to the reflected energy: noise
  of variance σ² per gauge, independent between gauges, adds σ² [(MᴴM)⁻¹]_RR to |a_R|² on
  average, and the residual r estimates σ² = |r|² / (n − 2) without bias. The split returns
  that share as ``reflection_noise_floor`` (the K_r noise alone would read) and K_r with it
  taken out, ``reflection_coefficient_noise_corrected`` (0 where the reflection is no
  larger: not resolved). A residual that is coherent between gauges (bound harmonics, a sea
  that changes across the array) is not noise in this sense; more gauges are the check.
* ``incident_reflected_harmonic(t, etas, xs, period, depth)``: the same split for a regular
  wave at its own frequency only: each gauge's first-harmonic amplitude (least squares over
  whole periods, with the mean and the second harmonic in the fit), then a_I and a_R. Slow
  changes of the train (a front, a modulation) put energy beside the wave's frequency, where
  the band split reads part of it as reflected; at the frequency itself they average out.
  With three or more gauges ``fit_wavenumber`` also finds the k that fits the array best (the
  wave the model makes may travel slower than linear theory's), and reports K_r with it.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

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
    c = _harmonic_fit(t[sel], eta[sel], period)
    return {"first": float(2.0 * np.hypot(c[1], c[2])),
            "second": float(2.0 * np.hypot(c[3], c[4])), "mean": float(c[0]),
            "periods": n_per}


def spectrum(t, eta, segments: int = 1, taper: bool = True):
    """(f, S(f)) one-sided, m² s; ∫ S df = the variance of η. Each segment Hann-tapered, or
    with ``taper=False`` not (right for a record that is one period of a periodic signal:
    each component then falls on its own bin exactly)."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    dt = float(np.mean(np.diff(t)))
    n = eta.size // segments
    if n < 8:
        raise ValueError("the record is too short for a spectrum")
    w = np.hanning(n) if taper else np.ones(n)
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
                       f_min: float = 0.0, f_max: float = np.inf,
                       bound_from: float | None = None) -> dict:
    """Split gauges at ``xs`` (records ``etas``, shape (n_gauges, n_t), uniform t) into incident
    and reflected waves. Returns K_r, the incident and reflected spectra and the
    incident/reflected significant heights.

    With ``bound_from`` and four or more gauges, each frequency f ≥ ``bound_from`` is fitted
    with a third wave: an incident bound (second-order) wave locked to the free waves at f/2,
    travelling with 2 k(f/2) instead of k(f). That is exact for a component's own second
    harmonic and close for the sums f₁ + f₂ = f of a narrow-band sea (k₁ + k₂ ≈ 2 k(f/2)).
    Without it the bound waves, which the two free waves cannot fit, read partly as reflected.
    The bound wave counts neither as incident nor as reflected energy in K_r; its significant
    height is returned as ``hs_bound``. Where its wavenumber is too close to k(f) for the
    array to tell them apart (the fit's condition number over 100), that frequency is split
    into two free waves only."""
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
    aB = np.zeros(f.size, complex)
    ok = np.zeros(f.size, bool)
    misfit = 0.0
    bias_i = bias_r = 0.0
    for j in np.flatnonzero(keep):
        k = wavenumber(2 * np.pi * f[j], depth, g)
        M = np.stack([np.exp(-1j * k * xs), np.exp(1j * k * xs)], axis=1)
        if xs.size == 2 and abs(np.sin(k * (xs[1] - xs[0]))) < 0.1:
            continue
        if bound_from is not None and xs.size >= 4 and f[j] >= bound_from:
            kb = 2.0 * wavenumber(np.pi * f[j], depth, g)
            Mb = np.column_stack([M, np.exp(-1j * kb * xs)])
            if np.linalg.cond(Mb) < 100.0:
                M = Mb
        sol, *_ = np.linalg.lstsq(M, A[:, j], rcond=None)
        aI[j], aR[j] = sol[0], sol[1]
        if sol.size == 3:
            aB[j] = sol[2]
        ok[j] = True
        res2 = float(np.sum(np.abs(A[:, j] - M @ sol) ** 2))
        misfit += res2 / xs.size
        if xs.size > M.shape[1]:
            # noise independent between gauges, of variance σ² per gauge, adds σ² C_RR to
            # |a_R|² on average (C = (MᴴM)⁻¹, the fit's covariance over σ²); the residual
            # estimates σ² without bias: E|r|² = (n − m) σ² with m waves fitted
            C = np.linalg.inv(M.conj().T @ M)
            s2 = res2 / (xs.size - M.shape[1])
            bias_i += s2 * float(C[0, 0].real)
            bias_r += s2 * float(C[1, 1].real)
    eI, eR = np.abs(aI[ok]) ** 2, np.abs(aR[ok]) ** 2
    if eI.sum() == 0:
        raise ValueError("no incident energy in the frequency band")
    df = f[1] - f[0]
    noise = {}
    if xs.size > 2:
        noise = {
            # the K_r that the unexplained part alone reads (noise at each gauge, as above)
            "reflection_noise_floor": float(np.sqrt(bias_r / eI.sum())),
            # K_r with that expected part taken out of both energies (0 where the reflected
            # energy is no more than it: the reflection is not resolved)
            "reflection_coefficient_noise_corrected": float(
                np.sqrt(max(eR.sum() - bias_r, 0.0) / max(eI.sum() - bias_i, 1e-300)))}
    return {"reflection_coefficient": float(np.sqrt(eR.sum() / eI.sum())),
            # what the two waves leave unexplained at each gauge, as an amplitude over the
            # incident one (0 with two gauges, which the split always fits): a reflection
            # under it is not resolved (noise, bound harmonics, an unsteady sea)
            "misfit_over_incident": float(np.sqrt(misfit / eI.sum())),
            **noise,
            "hs_incident": float(4.0 * np.sqrt(0.5 * eI.sum())),
            "hs_reflected": float(4.0 * np.sqrt(0.5 * eR.sum())),
            **({"hs_bound": float(4.0 * np.sqrt(0.5 * np.sum(np.abs(aB[ok]) ** 2)))}
               if bound_from is not None else {}),
            "f": f[ok], "S_incident": 0.5 * eI / df, "S_reflected": 0.5 * eR / df}


def first_harmonic_amplitudes(t, etas, period: float) -> np.ndarray | None:
    """Complex first-harmonic amplitude A_g of η_g ≈ Re(A_g e^{iωt}) for each record, fitted
    with the mean and the second harmonic over the whole periods ending at t[-1]; None under
    one period."""
    t, E = np.asarray(t, float), np.atleast_2d(np.asarray(etas, float))
    n_per = int((t[-1] - t[0]) / period + 1e-9)
    if n_per < 1:
        return None
    sel = t >= t[-1] - n_per * period - 1e-9
    c = _harmonic_fit(t[sel], E[:, sel].T, period)
    return c[1] - 1j * c[2]


def _harmonic_fit(ts, values, period: float) -> np.ndarray:
    """Least-squares coefficients of 1, cos/sin ωt, cos/sin 2ωt (rows) for ``values`` (one
    record, or one per column)."""
    w = 2.0 * np.pi / period
    M = np.stack([np.ones_like(ts), np.cos(w * ts), np.sin(w * ts),
                  np.cos(2 * w * ts), np.sin(2 * w * ts)], axis=1)
    c, *_ = np.linalg.lstsq(M, values, rcond=None)
    return c


def _split(A, xs, k):
    G = np.stack([np.exp(-1j * k * xs), np.exp(1j * k * xs)], axis=1)
    sol, *_ = np.linalg.lstsq(G, A, rcond=None)
    resid = float(np.linalg.norm(G @ sol - A) / max(np.linalg.norm(A), 1e-300))
    return sol, resid


def incident_reflected_harmonic(t, etas, xs, period: float, depth: float, g: float = 9.81,
                                fit_wavenumber: bool = True) -> dict | None:
    """Incident and reflected first harmonics of a regular wave at an array (see the module
    docstring). Returns {"reflection_coefficient", "incident_height" (2|a_I|),
    "reflected_height", "residual" (|misfit| / |A|)} with linear theory's k, and with three or
    more gauges and ``fit_wavenumber`` also "wavenumber_over_linear" (the best-fitting k over
    linear theory's, searched in [0.8, 1.25]) and the same figures with it ("…_fitted_k");
    None when the window is under one period."""
    xs = np.asarray(xs, float)
    if xs.size < 2 or np.atleast_2d(etas).shape[0] != xs.size:
        raise ValueError("incident_reflected_harmonic needs at least two gauges and one x "
                         "per record")
    A = first_harmonic_amplitudes(t, etas, period)
    if A is None:
        return None
    k0 = wavenumber(2.0 * np.pi / period, depth, g)
    sol, resid = _split(A, xs, k0)
    out = {"reflection_coefficient": float(abs(sol[1]) / abs(sol[0])),
           "incident_height": float(2.0 * abs(sol[0])),
           "reflected_height": float(2.0 * abs(sol[1])), "residual": resid}
    if fit_wavenumber and xs.size >= 3:
        best = minimize_scalar(lambda s: _split(A, xs, s * k0)[1], bounds=(0.8, 1.25),
                               method="bounded", options={"xatol": 1e-5})
        sol, resid = _split(A, xs, best.x * k0)
        out.update({"wavenumber_over_linear": float(best.x),
                    "reflection_coefficient_fitted_k": float(abs(sol[1]) / abs(sol[0])),
                    "incident_height_fitted_k": float(2.0 * abs(sol[0])),
                    "residual_fitted_k": resid})
    return out
