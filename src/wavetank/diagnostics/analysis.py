"""Post-processing of gauge records: standing-wave fits, crest picking, interpolation, linear theory."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares


def _as_series(t, eta, what: str) -> tuple[np.ndarray, np.ndarray]:
    """Return ``t`` and ``eta`` as equal-length 1-D float arrays, ``t`` strictly increasing."""
    t = np.asarray(t, dtype=float)
    eta = np.asarray(eta, dtype=float)
    if t.ndim != 1 or eta.shape != t.shape:
        raise ValueError(f"{what}: t and eta must be equal-length 1-D arrays, got {t.shape} and {eta.shape}")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError(f"{what}: t must be strictly increasing")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(eta))):
        raise ValueError(f"{what}: t or eta contains NaN or inf")
    return t, eta


def _basis(tau: np.ndarray, omega: float, decay: float, omega2: float | None) -> np.ndarray:
    """Columns exp(-g τ)cos ωτ, exp(-g τ)sin ωτ, [cos ω2τ, sin ω2τ], 1."""
    env = np.exp(-decay * tau)
    cols = [env * np.cos(omega * tau), env * np.sin(omega * tau)]
    if omega2 is not None:
        cols += [np.cos(omega2 * tau), np.sin(omega2 * tau)]
    cols.append(np.ones_like(tau))
    return np.stack(cols, axis=1)


def fit_standing_wave(t, eta, omega_guess: float, omega2_guess: float | None = None) -> dict:
    """Least-squares fit of η(t) = e^{-g t}(A cos ωt + B sin ωt) [+ C cos ω2t + D sin ω2t] + E.

    ω, g, the amplitudes and (when ``omega2_guess`` is given) ω2 are all free. The start is
    ω = omega_guess, ω2 = omega2_guess, g = 0 with A..E from a linear solve. The frequency guess
    must be close to the true value (within about half a spectral bin, π / record length).
    Returns a dict with ``omega``, ``period``, ``decay_rate``, ``amplitude`` (hypot(A, B) at t = 0),
    ``omega2``, ``amplitude2`` (NaN when not fitted), ``offset`` E, ``rms_residual`` and ``success``.
    """
    t, eta = _as_series(t, eta, "fit_standing_wave")
    with_second = omega2_guess is not None
    n_par = 2 + (1 if with_second else 0) + (5 if with_second else 3)
    if t.size < n_par + 1:
        raise ValueError(f"fit_standing_wave: {t.size} samples is too few for {n_par} parameters")
    if not (np.isfinite(omega_guess) and omega_guess > 0):
        raise ValueError(f"fit_standing_wave: omega_guess must be positive, got {omega_guess}")
    if with_second and not (np.isfinite(omega2_guess) and omega2_guess > 0):
        raise ValueError(f"fit_standing_wave: omega2_guess must be positive, got {omega2_guess}")

    # Work in τ = t - t0 (better conditioned), then move amplitudes back to t = 0.
    t0 = t[0]
    tau = t - t0
    w2_0 = float(omega2_guess) if with_second else None
    lin0, *_ = np.linalg.lstsq(_basis(tau, float(omega_guess), 0.0, w2_0), eta, rcond=None)
    if with_second:
        x0 = np.concatenate([[omega_guess, 0.0, omega2_guess], lin0])
    else:
        x0 = np.concatenate([[omega_guess, 0.0], lin0])
    k = 3 if with_second else 2

    def residual(x):
        w2 = x[2] if with_second else None
        return _basis(tau, x[0], x[1], w2) @ x[k:] - eta

    scale = max(float(np.std(eta)), 1e-300)
    x_scale = np.concatenate([[omega_guess, omega_guess * 0.01] + ([omega2_guess] if with_second else []),
                              np.full(lin0.size, scale)])
    if with_second:
        # keep each frequency on its side of the guesses' midpoint: on a record of two periods
        # the unbounded fit can hand the fundamental to the second term and fit a growing
        # ripple with the first (seen on the reduced standing wave: ω → 3.59, ω2 → 1.64)
        mid = 0.5 * (omega_guess + omega2_guess)
        if omega_guess < omega2_guess:
            (lo_w, hi_w), (lo_2, hi_2) = (0.5 * omega_guess, mid), (mid, 2.0 * omega2_guess)
        else:
            (lo_w, hi_w), (lo_2, hi_2) = (mid, 2.0 * omega_guess), (0.5 * omega2_guess, mid)
        lb = np.full(x0.size, -np.inf)
        ub = np.full(x0.size, np.inf)
        lb[0], ub[0], lb[2], ub[2] = lo_w, hi_w, lo_2, hi_2
        x0[0] = min(max(x0[0], lo_w), hi_w)
        sol = least_squares(residual, x0, x_scale=x_scale, method="trf", bounds=(lb, ub),
                            ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=2000 * x0.size)
    else:
        sol = least_squares(residual, x0, x_scale=x_scale, method="lm",
                            ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=2000 * x0.size)
    x = sol.x
    omega, decay = float(x[0]), float(x[1])
    a, b = x[k], x[k + 1]
    # e^{-g τ}(a cos ωτ + b sin ωτ) with τ = t - t0 equals e^{-g t}(A cos ωt + B sin ωt) with
    # |(A, B)| = e^{g t0} |(a, b)|.
    amplitude = float(np.hypot(a, b) * np.exp(decay * t0))
    if with_second:
        omega2 = float(x[2])
        amplitude2 = float(np.hypot(x[k + 2], x[k + 3]))
    else:
        omega2 = amplitude2 = float("nan")
    if omega < 0:   # the sign of ω is not identifiable; report the positive frequency
        omega = -omega
    if with_second and omega2 < 0:
        omega2 = -omega2
    return {
        "omega": omega,
        "period": 2.0 * np.pi / omega if omega != 0 else float("inf"),
        "decay_rate": decay,
        "amplitude": amplitude,
        "omega2": omega2,
        "amplitude2": amplitude2,
        "offset": float(x[-1]),
        "rms_residual": float(np.sqrt(np.mean(sol.fun ** 2))),
        "success": bool(sol.success),
    }


def crests(t, eta) -> tuple[np.ndarray, np.ndarray]:
    """Local maxima of η(t), each refined by the parabola through its sample and two neighbours.

    A maximum at the first or last sample is ignored. Returns (crest times, crest elevations).
    """
    t, eta = _as_series(t, eta, "crests")
    if t.size < 3:
        return np.empty(0), np.empty(0)
    y0, y1, y2 = eta[:-2], eta[1:-1], eta[2:]
    i = np.nonzero((y1 > y0) & (y1 >= y2))[0] + 1
    x0, x1, x2 = t[i - 1], t[i], t[i + 1]
    f0, f1, f2 = eta[i - 1], eta[i], eta[i + 1]
    d01 = (f1 - f0) / (x1 - x0)
    d12 = (f2 - f1) / (x2 - x1)
    curv = (d12 - d01) / (x2 - x0)             # leading coefficient of the parabola
    with np.errstate(divide="ignore", invalid="ignore"):
        # p(x) = f0 + d01 (x - x0) + curv (x - x0)(x - x1); p'(xv) = 0
        xv = np.where(curv < 0, 0.5 * (x0 + x1) - d01 / (2.0 * curv), x1)
    xv = np.clip(xv, x0, x2)
    yv = f0 + d01 * (xv - x0) + curv * (xv - x0) * (xv - x1)
    return xv, yv


def highest_peak(x, y) -> tuple[float, float, bool]:
    """The global maximum of y(x) on a uniform grid, refined by the parabola through it and its
    two neighbours. Returns (x, y, interior); at the first or last sample, or on a flat top,
    the sample itself with ``interior`` telling whether it had two neighbours."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    i = int(np.argmax(y))
    if not 0 < i < len(x) - 1:
        return float(x[i]), float(y[i]), False
    y0, y1, y2 = y[i - 1], y[i], y[i + 1]
    den = y0 - 2.0 * y1 + y2
    off = 0.5 * (y0 - y2) / den if den < 0 else 0.0
    return float(x[i] + off * (x[1] - x[0])), float(y1 - 0.25 * (y0 - y2) * off), True


