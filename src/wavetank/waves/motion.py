"""Piston-paddle motion laws X(t) (m) and U(t) = dX/dt (m/s) for the wavemaker.

Every law has ``position(t)``, ``velocity(t)`` (scalars or numpy arrays; a scalar in gives a
float out), ``report() -> dict`` (JSON-ready: ``name``, ``stroke``, ``duration``,
``peak_velocity`` and law-specific entries) and a ``name``. ``position(0)``/``velocity(0)`` are
the paddle's state at t = 0, when the simulation starts.

``duration`` is the time in which the central 99 % of the stroke happens: from the instant
the paddle has left its starting position by 0.5 % of the stroke to the instant it comes
within 0.5 % of the stroke of its final position (for a monotone stroke: from 0.5 % to
99.5 % of it).

Laws
----
:class:`GoringSolitary`  Goring's (1978) solitary-wave generation, dX/dt = c η/(d + η).
:class:`Sinusoid`        X = A sin(2πt/T + φ) with a half-cosine ramp.
:class:`RegularPaddle`   a regular wave of height H, period T (Biesel's transfer function).
:class:`IrregularPaddle` a JONSWAP / Pierson–Moskowitz sea, reproducible from a seed.
:class:`TimeSeries`      a user's (t, X) record (CSV), spline-interpolated.
:func:`make_motion`      the factory for a motion given as a plain dict (scripts, tests);
                        a case goes through ``waves.paddle_law.motion_from_case``.

References
----------
* Goring, D. G. (1978). Tsunamis — the propagation of long waves onto a shelf. Report
  KH-R-38, W. M. Keck Laboratory, California Institute of Technology.
* Guizien, K. & Barthélemy, E. (2002). Accuracy of solitary wave generation by a piston wave
  maker. J. Hydraulic Res. 40(3), 321–331 (the same law applied to higher-order waves).
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline, PchipInterpolator

from .linear import (irregular_components, paddle_height_to_stroke, piston_second_order_stroke,
                     wavenumber)
from .solitary import SolitaryWave, _sech, first_order, grimshaw_third_order
from .wavemaker import NoFeedback

__all__ = ["GoringSolitary", "Sinusoid", "RegularPaddle", "IrregularPaddle", "TimeSeries",
           "make_motion"]

_EDGE = 0.005          # duration: the stroke's first and last 0.5 % are left out


def _ret(a: np.ndarray):
    return float(a) if a.ndim == 0 else a


def _positive(name: str, v, allow_zero: bool = False) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {name} = {v!r}") from None
    if not math.isfinite(f) or f < 0.0 or (f == 0.0 and not allow_zero):
        kind = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be a {kind} finite number, got {name} = {v!r}")
    return f


def _peak_abs_slope(pp) -> float:
    """max |dX/dt| of a piecewise cubic (scipy PPoly): at the knots or where d²X/dt² = 0."""
    d2 = pp.derivative(2)
    cand = np.concatenate([pp.x, d2.roots(extrapolate=False)])
    cand = cand[np.isfinite(cand)]
    return float(np.max(np.abs(pp.derivative()(cand))))


def _active_duration(pp, stroke: float) -> float:
    """``duration`` (module docstring) of a piecewise cubic over its breakpoints."""
    if stroke <= 0.0:
        return 0.0
    tol = _EDGE * stroke
    x0, x1 = float(pp(pp.x[0])), float(pp(pp.x[-1]))

    def roots(level):
        r = pp.solve(level, extrapolate=False)
        return r[np.isfinite(r)]

    a = np.concatenate([roots(x0 + tol), roots(x0 - tol)])
    b = np.concatenate([roots(x1 + tol), roots(x1 - tol)])
    if a.size == 0 or b.size == 0:
        return 0.0
    return max(0.0, float(b.max() - a.min()))


# --------------------------------------------------------------------------------------------
# Goring (1978)
# --------------------------------------------------------------------------------------------

def _default_t0(wave: SolitaryWave, start_tol: float) -> float:
    """t0 with K c t0 = θ0 = ½ ln(1/start_tol − 1) (see :class:`GoringSolitary`)."""
    return 0.5 * math.log(1.0 / start_tol - 1.0) / (wave.K * wave.c)


def _default_t_end(wave: SolitaryWave, t0: float) -> float:
    """2 t0 + S/c: the stroke is symmetric about t0 + S/(2c) (the crest at the paddle)."""
    return 2.0 * t0 + wave.mass() / wave.d / wave.c


class GoringSolitary(NoFeedback):
    """Goring's (1978) piston law for a solitary wave of permanent form.

    The paddle moves with the depth-averaged fluid velocity of the wave it is to make,

        dX/dt = c η(X, t) / (d + η(X, t)),    η(x, t) = wave.eta(x, t − t0),

    so the wave's crest would pass x = 0 (the paddle's rest position) at t = t0 and travels
    on at x = c (t − t0). With ξ = c(t − t0) − X, dξ/dt = c d/(d + η), so dX/dξ = η/d and the
    stroke is the wave's volume over the depth, S = M/d = ∫η dx / d, for any permanent form.

    First order (``wave.theory == "first_order"``, ``method="closed_form"``): η = H sech²θ,
    θ = K (c (t − t0) − X), integrates to

        X(t) = C + (S/2) tanh θ,    S = 2H/(K d) = √(16 H d / 3),    C = (S/2) tanh(K c t0),

    implicit in X (θ contains X) and solved per time by Newton's method, vectorised; since
    dF/dX = 1 + ε sech²θ lies in [1, 1 + ε], each Newton step shrinks the error at least by
    the factor ε (< 1), from any start; it stops at |ΔX| ≤ 1e-13 S. C is the constant that makes X(0) = 0 *exactly* for this wave (Goring's
    X = (S/2)(1 + tanh θ) shifted by −X(0) changes θ too; shifting C instead keeps X(t) an
    exact solution of the ODE above with the crest at x = c (t − t0)). The paddle ends at
    X(∞) = C + S/2 = S (1 − δ), δ = 1/(1 + e^{2 K c t0}), and peaks at the crest (θ = 0) with
    U = c H/(d + H).

    Any other wave (``method="ode"``, e.g. Grimshaw's third order): the ODE is integrated once
    from X(0) = 0 with ``scipy.integrate.solve_ivp`` (DOP853, rtol = 1e-10) over [0, t_end],
    sampled 100 times per 1/(K c) and interpolated with a C² ``CubicSpline`` whose end slopes
    are the ODE's; ``velocity`` is the spline's derivative (consistent with ``position``).
    Outside [0, t_end] the paddle holds X(0) = 0, X(t_end) with U = 0.

    Parameters
    ----------
    wave : the :class:`SolitaryWave` to generate (its H, d, c, K and eta).
    t0 : time (s) at which the crest would pass x = 0. Default: θ0/(K c) with
        θ0 = ½ ln(1/start_tol − 1) (4.605 for 1e-4): at t = 0 the paddle has missed
        δ = start_tol of the first-order stroke and moves at U(0) ≈ 4 (1 + ε) start_tol · peak
        (≈ 5e-4 of the peak for start_tol = 1e-4), i.e. it starts at rest for the flume. The
        θ0 = 3.8 often used with Goring's law gives δ ≈ 5e-4, U(0) ≈ 2e-3 peak.
    t_end : end (s) of the ODE integration and of the motion's report. Default
        2 t0 + S/c, symmetric about the crest's passage so the paddle ends as near to rest
        as it starts. The closed form is exact for all t ≥ 0 regardless of t_end.
    method : ``"auto"`` (closed form for first order, else ODE), ``"closed_form"`` or ``"ode"``.
    start_tol : the stroke fraction missed at t = 0 that fixes the default t0, in (0, 0.01].

    For t < 0 both routes hold the paddle at rest at X = 0.
    """

    name = "goring_solitary"

    def __init__(self, wave: SolitaryWave, t0: float | None = None, t_end: float | None = None,
                 *, method: str = "auto", start_tol: float = 1e-4):
        if not isinstance(wave, SolitaryWave):
            raise TypeError(f"wave must be a SolitaryWave, got {type(wave).__name__}")
        start_tol = _positive("start_tol", start_tol)
        if start_tol > 0.01:
            raise ValueError(f"start_tol must be in (0, 0.01], got start_tol = {start_tol!r}")
        self.wave = wave
        self.start_tol = start_tol
        self.t0 = _default_t0(wave, start_tol) if t0 is None else _positive("t0", t0)
        self.t_end = (_default_t_end(wave, self.t0) if t_end is None
                      else _positive("t_end", t_end))
        if method == "auto":
            method = "closed_form" if wave.theory == "first_order" else "ode"
        if method not in ("closed_form", "ode"):
            raise ValueError(f"method = {method!r} is not one of auto, closed_form, ode")
        if method == "closed_form" and wave.theory != "first_order":
            raise ValueError(f"method = 'closed_form' needs a first-order wave, got "
                             f"theory = {wave.theory!r}; use method = 'ode'")
        self.method = method
        self.stroke_theory = wave.mass() / wave.d          # S = M/d (= √(16Hd/3), 1st order)
        self.peak_velocity_theory = wave.c * wave.H / (wave.d + wave.H)
        if method == "closed_form":
            self._C = 0.5 * self.stroke_theory * math.tanh(wave.K * wave.c * self.t0)
        else:
            self._spline = self._integrate()

    # ---- the two routes ----------------------------------------------------------------
    def _rhs(self, t, X):
        eta = self.wave.eta(X, t - self.t0)
        return self.wave.c * eta / (self.wave.d + eta)

    def _integrate(self) -> CubicSpline:
        w, S = self.wave, self.stroke_theory
        scale = 1.0 / (w.K * w.c)                          # time scale of the stroke (s)
        sol = solve_ivp(lambda t, y: [self._rhs(t, y[0])], (0.0, self.t_end), [0.0],
                        method="DOP853", rtol=1e-10, atol=1e-12 * S, dense_output=True,
                        max_step=0.25 * scale)
        if not sol.success:
            raise RuntimeError(f"Goring ODE integration failed: {sol.message}")
        n = max(201, int(math.ceil(100.0 * self.t_end / scale)) + 1)
        tg = np.linspace(0.0, self.t_end, n)
        Xg = sol.sol(tg)[0]
        Xg[0] = 0.0
        bc = ((1, self._rhs(0.0, 0.0)), (1, self._rhs(self.t_end, Xg[-1])))
        return CubicSpline(tg, Xg, bc_type=bc)

    def _closed(self, t: np.ndarray):
        """(X, U) of the first-order law at times t (array), by Newton on X."""
        w = self.wave
        a, C, K, c = 0.5 * self.stroke_theory, self._C, w.K, w.c
        ct = c * (t - self.t0)
        X = C + a * np.tanh(K * (ct - C))                  # θ with X ≈ C: a close start
        for _ in range(60):
            th = K * (ct - X)
            dX = (X - C - a * np.tanh(th)) / (1.0 + a * K * _sech(th) ** 2)
            X = X - dX
            if np.all(np.abs(dX) <= 1e-13 * self.stroke_theory):
                break
        else:                                               # pragma: no cover - contraction
            raise RuntimeError("Goring closed form: Newton did not converge")
        eta = w.eta(X, t - self.t0)
        return X, c * eta / (w.d + eta)

    # ---- the law ---------------------------------------------------------------------
    def position(self, t):
        """Paddle position X(t) (m); X(0) = 0 exactly."""
        t = np.asarray(t, dtype=float)
        if self.method == "closed_form":
            X = self._closed(t)[0]
        else:
            X = self._spline(np.clip(t, 0.0, self.t_end))
        return _ret(np.where(t <= 0.0, 0.0, X))

    def velocity(self, t):
        """Paddle velocity U(t) = dX/dt (m/s)."""
        t = np.asarray(t, dtype=float)
        if self.method == "closed_form":
            U = self._closed(t)[1]
            inside = t >= 0.0
        else:
            U = self._spline(np.clip(t, 0.0, self.t_end), 1)
            inside = (t >= 0.0) & (t <= self.t_end)
        return _ret(np.where(inside, U, 0.0))

    def report(self) -> dict:
        """Over [0, t_end]: stroke X(t_end) − X(0), duration, peak velocity; with the theory's
        stroke S = M/d and peak c H/(d + H) (analytic for the closed form, from the spline for
        the ODE route)."""
        w = self.wave
        if self.method == "closed_form":
            a, C, K = 0.5 * self.stroke_theory, self._C, w.K
            stroke = float(self.position(self.t_end))

            def t_at(p):                                   # parametric form: ξ(X), t(ξ)
                xi = math.atanh((p - C) / a) / K
                return self.t0 + (xi + p) / w.c

            duration = t_at((1.0 - _EDGE) * stroke) - t_at(_EDGE * stroke)
            peak = self.peak_velocity_theory
        else:
            stroke = float(self._spline(self.t_end))
            duration = _active_duration(self._spline, stroke)
            peak = _peak_abs_slope(self._spline)
        return {"name": self.name, "theory": w.theory, "method": self.method,
                "height": float(w.H), "depth": float(w.d), "celerity": float(w.c),
                "t0": float(self.t0),
                "t_end": float(getattr(self, "motion_end", None) or self.t_end),
                "integration_end": float(self.t_end), "stroke": float(stroke),
                "stroke_theory": float(self.stroke_theory), "duration": float(duration),
                "peak_velocity": float(peak),
                "peak_velocity_theory": float(self.peak_velocity_theory)}


# --------------------------------------------------------------------------------------------
# Sinusoid
# --------------------------------------------------------------------------------------------

class Sinusoid(NoFeedback):
    """X = A sin(2πt/T + φ) r(t), with the half-cosine ramp r = ½ (1 − cos(π t / t_r)) for
    0 ≤ t ≤ t_r, r = 1 after (and r = 0 for t < 0). r(t_r) = 1 and r'(t_r) = 0, so X and U
    are continuous at the end of the ramp (the acceleration is not). With ``ramp = 0`` the
    sinusoid applies at all t. U = A [ω cos(ωt + φ) r + sin(ωt + φ) r'], ω = 2π/T.

    report: ``stroke`` = 2A (peak to peak); ``duration`` = T asin(0.99)/π ≈ 0.455 T, the time
    of the central 99 % of one stroke from −A to +A; ``peak_velocity`` = max |U| over the
    ramp and one steady period (≥ Aω; the ramp can add to it when t_r ≲ T).
    """

    name = "sinusoid"

    def __init__(self, amplitude: float, period: float, ramp: float = 0.0, phase: float = 0.0):
        self.amplitude = _positive("amplitude", amplitude)
        self.period = _positive("period", period)
        self.ramp = _positive("ramp", ramp, allow_zero=True)
        try:
            self.phase = float(phase)
        except (TypeError, ValueError):
            raise ValueError(f"phase must be a number, got phase = {phase!r}") from None
        if not math.isfinite(self.phase):
            raise ValueError(f"phase must be finite, got phase = {phase!r}")

    def _r(self, t: np.ndarray):
        if self.ramp == 0.0:
            return np.ones_like(t), np.zeros_like(t)
        u = np.clip(t / self.ramp, 0.0, 1.0)
        r = 0.5 * (1.0 - np.cos(np.pi * u))
        dr = np.where((t > 0.0) & (t < self.ramp),
                      0.5 * np.pi / self.ramp * np.sin(np.pi * u), 0.0)
        return r, dr

    def position(self, t):
        t = np.asarray(t, dtype=float)
        r, _ = self._r(t)
        return _ret(self.amplitude * np.sin(2 * np.pi * t / self.period + self.phase) * r)

    def velocity(self, t):
        t = np.asarray(t, dtype=float)
        w = 2 * np.pi / self.period
        r, dr = self._r(t)
        ph = w * t + self.phase
        return _ret(self.amplitude * (w * np.cos(ph) * r + np.sin(ph) * dr))

    def report(self) -> dict:
        A, T = self.amplitude, self.period
        tt = np.linspace(0.0, self.ramp + T, 20001)
        peak = max(A * 2 * np.pi / T, float(np.max(np.abs(self.velocity(tt)))))
        return {"name": self.name, "amplitude": A, "period": T, "ramp": self.ramp,
                "phase": self.phase, "stroke": 2.0 * A,
                "duration": T * math.asin(1.0 - 2 * _EDGE) / math.pi, "peak_velocity": peak}


class RegularPaddle(Sinusoid):
    """A regular wave of height H and period T by linear wavemaker theory: the sinusoid whose
    stroke S = H / (H/S)(kd) by Biesel's transfer function (``linear.py``), with the same ramp.
    ``paddle = "flap"`` uses the flap's transfer function (hinged at ``hinge_fraction`` · d
    below still water; X is then the flap's excursion at the still-water line).

    ``second_order`` (piston only) adds Madsen's (1971) correction X₂ sin 2ωt, under the same
    ramp, which cancels the free second harmonic a first-order paddle sheds (it makes the
    second harmonic the bound one of a Stokes wave, the same at every distance from the paddle).
    Reports the target height, k, kd, the wavelength, H/S and X₂."""

    name = "regular"

    def __init__(self, height: float, period: float, depth: float, g: float, ramp: float = 0.0,
                 paddle: str = "piston", hinge_fraction: float = 1.0,
                 second_order: bool = False):
        self.height = _positive("height", height)
        T = _positive("period", period)
        self.k = wavenumber(2 * math.pi / T, depth, g)
        self.kd = self.k * depth
        self.paddle, self.hinge_fraction = paddle, float(hinge_fraction)
        self.height_to_stroke = paddle_height_to_stroke(self.kd, paddle, self.hinge_fraction)
        if second_order and paddle != "piston":
            raise ValueError("wavemaker.second_order is implemented for a piston only (Madsen "
                             "1971); set wavemaker.kind = 'piston' or second_order = false")
        self.second_order = bool(second_order)
        self.amplitude2 = piston_second_order_stroke(self.height, self.kd, depth) \
            if second_order else 0.0
        super().__init__(0.5 * self.height / self.height_to_stroke, T, ramp=ramp)

    def _second(self, t):
        """Madsen's term and its rate: X₂ sin(2ωt + 2φ) r(t) and its time derivative."""
        t = np.asarray(t, dtype=float)
        r, dr = self._r(t)
        ph = 4 * np.pi * t / self.period + 2 * self.phase
        A = self.amplitude2
        return A * np.sin(ph) * r, A * (4 * np.pi / self.period * np.cos(ph) * r + np.sin(ph) * dr)

    def position(self, t):
        X = super().position(t)
        return X if not self.second_order else _ret(X + self._second(t)[0])

    def velocity(self, t):
        U = super().velocity(t)
        return U if not self.second_order else _ret(U + self._second(t)[1])

    def report(self) -> dict:
        r = super().report()
        if self.second_order:
            tt = np.linspace(0.0, self.ramp + self.period, 20001)
            X = self.position(tt)
            r.update(stroke=float(X.max() - X.min()),
                     peak_velocity=float(np.max(np.abs(self.velocity(tt)))))
        r.update(name=self.name, target_height=self.height, wavenumber=self.k, kd=self.kd,
                 wavelength=2 * math.pi / self.k, height_to_stroke=self.height_to_stroke,
                 paddle=self.paddle, second_order_amplitude=self.amplitude2)
        if self.paddle == "flap":
            r["hinge_fraction"] = self.hinge_fraction
        return r


class IrregularPaddle(NoFeedback):
    """An irregular sea from a JONSWAP spectrum (Hs, Tp, γ; γ = 1: Pierson–Moskowitz): the
    wave components of ``linear.irregular_components`` (period ``duration``, random phases from
    ``seed``), each made by its own stroke amplitude a_i / (H/S)(k_i d), summed, with the
    half-cosine ramp: X = r(t) Σ s_i sin(ω_i t + φ_i)."""

    name = "irregular"

    def __init__(self, hs: float, tp: float, gamma: float, duration: float, seed: int,
                 depth: float, g: float, ramp: float = 0.0, paddle: str = "piston",
                 hinge_fraction: float = 1.0):
        self.paddle, self.hinge_fraction = paddle, float(hinge_fraction)
        self.hs, self.tp, self.gamma = _positive("hs", hs), _positive("tp", tp), float(gamma)
        self.duration, self.seed = _positive("duration", duration), int(seed)
        self.ramp = _positive("ramp", ramp, allow_zero=True)
        self.f, self.a, self.phase = irregular_components(hs, tp, self.gamma, duration, seed)
        self.omega = 2 * np.pi * self.f
        kd = np.array([wavenumber(w, depth, g) * depth for w in self.omega])
        self.s = self.a / np.array([paddle_height_to_stroke(x, paddle, self.hinge_fraction)
                                    for x in kd])
        self._ramp = Sinusoid(1.0, 1.0, ramp=self.ramp)

    def _sum(self, t, deriv: bool):
        t = np.asarray(t, dtype=float)
        ph = np.multiply.outer(t, self.omega) + self.phase
        if deriv:
            return np.sin(ph) @ self.s, np.cos(ph) @ (self.s * self.omega)
        return np.sin(ph) @ self.s

    def position(self, t):
        t = np.asarray(t, dtype=float)
        r, _ = self._ramp._r(t)
        return _ret(r * self._sum(t, False))

    def velocity(self, t):
        t = np.asarray(t, dtype=float)
        r, dr = self._ramp._r(t)
        x, v = self._sum(t, True)
        return _ret(r * v + dr * x)

    def report(self) -> dict:
        tt = np.linspace(0.0, self.duration, 40001)
        X = self.position(tt)
        return {"name": self.name, "hs": self.hs, "tp": self.tp, "gamma": self.gamma,
                "duration": self.duration, "seed": self.seed, "components": int(self.f.size),
                "stroke": float(X.max() - X.min()), "peak_velocity":
                float(np.max(np.abs(self.velocity(tt)))), "ramp": self.ramp}

    def signal(self, dt: float):
        """(t, X, U) over one repeat period, for writing out."""
        t = np.arange(0.0, self.duration, dt)
        return t, self.position(t), self.velocity(t)


# --------------------------------------------------------------------------------------------
# A user's record
# --------------------------------------------------------------------------------------------

class TimeSeries(NoFeedback):
    """A recorded paddle trajectory (t_i, X_i), interpolated.

    ``kind="cubic"``: a not-a-knot ``CubicSpline`` (C², the default); ``kind="pchip"``: the
    shape-preserving ``PchipInterpolator`` (C¹, no overshoot between samples). U is the
    interpolant's derivative. Before the first sample the paddle holds X_0, after the last
    X_n, with U = 0 (a record that does not start and end at rest gives a velocity jump).

    report: ``stroke`` = max X − min X over the record; ``duration`` as in the module
    docstring; ``peak_velocity`` = max |U| (exact for the piecewise cubic).
    """

    name = "time_series"

    def __init__(self, t, X, *, kind: str = "cubic", source: str | None = None):
        t = np.asarray(t, dtype=float)
        X = np.asarray(X, dtype=float)
        where = f" in {source}" if source else ""
        if t.ndim != 1 or X.shape != t.shape:
            raise ValueError(f"t and X must be 1-D arrays of one length{where}, got shapes "
                             f"{t.shape} and {X.shape}")
        if t.size < 2:
            raise ValueError(f"a paddle record needs at least 2 samples{where}, got {t.size}")
        for name, a in (("t", t), ("X", X)):
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise ValueError(f"{name}[{bad[0]}] = {float(a[bad[0]])!r} is not finite{where}")
        dt = np.diff(t)
        bad = np.flatnonzero(dt <= 0.0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ValueError(f"times must be strictly increasing{where}: "
                             f"t[{i}] = {float(t[i])!r} after t[{i - 1}] = {float(t[i - 1])!r}")
        if kind == "cubic":
            self._pp = CubicSpline(t, X)
        elif kind == "pchip":
            self._pp = PchipInterpolator(t, X)
        else:
            raise ValueError(f"kind = {kind!r} is not one of cubic, pchip")
        self.t = t
        self.X = X
        self.kind = kind
        self.source = source

    @classmethod
    def from_csv(cls, path, *, kind: str = "cubic") -> "TimeSeries":
        """Read a (t, X) record: two numbers a line (s, m), separated by a comma, semicolon
        or white space. ``#`` starts a comment (whole line or trailing); blank lines are
        skipped; one header line (the first non-comment line, if it is not two numbers) is
        allowed. Times must increase strictly: a ValueError names the offending line."""
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as e:
            raise ValueError(f"cannot read the paddle record {str(path)!r}: "
                             f"{e.strerror or e}; check the path (wavemaker.file) and that "
                             "the file is readable") from None
        except UnicodeDecodeError:
            raise ValueError(f"the paddle record {str(path)!r} is not a text file; give a CSV "
                             "of t, X rows (wavemaker.file)") from None
        ts, xs = [], []
        prev_line = None
        header_seen = False
        for lineno, raw in enumerate(text.splitlines(), 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            fields = [f for f in re.split(r"[,;\s]+", line) if f]
            try:
                vals = [float(f) for f in fields]
            except ValueError:
                if not ts and not header_seen:
                    header_seen = True
                    continue
                raise ValueError(f"{path}, line {lineno}: expected two numbers t, X, got "
                                 f"{raw.strip()!r}") from None
            if len(vals) != 2:
                raise ValueError(f"{path}, line {lineno}: expected two columns t, X, got "
                                 f"{len(vals)}: {raw.strip()!r}")
            if not all(math.isfinite(v) for v in vals):
                raise ValueError(f"{path}, line {lineno}: values must be finite, got "
                                 f"{raw.strip()!r}")
            if ts and vals[0] <= ts[-1]:
                raise ValueError(f"{path}, line {lineno}: time t = {vals[0]!r} s is not "
                                 f"greater than t = {ts[-1]!r} s on line {prev_line}; times "
                                 "must be strictly increasing")
            ts.append(vals[0])
            xs.append(vals[1])
            prev_line = lineno
        if len(ts) < 2:
            raise ValueError(f"{path}: a paddle record needs at least 2 (t, X) rows, "
                             f"found {len(ts)}")
        return cls(ts, xs, kind=kind, source=str(path))

    def position(self, t):
        t = np.asarray(t, dtype=float)
        return _ret(np.asarray(self._pp(np.clip(t, self.t[0], self.t[-1]))))

    def velocity(self, t):
        t = np.asarray(t, dtype=float)
        U = self._pp(np.clip(t, self.t[0], self.t[-1]), 1)
        return _ret(np.where((t >= self.t[0]) & (t <= self.t[-1]), U, 0.0))

    def report(self) -> dict:
        pp = self._pp
        cand = np.concatenate([pp.x, pp.derivative().roots(extrapolate=False)])
        vals = pp(cand[np.isfinite(cand)])
        stroke = float(vals.max() - vals.min())
        return {"name": self.name, "source": self.source, "kind": self.kind,
                "samples": int(self.t.size), "t_first": float(self.t[0]),
                "t_last": float(self.t[-1]), "stroke": stroke,
                "duration": _active_duration(pp, stroke), "peak_velocity": _peak_abs_slope(pp)}


# --------------------------------------------------------------------------------------------
# Factory
# --------------------------------------------------------------------------------------------

_KEYS = {
    "solitary": ({"height"}, {"theory", "t0"}),
    "sinusoid": ({"amplitude", "period"}, {"ramp", "phase"}),
    "csv": ({"file"}, {"interpolation"}),
    "regular": ({"height", "period"}, {"ramp", "paddle", "hinge_fraction", "second_order"}),
    "irregular": ({"hs", "tp"}, {"gamma", "duration", "seed", "ramp", "paddle",
                                 "hinge_fraction"}),
}
_THEORY = {"first_order": first_order, "grimshaw": grimshaw_third_order,
           "grimshaw_third_order": grimshaw_third_order}


def solitary_law(height: float, theory: str, depth: float, g: float, t_end: float,
                 t0: float | None = None) -> "GoringSolitary":
    """Goring's law for a solitary wave of ``height`` by ``theory`` (first_order, grimshaw),
    integrated to ``t_end`` or until the wave has left the paddle, whichever is later (but
    at most to 100 times the latter)."""
    wave = _THEORY[theory](height, depth, g)
    t0 = _default_t0(wave, 1e-4) if t0 is None else t0
    # past 100 strokes' ends the paddle is still to round-off (a longer run's paddle then
    # holds its place), so an ODE to a very late time.end is not integrated to there
    motion_end = _default_t_end(wave, t0)
    law = GoringSolitary(wave, t0=t0, t_end=min(max(t_end, motion_end), 100.0 * motion_end))
    # the report's t_end is the stroke's end whatever the run's length (the integration
    # runs to the run's end, ``integration_end``)
    law.motion_end = motion_end
    return law


def make_motion(spec: Mapping, depth: float, g: float, t_end: float):
    """The paddle law a case asks for.

    ``spec``: ``{"kind": "solitary", "height": H, "theory": "first_order" | "grimshaw",
    "t0": optional}``, ``{"kind": "sinusoid", "amplitude": A, "period": T, "ramp": t_r,
    "phase": φ}``, ``{"kind": "regular", "height": H, "period": T, "ramp": t_r, "paddle":
    "piston" | "flap", "hinge_fraction": d_h/d, "second_order": bool}``, ``{"kind":
    "irregular", "hs", "tp", "gamma", "duration", "seed", "ramp", "paddle",
    "hinge_fraction"}`` or ``{"kind": "csv", "file": path, "interpolation": "cubic" | "pchip"}``
    (keys with value None count as absent). ``depth`` (m) and ``g`` (m/s²) define the
    solitary wave; ``t_end`` (s), the end of the simulation, extends the Goring ODE
    integration so the law is the ODE's solution over the whole run.
    """
    if not isinstance(spec, Mapping):
        raise ValueError(f"the motion spec must be a mapping, got {type(spec).__name__}")
    kind = spec.get("kind")
    if kind not in _KEYS:
        raise ValueError(f"motion kind {kind!r} is unknown; known kinds: "
                         f"{', '.join(sorted(_KEYS))}")
    depth = _positive("depth", depth)
    g = _positive("g", g)
    t_end = _positive("t_end", t_end)
    need, optional = _KEYS[kind]
    given = {k: v for k, v in spec.items() if k != "kind" and v is not None}
    extra = sorted(set(given) - need - optional)
    if extra:
        raise ValueError(f"motion kind {kind!r} does not take {', '.join(extra)}; it takes "
                         f"{', '.join(sorted(need | optional))}")
    missing = sorted(need - set(given))
    if missing:
        raise ValueError(f"motion kind {kind!r} needs {', '.join(missing)}")
    if kind == "solitary":
        theory = given.get("theory", "first_order")
        if theory not in _THEORY:
            raise ValueError(f"solitary theory {theory!r} is unknown; known: "
                             f"{', '.join(_THEORY)}")
        t0 = given.get("t0")
        return solitary_law(_positive("height", given["height"]), theory, depth, g, t_end,
                            t0=None if t0 is None else _positive("t0", t0))
    if kind == "sinusoid":
        return Sinusoid(given["amplitude"], given["period"], ramp=given.get("ramp", 0.0),
                        phase=given.get("phase", 0.0))
    if kind == "regular":
        return RegularPaddle(given["height"], given["period"], depth, g,
                             ramp=given.get("ramp", 0.0), paddle=given.get("paddle", "piston"),
                             hinge_fraction=given.get("hinge_fraction", 1.0),
                             second_order=given.get("second_order", False))
    if kind == "irregular":
        return IrregularPaddle(given["hs"], given["tp"], given.get("gamma", 3.3),
                               given.get("duration", t_end), given.get("seed", 1), depth, g,
                               ramp=given.get("ramp", 0.0), paddle=given.get("paddle", "piston"),
                               hinge_fraction=given.get("hinge_fraction", 1.0))
    return TimeSeries.from_csv(given["file"], kind=given.get("interpolation", "cubic"))
