"""Linear wave theory for the wavemaker: dispersion, the piston's transfer function, spectra.

* ``wavenumber(ω, d, g)``: the root of ω² = g k tanh(k d) (Newton from Fenton & McKee's
  explicit approximation; relative error below 1e-12).
* ``piston_height_to_stroke(kd)``: Biesel's transfer function for a piston,
  H/S = 2 (cosh 2kd − 1) / (sinh 2kd + 2kd)  (S the full stroke, 2× the paddle amplitude),
  → kd in shallow water (H/S ≈ kd), → 2 in deep water.
* ``flap_height_to_stroke(kd, hinge_fraction)``: the same for a flap hinged at depth
  d_h = hinge_fraction · d below the still water (1: on the bed), S the full stroke at the
  still-water line: H/S = 4 sinh kd [sinh kd − (cosh kd − cosh kl)/(k d_h)] / (sinh 2kd + 2kd),
  l = d − d_h the hinge's height above the bed (l = 0 gives the textbook flap
  4 sinh kd (kd sinh kd − cosh kd + 1) / (kd (sinh 2kd + 2kd))). Both follow from projecting
  the paddle's displacement profile f(z) on the progressive mode cosh k(d + z):
  H/S = 4 k sinh kd ∫_{−d}^{0} f cosh k(d + z) dz / (sinh 2kd + 2kd).
* ``piston_second_order_stroke(height, kd, depth)``: Madsen's (1971) second-order piston
  correction, the amplitude of the sin 2ωt term that cancels the spurious free second
  harmonic: (H² / (32 d)) (3 cosh kd / sinh³ kd − 2 / m₁), m₁ = the piston's H/S.
* ``jonswap(f, hs, tp, gamma)``: the JONSWAP spectrum (σ = 0.07 below the peak, 0.09 above)
  scaled so that 4 √m0 = Hs; ``gamma = 1`` is Pierson–Moskowitz.
* ``irregular_components``: amplitudes and random phases of a discretised spectrum,
  reproducible from the seed.
* ``linear_far_field(position, xs, t_end, depth)``: η(x, t) an ideal linear flume's gauges
  read for a given paddle motion, ramp and front included (each frequency of the
  displacement through the transfer function and its own dispersion relation).

References: Dean & Dalrymple (1991), *Water Wave Mechanics for Engineers and Scientists*,
ch. 6 (wavemaker theory); Fenton & McKee (1990), Coastal Eng. 14, 499–513; Hasselmann et al.
(1973), the JONSWAP report; Madsen, O. S. (1971), On the generation of long waves, J.
Geophys. Res. 76(36), 8672–8683; Goda (2010), *Random Seas and Design of Maritime Structures*.
"""
from __future__ import annotations

import math

import numpy as np


def wavenumber(omega: float, depth: float, g: float = 9.81) -> float:
    """k (1/m) from ω² = g k tanh(k d)."""
    if omega <= 0 or depth <= 0 or g <= 0:
        raise ValueError(f"wavenumber needs ω, d, g > 0 (got {omega}, {depth}, {g})")
    k0 = omega * omega / g
    # Fenton & McKee (1990), explicit to 1.5%
    k = k0 / math.tanh((k0 * depth) ** 0.75) ** (2.0 / 3.0)
    for _ in range(50):
        t = math.tanh(k * depth)
        f = g * k * t - omega * omega
        df = g * t + g * k * depth * (1.0 - t * t)
        dk = f / df
        k -= dk
        if abs(dk) < 1e-14 * k:
            break
    return k


def period_of(k: float, depth: float, g: float = 9.81) -> float:
    return 2.0 * math.pi / math.sqrt(g * k * math.tanh(k * depth))


def piston_height_to_stroke(kd: float) -> float:
    """Biesel: wave height over full stroke for a piston, H/S."""
    return 2.0 * (math.cosh(2.0 * kd) - 1.0) / (math.sinh(2.0 * kd) + 2.0 * kd)


