"""The weakly nonlinear envelope of a wave train entering a flume: the spatial nonlinear
Schrödinger equation, a reference for how a ramped train's front evolves.

η = Re A(x, t) e^{i(k₀x − ω₀t)}, with A given at the paddle end (x = 0) as a function of time.
In the frame τ = t − x / c_g the envelope obeys

    ∂A/∂x = −i (k''/2) ∂²A/∂τ² − i ν |A|² A,

with k'' = d²k/dω² from the finite-depth dispersion relation (finite differences of
``linear.wavenumber``) and ν = k₀³, the deep-water Stokes correction (at fixed ω a uniform train
of amplitude a has k = k₀ (1 − (ka)²)). The deep-water ν and the missing mean flow make it a
deep-water model: use it for kd ≳ 2 (at kd = 2.5, tanh kd = 0.987). Both terms have the same
sign (focusing): a uniform train is Benjamin–Feir unstable, and a ramped front overshoots.

Solved by Strang splitting in x (the dispersive half-steps exactly in Fourier space in τ, the
nonlinear step exactly in τ), on a τ window wide enough that the train returns to rest before
it wraps round. Each step conserves ∫|A|² dτ to round-off.

References: Lo & Mei (1985), J. Fluid Mech. 150, 395–416 (the spatial form); Mei, Stiassnie &
Yue (2005), *Theory and Applications of Ocean Surface Waves*, ch. 13.
"""
from __future__ import annotations

import math

import numpy as np

from .linear import wavenumber


def envelope_coefficients(period: float, depth: float, g: float = 9.81) -> dict:
    """k₀, 1/c_g = dk/dω, k'' = d²k/dω² (finite depth) and ν = k₀³ at the period."""
    w0 = 2.0 * math.pi / period
    dw = 1e-3 * w0
    k0 = wavenumber(w0, depth, g)
    kp = (wavenumber(w0 + dw, depth, g) - wavenumber(w0 - dw, depth, g)) / (2 * dw)
    kpp = (wavenumber(w0 + dw, depth, g) - 2 * k0 + wavenumber(w0 - dw, depth, g)) / dw ** 2
    return {"k0": k0, "inverse_group_velocity": kp, "kpp": kpp, "nu": k0 ** 3}


def nls_envelope(a_paddle, tau, xs, period: float, depth: float, g: float = 9.81,
                 dx: float | None = None, nonlinear: bool = True):
    """|A| and A at each x in ``xs`` (sorted, ≥ 0) for the envelope ``a_paddle`` (complex or
    real amplitude in m, sampled at the uniform times ``tau``; it must be at rest at both ends
    of the window). Returns (A: (len(xs), len(tau)) complex, t: (len(xs), len(tau)) the lab
    times τ + x / c_g). ``dx`` defaults to a step that keeps the nonlinear phase per step
    under 0.01 rad (and at most a twentieth of a wavelength); the dispersive half-steps are
    exact for any step."""
    tau = np.asarray(tau, float)
    A = np.asarray(a_paddle, complex).copy()
    xs = np.asarray(xs, float)
    if tau.ndim != 1 or A.shape != tau.shape or tau.size < 4:
        raise ValueError("nls_envelope needs a 1-D time axis and one amplitude per time")
    if np.any(np.diff(xs) < 0) or (xs.size and xs[0] < 0):
        raise ValueError("nls_envelope needs the positions sorted and non-negative")
    c = envelope_coefficients(period, depth, g)
    dt = float(tau[1] - tau[0])
    om = 2 * np.pi * np.fft.fftfreq(tau.size, dt)
    nu = c["nu"] if nonlinear else 0.0
    a_max = float(np.max(np.abs(A)))
    if dx is None:
        dx = min(0.01 / max(nu * a_max ** 2, 1e-12), 0.05 * 2 * math.pi / c["k0"])
    out = np.empty((xs.size, tau.size), complex)
    x = 0.0
    for i, xt in enumerate(xs):
        n = int(math.ceil((xt - x) / dx - 1e-9))
        if n > 0:
            h = (xt - x) / n
            half = np.exp(0.5j * c["kpp"] * om ** 2 * (0.5 * h))
            for _ in range(n):
                A = np.fft.ifft(np.fft.fft(A) * half)
                A *= np.exp(-1j * nu * h * np.abs(A) ** 2)
                A = np.fft.ifft(np.fft.fft(A) * half)
            x = xt
        out[i] = A
    t = tau[None, :] + c["inverse_group_velocity"] * xs[:, None]
    return out, t