def fit_pulse(x, y, level: float = 0.5) -> dict:
    """Least-squares fit of a solitary pulse y = A sech²((x − x0) / w) to the samples of the
    highest peak's upper part (those of its contiguous stretch with y above ``level`` times the
    peak sample). ``x`` is time at a gauge or position along a profile.

    Why: η from particles carries sample-to-sample noise (about ±1.5% of H on Table 2), and the
    largest sample, even refined by a parabola through three, is biased upwards by it. The fit
    uses every sample of the crest's upper half (about 70 at a gauge), so its noise averages
    out. Returns ``x0``, ``height`` A, ``width`` w, ``rms_residual``, ``samples`` and ``success``
    (False with the three-point peak when there are fewer than 5 samples or the fit fails)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    xp, yp, _ = highest_peak(x, y)
    i = int(np.argmax(y))
    lo, hi = i, i
    while lo > 0 and y[lo - 1] > level * y[i]:
        lo -= 1
    while hi < len(y) - 1 and y[hi + 1] > level * y[i]:
        hi += 1
    xs, ys = x[lo:hi + 1], y[lo:hi + 1]
    fallback = {"x0": xp, "height": yp, "width": float("nan"), "rms_residual": float("nan"),
                "samples": int(xs.size), "success": False}
    if xs.size < 5 or not yp > 0:
        return fallback
    # A sech²(s/w) falls to ``level`` A at s = w arccosh(1/√level): the stretch's half span
    w0 = max(0.5 * (xs[-1] - xs[0]) / math.acosh(1.0 / math.sqrt(level)), 2.0 * (x[1] - x[0]))

    def residual(q):
        return q[1] / np.cosh((xs - q[0]) / q[2]) ** 2 - ys

    sol = least_squares(residual, [xp, yp, w0], x_scale=[w0, yp, w0])
    if not sol.success or not (xs[0] <= sol.x[0] <= xs[-1]) or not sol.x[2] > 0:
        return fallback
    return {"x0": float(sol.x[0]), "height": float(sol.x[1]), "width": float(sol.x[2]),
            "rms_residual": float(np.sqrt(np.mean(sol.fun ** 2))), "samples": int(xs.size),
            "success": True}


def value_at(t, y, t0: float) -> float:
    """Linearly interpolate y(t) at ``t0``; raise ValueError if ``t0`` is outside [t[0], t[-1]]."""
    t, y = _as_series(t, y, "value_at")
    if t.size == 0:
        raise ValueError("value_at: empty series")
    t0 = float(t0)
    if not (t[0] <= t0 <= t[-1]):
        raise ValueError(f"value_at: t0 = {t0} is outside the record range [{t[0]}, {t[-1]}]")
    return float(np.interp(t0, t, y))


def standing_wave_omega(k: float, depth: float, g: float = 9.81) -> float:
    """Linear dispersion: ω = sqrt(g k tanh(k d))."""
    if not (k > 0 and depth > 0 and g > 0):
        raise ValueError(f"standing_wave_omega: k, depth and g must be positive, got {k}, {depth}, {g}")
    return float(np.sqrt(g * k * np.tanh(k * depth)))


def standing_wave_period(k: float, depth: float, g: float = 9.81) -> float:
    """Linear-theory period 2π/ω of a wave with wavenumber ``k`` in water of ``depth``."""
    return 2.0 * np.pi / standing_wave_omega(k, depth, g)


def linear_standing_wave(x, t, amplitude: float, k: float, depth: float, g: float = 9.81):
    """Linear standing wave η = a cos(k x) cos(ω t) with ω² = g k tanh(k d); x and t broadcast."""
    omega = standing_wave_omega(k, depth, g)
    return amplitude * np.cos(k * np.asarray(x, dtype=float)) * np.cos(omega * np.asarray(t, dtype=float))