def flap_height_to_stroke(kd: float, hinge_fraction: float = 1.0) -> float:
    """Wave height over full stroke at the still-water line for a flap hinged at depth
    ``hinge_fraction`` · d below the still water (1: on the bed)."""
    if not 0.0 < hinge_fraction <= 1.0:
        raise ValueError(f"the flap's hinge must lie between the still-water line and the bed: "
                         f"hinge_fraction = {hinge_fraction} (hinge depth / water depth) is not "
                         "in (0, 1]")
    khd = kd * hinge_fraction                 # k d_h
    kl = kd - khd                             # k l, the hinge's height above the bed
    sh = math.sinh(kd)
    return 4.0 * sh * (sh - (math.cosh(kd) - math.cosh(kl)) / khd) / \
        (math.sinh(2.0 * kd) + 2.0 * kd)


def paddle_height_to_stroke(kd: float, paddle: str = "piston",
                            hinge_fraction: float = 1.0) -> float:
    """H/S of a ``piston`` or a ``flap`` (hinged at ``hinge_fraction`` · d below still water)."""
    if paddle == "piston":
        return piston_height_to_stroke(kd)
    if paddle == "flap":
        return flap_height_to_stroke(kd, hinge_fraction)
    raise ValueError(f"paddle {paddle!r} is unknown: use 'piston' or 'flap'")


def piston_second_order_stroke(height: float, kd: float, depth: float) -> float:
    """Madsen (1971): amplitude (m) of the paddle's sin 2ωt term, in phase with the
    first-order X = (S/2) sin ωt, that suppresses the free second harmonic of a piston."""
    m1 = piston_height_to_stroke(kd)
    return height * height / (32.0 * depth) * (3.0 * math.cosh(kd) / math.sinh(kd) ** 3
                                                 - 2.0 / m1)


def group_velocity(k: float, depth: float, g: float = 9.81) -> float:
    kd = k * depth
    c = math.sqrt(g / k * math.tanh(kd))
    return 0.5 * c * (1.0 + 2.0 * kd / math.sinh(2.0 * kd))


def jonswap(f, hs: float, tp: float, gamma: float = 3.3):
    """S(f) (m² s) with 4 √m0 = hs."""
    f = np.asarray(f, dtype=float)
    fp = 1.0 / tp
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        shape = np.where(f > 0, f ** -5.0 * np.exp(-1.25 * (fp / f) ** 4), 0.0)
        sigma = np.where(f <= fp, 0.07, 0.09)
        r = np.exp(-((f - fp) ** 2) / (2.0 * sigma ** 2 * fp ** 2))
        s = shape * gamma ** r
    # normalise numerically on a fine grid: m0 = hs² / 16
    ff = np.linspace(0.2 * fp, 6.0 * fp, 20001)
    sh = ff ** -5.0 * np.exp(-1.25 * (fp / ff) ** 4)
    sg = np.where(ff <= fp, 0.07, 0.09)
    m0 = np.trapezoid(sh * gamma ** np.exp(-((ff - fp) ** 2) / (2.0 * sg ** 2 * fp ** 2)), ff)
    return s * (hs * hs / 16.0) / m0


def irregular_components(hs: float, tp: float, gamma: float, duration: float, seed: int,
                         f_min_factor: float = 0.5, f_max_factor: float = 3.0):
    """Frequencies f_i = i/duration in [f_min, f_max] × f_p, amplitudes a_i = √(2 S(f_i) Δf)
    and uniformly random phases from ``seed``: η(t) = Σ a_i cos(2π f_i t + φ_i) repeats after
    ``duration``."""
    df = 1.0 / duration
    fp = 1.0 / tp
    i0 = max(1, int(math.ceil(f_min_factor * fp / df)))
    i1 = int(math.floor(f_max_factor * fp / df))
    f = np.arange(i0, i1 + 1) * df
    a = np.sqrt(2.0 * jonswap(f, hs, tp, gamma) * df)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, f.size)
    return f, a, phase


