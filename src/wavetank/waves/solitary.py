"""Solitary waves on a flat bed: first-order and third-order profiles, exact celerity.

All quantities are dimensional (SI): still-water depth ``d`` (m), wave height ``H`` (m, crest
above still water), gravity ``g`` (m/s²). ``ε = H/d`` is the relative height.

First order (Boussinesq 1872; the form used by Goring 1978 for his piston law)::

    η(x, t) = H sech²(K (x − x0 − c t)),   K = √(3H / (4d³)),   c = √(g (d + H)).

Third order (Grimshaw 1971, in the form Fenton 1972 gives: his ninth-order series truncated
at ε³)::

    X = x − x0 − c t,   s = sech(α X / d),   q = tanh(α X / d),
    η/d = ε s² − ¾ ε² s² q² + ε³ (⅝ s² q² − 101/80 s⁴ q²),
    α   = √(3ε/4) (1 − ⅝ ε + 71/128 ε²),
    c/√(g d) = 1 + ½ ε − 3/20 ε² + 3/56 ε³.

Exact (fully nonlinear, irrotational Euler) celerity: Fenton's (1972) ninth-order series for
the squared Froude number F² = c²/(g d); see :func:`exact_celerity`.

References
----------
* Boussinesq, J. (1872). J. Math. Pures Appl. 17, 55–108.
* Goring, D. G. (1978). Tsunamis — the propagation of long waves onto a shelf. Report
  KH-R-38, W. M. Keck Laboratory, California Institute of Technology.
* Grimshaw, R. (1971). The solitary wave in water of variable depth. Part 2. J. Fluid Mech.
  46, 611–622.
* Fenton, J. (1972). A ninth-order solution for the solitary wave. J. Fluid Mech. 53, 257–271.
* Longuet-Higgins, M. S. & Fenton, J. D. (1974). On the mass, momentum, energy and
  circulation of a solitary wave. II. Proc. R. Soc. Lond. A 340, 471–493.
* Clamond, D. & Dutykh, D. (2013). Fast accurate computation of the fully nonlinear solitary
  surface gravity waves. Computers & Fluids 84, 35–38 (used, outside this package, to check
  the celerity series and the profiles; see ``tests/test_waves.py``).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

__all__ = ["SolitaryWave", "first_order", "grimshaw_third_order", "exact_celerity",
           "MAX_RELATIVE_HEIGHT"]

#: Largest H/d accepted. Beyond McCowan's (1894) breaking ratio 0.78 the series below are
#: unreliable (the highest solitary wave has H/d ≈ 0.833, Longuet-Higgins & Fenton 1974).
MAX_RELATIVE_HEIGHT = 0.78

#: Fenton (1972), c²/(g d) = Σ a_n εⁿ, n = 0..9. a_4, a_5 are the rationals behind Fenton's
#: decimals −0.0342857, −0.0315195 (they follow from squaring the series for c/√(gd):
#: 1 + ε/2 − 3ε²/20 + 3ε³/56 − 309ε⁴/5600 + 12237ε⁵/616000); a_6..a_9 are his decimals.
_FENTON_F2 = (1.0, 1.0, -1.0 / 20.0, -3.0 / 70.0, -6.0 / 175.0, -2427.0 / 77000.0,
              -0.0292784, -0.0268451, -0.0239398, -0.0205099)

_THEORIES = ("first_order", "grimshaw_third_order")


def _sech(z):
    """sech z without overflow for large |z|: 2 e^{-|z|} / (1 + e^{-2|z|})."""
    a = np.exp(-np.abs(z))
    return 2.0 * a / (1.0 + a * a)


def _check_params(H, d, g) -> tuple[float, float, float]:
    vals = {}
    for name, v in (("H", H), ("d", d), ("g", g)):
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a number, got {v!r}") from None
        if not math.isfinite(f) or f <= 0.0:
            raise ValueError(f"{name} must be a positive finite number, got {name} = {v!r}")
        vals[name] = f
    H, d, g = vals["H"], vals["d"], vals["g"]
    if H / d > MAX_RELATIVE_HEIGHT:
        raise ValueError(f"H/d = {H / d:.4g} (H = {H!r}, d = {d!r}) exceeds "
                         f"{MAX_RELATIVE_HEIGHT}: the solitary wave is at or beyond breaking "
                         "and these theories do not apply")
    return H, d, g


@dataclass(frozen=True)
class SolitaryWave:
    """A solitary wave of permanent form travelling in +x over a flat bed.

    Build it with :func:`first_order` or :func:`grimshaw_third_order`.

    Attributes
    ----------
    H, d, g : crest height above still water (m), still-water depth (m), gravity (m/s²).
    K : the decay rate of the profile (1/m): K = √(3H/(4d³)) for first order, K = α/d for
        Grimshaw's third order (α < √(3ε/4): the third-order wave is wider).
    c : celerity (m/s) of the theory (√(g(d+H)) for first order, Fenton's third-order series
        for Grimshaw); compare :func:`exact_celerity`.
    theory : ``"first_order"`` or ``"grimshaw_third_order"``.
    """

    H: float
    d: float
    g: float
    K: float
    c: float
    theory: str = "first_order"

    def __post_init__(self):
        _check_params(self.H, self.d, self.g)
        for name in ("K", "c"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive finite number, got {name} = {v!r}")
        if self.theory not in _THEORIES:
            raise ValueError(f"theory = {self.theory!r} is not one of {', '.join(_THEORIES)}")

    @property
    def epsilon(self) -> float:
        """Relative height ε = H/d."""
        return self.H / self.d

    def eta(self, x, t, x0: float = 0.0):
        """Surface elevation η (m above still water) at positions x (m) and times t (s).

        The crest is at x = x0 + c t. ``x`` and ``t`` broadcast against each other (numpy
        arrays or scalars); a scalar result is returned as a float.
        """
        X = np.asarray(x, dtype=float) - x0 - self.c * np.asarray(t, dtype=float)
        s = _sech(self.K * X)
        s2 = s * s
        if self.theory == "first_order":
            out = self.H * s2
        else:
            e = self.epsilon
            q2 = 1.0 - s2            # tanh² = 1 − sech²
            out = self.d * (e * s2 - 0.75 * e**2 * s2 * q2
                            + e**3 * (0.625 * s2 * q2 - 101.0 / 80.0 * s2 * s2 * q2))
        return float(out) if out.ndim == 0 else out

    def mass(self) -> float:
        """Excess volume per unit width, M = ∫ η dx (m²), integrated analytically.

        First order: M = 2H/K. Third order, with ∫sech² = 2, ∫sech⁴ = 4/3, ∫sech⁶ = 16/15 (in
        units of d/α): M = (d²/α) (2ε − ε²/2 + 2ε³/25).

        A Goring paddle following the wave has the stroke S = M/d (the paddle displaces the
        wave's volume; see :class:`wavetank.waves.GoringSolitary`).
        """
        if self.theory == "first_order":
            return 2.0 * self.H / self.K
        e, d = self.epsilon, self.d
        alpha = self.K * d
        return d * d / alpha * (2.0 * e - 0.5 * e**2 + 0.08 * e**3)


def first_order(H: float, d: float, g: float = 9.81) -> SolitaryWave:
    """First-order (Boussinesq) solitary wave, as used by Goring (1978).

    η = H sech²(K (x − x0 − c t)),  K = √(3H/(4d³)),  c = √(g (d + H)).

    c = √(g(d+H)) is the first-order celerity (Boussinesq; Russell's empirical law); it
    *overestimates* the exact celerity (1.8793 vs 1.8774 m/s at H/d = 0.2, d = 0.3 m).
    """
    H, d, g = _check_params(H, d, g)
    return SolitaryWave(H=H, d=d, g=g, K=math.sqrt(3.0 * H / (4.0 * d**3)),
                        c=math.sqrt(g * (d + H)), theory="first_order")


def grimshaw_third_order(H: float, d: float, g: float = 9.81) -> SolitaryWave:
    """Third-order solitary wave of Grimshaw (1971), in Fenton's (1972) notation.

    With ε = H/d, X = x − x0 − c t, s = sech(αX/d), q = tanh(αX/d)::

        η/d = ε s² − ¾ ε² s² q² + ε³ (⅝ s² q² − 101/80 s⁴ q²)
        α   = √(3ε/4) (1 − ⅝ ε + 71/128 ε²)
        c   = √(g d) (1 + ε/2 − 3ε²/20 + 3ε³/56)

    This is Fenton's ninth-order solution truncated at ε³ (Fenton 1972; it is Grimshaw's
    third-order result). Every correction term carries q² = tanh², so the crest
    (X = 0, q = 0) is exactly H, whatever ε. The decay rate α/d is *smaller* than the first
    order K = √(3ε/4)/d by the factor (1 − ⅝ε + 71/128 ε²) (0.897 at ε = 0.2, 0.849 at
    ε = 0.35): the third-order wave is wider and carries ~6–8 % more volume, close to the
    exact wave's (see the tests). Against the exact profile (Clamond & Dutykh 2013) the
    largest error is 0.14 % of H at ε = 0.2 and 0.65 % at ε = 0.35 (first order: 3.6 %, 5.0 %).

    The returned wave's ``K`` is α/d and its ``c`` the third-order celerity above.
    """
    H, d, g = _check_params(H, d, g)
    e = H / d
    alpha = math.sqrt(0.75 * e) * (1.0 - 0.625 * e + 71.0 / 128.0 * e**2)
    c = math.sqrt(g * d) * (1.0 + 0.5 * e - 0.15 * e**2 + 3.0 / 56.0 * e**3)
    return SolitaryWave(H=H, d=d, g=g, K=alpha / d, c=c, theory="grimshaw_third_order")


def exact_celerity(H: float, d: float, g: float = 9.81) -> float:
    """Celerity (m/s) of the exact irrotational (Euler) solitary wave of height H on depth d.

    Fenton's (1972) ninth-order series for the squared Froude number::

        c²/(g d) = 1 + ε − 1/20 ε² − 3/70 ε³ − 6/175 ε⁴ − 2427/77000 ε⁵
                   − 0.0292784 ε⁶ − 0.0268451 ε⁷ − 0.0239398 ε⁸ − 0.0205099 ε⁹

    (ε = H/d; −6/175 = −0.0342857 and −2427/77000 = −0.0315195 are Fenton's decimals as
    fractions; the terms to ε³ are Laitone's/Grimshaw's). −309/5600 is the ε⁴ coefficient of
    the series for c/√(gd), not of c²/(gd).

    Accuracy, against the numerically exact solution (Babenko equation, Clamond & Dutykh
    2013, 16384 modes): |Δc|/c = 7e-9 at ε = 0.2, 8e-7 at 0.35, 3e-5 at 0.5, 2e-4 at 0.6,
    1.2e-3 at 0.7, 5e-3 at 0.78 (the series is asymptotic; a RuntimeWarning is issued above
    ε = 0.6). At d = 0.3 m, g = 9.81: 1.877367 m/s for ε = 0.2 and 1.986803 m/s for ε = 0.35.
    """
    H, d, g = _check_params(H, d, g)
    e = H / d
    if e > 0.6:
        warnings.warn(f"exact_celerity: H/d = {e:.3g} > 0.6, Fenton's series is accurate only "
                      "to ~1e-3 (0.7) .. 5e-3 (0.78) there", RuntimeWarning, stacklevel=2)
    F2 = 0.0
    for a in reversed(_FENTON_F2):          # Horner
        F2 = F2 * e + a
    return math.sqrt(g * d * F2)