def damping_zone_reflection(strength_over_omega: float, length_over_wavelength: float) -> float:
    """|R| of a damping zone in a linear long-wave model: η_t + h u_x = 0,
    u_t + g η_x = −σ u with σ = σ_max ξ² over the zone (ξ from 0 at its start to 1 at the wall
    behind it), u = 0 at the wall. In units ω = c = 1 it depends on σ_max/ω and the zone's
    length in wavelengths only. Integrated from the wall back to the zone's start, where the
    wave is split into the incident and reflected parts (u = ±c η / h). Without damping |R| = 1;
    it is what ``absorption.strength``'s default is chosen by."""
    from scipy.integrate import solve_ivp

    s, zl = float(strength_over_omega), 2.0 * math.pi * float(length_over_wavelength)
    if zl <= 0:
        return 1.0

    def rhs(x, y):
        xi = min(max(x / zl, 0.0), 1.0)
        eta, u = y
        return [-(1j + s * xi * xi) * u, -1j * eta]

    sol = solve_ivp(rhs, [zl, 0.0], [1.0 + 0j, 0j], method="DOP853", rtol=1e-10, atol=1e-12)
    eta, u = sol.y[0, -1], sol.y[1, -1]
    return float(abs((eta - u) / (eta + u)))


def linear_far_field(position, xs, t_end: float, depth: float, g: float = 9.81,
                     paddle: str = "piston", hinge_fraction: float = 1.0,
                     f_max: float = 2.0, dt: float = 0.01):
    """η(x, t) at ``xs`` for 0 ≤ t ≤ ``t_end`` by linear wavemaker theory from the paddle's
    displacement ``position(t)`` (at rest before t = 0): each frequency of the displacement
    makes a progressive wave of height (H/S)(kd) times its stroke, leading the displacement
    by a quarter period, η̂(x, ω) = i (H/S)(k d) X̂(ω) e^{−ikx}, propagated with its own k(ω)
    (the evanescent modes, gone a depth or so from the paddle, are left out). What the
    gauges of an ideal linear flume read, the ramp's front and its dispersion included.

    The displacement is sampled every ``dt`` up to ``t_end`` and tapered to rest over one
    more ``t_end / 20``; the record is padded with rest long enough that nothing wraps
    round the FFT's period into [0, t_end] below ``f_max`` Hz (components above it are
    dropped). Returns (t, η) with η of shape (len(xs), len(t))."""
    xs = np.asarray(xs, float)
    if t_end <= 0 or dt <= 0 or f_max <= 0:
        raise ValueError("linear_far_field needs t_end, dt, f_max > 0")
    taper = t_end / 20.0
    cg_min = group_velocity(wavenumber(2 * math.pi * f_max, depth, g), depth, g)
    period = t_end + taper + float(np.max(np.abs(xs), initial=0.0)) / cg_min + 2 * taper
    n = int(math.ceil(period / dt))
    n += n % 2
    t = np.arange(n) * dt
    X = np.asarray(position(np.minimum(t, t_end + taper)), float)
    u = np.clip((t - t_end) / taper, 0.0, 1.0)
    X = X * 0.5 * (1.0 + np.cos(np.pi * u))            # back to rest after t_end
    Xf = np.fft.rfft(X)
    f = np.fft.rfftfreq(n, dt)
    keep = np.flatnonzero((f > 0) & (f <= f_max))
    k = np.array([wavenumber(2 * math.pi * fi, depth, g) for fi in f[keep]])
    hs = np.array([paddle_height_to_stroke(min(kd, 20.0), paddle, hinge_fraction)
                   for kd in k * depth])
    eta = np.empty((xs.size, n))
    for i, x in enumerate(xs):
        E = np.zeros_like(Xf)
        E[keep] = 1j * hs * Xf[keep] * np.exp(-1j * k * x)
        eta[i] = np.fft.irfft(E, n)
    sel = t <= t_end + 1e-12
    return t[sel], eta[:, sel]
