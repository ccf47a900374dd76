"""Solitary-wave theory and the paddle laws (wavetank.waves); no CFD here.

Reference values marked "exact" were computed with the Babenko-equation / Petviashvili method
of Clamond & Dutykh (2013, Computers & Fluids 84) at 16384 Fourier modes (iteration change
< 1e-14): the fully nonlinear Euler solitary wave, independent of any series.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from wavetank.waves import (GoringSolitary, Sinusoid, SolitaryWave, TimeSeries, exact_celerity,
                            first_order, grimshaw_third_order, make_motion)

G, D = 9.81, 0.3
EPS = [0.2, 0.35]
# exact: squared Froude number c²/(g d) and mass ∫η dx / d²
EXACT_F2 = {0.1: 1.099453366798855, 0.2: 1.1975898884536453, 0.35: 1.3412763128068979,
            0.5: 1.478119673030387}
EXACT_MASS = {0.2: 1.0976560588348643, 0.35: 1.4904984837785917}
THEORIES = {"first_order": first_order, "grimshaw": grimshaw_third_order}


def _mass_numeric(wave: SolitaryWave) -> float:
    L = 40.0 / wave.K                       # sech² < 1e-33 at the ends
    x = np.linspace(-L, L, 400001)
    return float(np.trapezoid(wave.eta(x, 0.0), x))


# --------------------------------------------------------------------------------------------
# solitary.py
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("eps", EPS)
def test_first_order_parameters_crest_and_symmetry(eps):
    H = eps * D
    w = first_order(H, D, G)
    assert w.K == pytest.approx(math.sqrt(3 * H / (4 * D**3)), rel=1e-15)
    assert w.c == pytest.approx(math.sqrt(G * (D + H)), rel=1e-15)
    assert w.theory == "first_order"
    # crest at x = x0 + c t, of height H
    assert w.eta(0.0, 0.0) == H
    assert w.eta(1.5 + w.c * 2.0, 2.0, x0=1.5) == pytest.approx(H, rel=1e-14)
    x = np.linspace(0.01, 8.0, 200)
    np.testing.assert_allclose(w.eta(x, 0.0), w.eta(-x, 0.0), rtol=1e-14, atol=0)
    np.testing.assert_allclose(w.eta(x, 0.0), H / np.cosh(w.K * x) ** 2, rtol=1e-13)
    assert np.all(w.eta(x, 0.0) < H)
    # arrays broadcast; far tails underflow to 0 without overflow warnings
    out = w.eta(x[:, None], np.array([0.0, 1.0])[None, :])
    assert out.shape == (200, 2)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        assert w.eta(1e6, 0.0) == 0.0


@pytest.mark.parametrize("eps", EPS)
def test_grimshaw_crest_symmetry_and_coefficients(eps):
    H = eps * D
    w = grimshaw_third_order(H, D, G)
    alpha = math.sqrt(0.75 * eps) * (1 - 5 / 8 * eps + 71 / 128 * eps**2)
    assert w.K == pytest.approx(alpha / D, rel=1e-15)
    assert w.K < first_order(H, D, G).K          # the third-order wave is wider
    assert w.c == pytest.approx(math.sqrt(G * D) * (1 + eps / 2 - 3 / 20 * eps**2
                                                    + 3 / 56 * eps**3), rel=1e-15)
    # q = tanh = 0 at the crest: every correction vanishes, the crest is exactly H
    assert w.eta(0.0, 0.0) == pytest.approx(H, rel=1e-15)
    x = np.linspace(1e-3, 10.0, 500)
    e = w.eta(x, 0.0)
    np.testing.assert_allclose(e, w.eta(-x, 0.0), rtol=1e-14, atol=0)
    assert np.all((e > 0) & (e < H)) and np.all(np.diff(e) < 0)   # a single hump
    # the formula, written out independently
    s, q = 1 / np.cosh(alpha * x / D), np.tanh(alpha * x / D)
    ref = D * (eps * s**2 - 0.75 * eps**2 * s**2 * q**2
               + eps**3 * (5 / 8 * s**2 * q**2 - 101 / 80 * s**4 * q**2))
    np.testing.assert_allclose(e, ref, rtol=1e-12)


@pytest.mark.parametrize("eps", EPS)
def test_masses(eps):
    """∫η dx: the analytic masses are right, and Grimshaw's is near the exact wave's.

    Asserted: numeric quadrature = analytic mass (1e-9); Grimshaw's mass is 6 % (ε = 0.2) to
    8 % (ε = 0.35) larger than first order's (both are the same wave to leading order, so the
    ratio must stay near 1: we bound it in (1, 1.1)), and it is within 1.5 % of the exact mass
    while the first-order one is 5.9-8.3 % low: the wider third-order profile (α/d < K) is
    what makes the difference. This is what a Goring paddle displaces (S = M/d).
    """
    H = eps * D
    w1, w3 = first_order(H, D, G), grimshaw_third_order(H, D, G)
    for w in (w1, w3):
        assert _mass_numeric(w) == pytest.approx(w.mass(), rel=1e-9)
    assert w1.mass() == pytest.approx(4 * D**2 * math.sqrt(eps / 3), rel=1e-14)
    m1, m3, mx = w1.mass() / D**2, w3.mass() / D**2, EXACT_MASS[eps]
    assert 1.0 < m3 / m1 < 1.10
    assert abs(m3 / mx - 1) < 0.015
    assert 0.05 < 1 - m1 / mx < 0.09
    assert abs(m3 - mx) < abs(m1 - mx)


def test_exact_celerity_targets():
    """The project's targets (d = 0.3 m, g = 9.81) to 2e-4 m/s, and the first-order
    √(g(d+H)) overestimates both."""
    for eps, target in ((0.2, 1.8774), (0.35, 1.9868)):
        H = eps * D
        c = exact_celerity(H, D, G)
        assert abs(c - target) < 2e-4, (eps, c)
        assert math.sqrt(G * (D + H)) > c
        assert first_order(H, D, G).c - c > 1e-3            # 1.9 mm/s, 6.4 mm/s
        assert abs(grimshaw_third_order(H, D, G).c - c) < 1.5e-3


@pytest.mark.parametrize("eps,tol", [(0.1, 1e-9), (0.2, 1e-7), (0.35, 5e-6), (0.5, 1e-4)])
def test_exact_celerity_against_numerically_exact_wave(eps, tol):
    """Fenton's ninth-order series against the Euler solution (squared Froude number)."""
    F2 = exact_celerity(eps * D, D, G) ** 2 / (G * D)
    assert abs(F2 - EXACT_F2[eps]) < tol


def test_exact_celerity_series_low_orders():
    """At small ε the series is Laitone's/Grimshaw's 1 + ε − ε²/20 − 3ε³/70 + O(ε⁴)."""
    for eps in (1e-3, 1e-2):
        F2 = exact_celerity(eps, 1.0, 1.0) ** 2
        low = 1 + eps - eps**2 / 20 - 3 * eps**3 / 70
        assert abs(F2 - low) < 0.04 * eps**4
    with pytest.warns(RuntimeWarning, match="H/d"):
        exact_celerity(0.7, 1.0, 9.81)


@pytest.mark.parametrize("fn", [first_order, grimshaw_third_order, exact_celerity])
def test_wave_parameter_errors(fn):
    with pytest.raises(ValueError, match=r"H must be a positive.*H = -0\.1"):
        fn(-0.1, 0.3)
    with pytest.raises(ValueError, match=r"d = 0"):
        fn(0.06, 0)
    with pytest.raises(ValueError, match=r"g = nan"):
        fn(0.06, 0.3, float("nan"))
    with pytest.raises(ValueError, match=r"H/d = 0\.9"):
        fn(0.27, 0.3)
    with pytest.raises(ValueError, match="H must be a number"):
        fn("high", 0.3)


# --------------------------------------------------------------------------------------------
# Goring's law
# --------------------------------------------------------------------------------------------

@pytest.fixture(params=EPS, ids=lambda e: f"eps{e}")
def first(request):
    eps = request.param
    w = first_order(eps * D, D, G)
    return w, GoringSolitary(w), GoringSolitary(w, method="ode")


def test_goring_first_order_stroke_start_and_peak(first):
    w, m, _ = first
    H = w.H
    S = math.sqrt(16 * H * D / 3)
    assert m.method == "closed_form"
    assert m.stroke_theory == pytest.approx(S, rel=1e-14)
    r = m.report()
    # the paddle misses start_tol = 1e-4 of S before t = 0, and as much after t_end
    assert r["stroke"] == pytest.approx(S, rel=2.02e-4)
    assert m.position(m.t_end) == pytest.approx(r["stroke"], rel=1e-14)
    assert m.position(50.0) == pytest.approx(S, rel=1.01e-4)      # X(∞) = S (1 − 1e-4)
    # position(0) = 0 exactly, at rest: |U(0)| < 1e-3 of the peak
    assert m.position(0.0) == 0.0
    assert abs(m.velocity(0.0)) < 1e-3 * r["peak_velocity"]
    assert m.position(-1.0) == 0.0 and m.velocity(-1.0) == 0.0
    # peak: the fluid velocity under the crest, c η/(d + η) at η = H
    peak = w.c * H / (D + H)
    assert r["peak_velocity"] == pytest.approx(peak, rel=1e-12)
    tt = np.linspace(0.0, m.t_end, 20001)
    U = m.velocity(tt)
    assert U.max() == pytest.approx(peak, rel=1e-3)
    assert np.all(U > 0)
    # the crest reaches the paddle (U = peak) when c (t - t0) = X, at mid-stroke
    tc = tt[np.argmax(U)]
    assert m.position(tc) == pytest.approx(w.c * (tc - m.t0), abs=2e-3 * S)
    assert m.position(tc) == pytest.approx(S / 2, rel=0.01)
    # t0 by its definition: K c t0 = ½ ln(1/1e-4 − 1)
    assert w.K * w.c * m.t0 == pytest.approx(0.5 * math.log(9999.0), rel=1e-14)
    assert r["duration"] > 0 and r["duration"] < m.t_end
    json.dumps(r)


def test_goring_closed_form_solves_the_ode(first):
    """X = C + (S/2) tanh θ satisfies dX/dt = c η/(d + η) exactly: its velocity is the ODE's
    right-hand side and the finite difference of its position."""
    w, m, _ = first
    t = np.linspace(0.05, m.t_end, 997)
    X, U = m.position(t), m.velocity(t)
    eta = w.eta(X, t - m.t0)
    np.testing.assert_allclose(U, w.c * eta / (w.d + eta), rtol=1e-12, atol=1e-15)
    h = 1e-5
    fd = (m.position(t + h) - m.position(t - h)) / (2 * h)
    np.testing.assert_allclose(fd, U, rtol=0, atol=1e-7 * m.peak_velocity_theory)


def test_goring_ode_route_matches_closed_form(first):
    w, m, ode = first
    assert ode.method == "ode" and ode.t0 == m.t0 and ode.t_end == m.t_end
    S = m.stroke_theory
    t = np.linspace(0.0, m.t_end, 4001)
    np.testing.assert_allclose(ode.position(t), m.position(t), rtol=0, atol=1e-6 * S)
    np.testing.assert_allclose(ode.velocity(t), m.velocity(t), rtol=0,
                               atol=1e-5 * m.peak_velocity_theory)
    r1, r2 = m.report(), ode.report()
    assert r2["stroke"] == pytest.approx(r1["stroke"], rel=1e-8)
    assert r2["duration"] == pytest.approx(r1["duration"], abs=1e-4)
    assert r2["peak_velocity"] == pytest.approx(r1["peak_velocity"], rel=1e-6)
    assert ode.position(0.0) == 0.0
    assert ode.position(m.t_end + 5) == ode.position(m.t_end)
    assert ode.velocity(m.t_end + 5) == 0.0


@pytest.mark.parametrize("eps", EPS)
def test_goring_grimshaw_ode(eps):
    """Grimshaw's wave goes through the ODE route: starts at 0 and at rest, strokes its own
    volume M/d, peaks at c H/(d + H); its velocity is the derivative of its position."""
    H = eps * D
    w = grimshaw_third_order(H, D, G)
    m = GoringSolitary(w)
    assert m.method == "ode"
    r = m.report()
    assert m.position(0.0) == 0.0
    assert abs(m.velocity(0.0)) < 1e-3 * r["peak_velocity"]
    assert r["stroke"] == pytest.approx(w.mass() / D, rel=3e-4)
    assert r["stroke"] > math.sqrt(16 * H * D / 3)       # more volume than first order
    assert r["peak_velocity"] == pytest.approx(w.c * H / (D + H), rel=1e-6)
    t = np.linspace(0.01, m.t_end - 0.01, 801)
    h = 1e-5
    fd = (m.position(t + h) - m.position(t - h)) / (2 * h)
    np.testing.assert_allclose(fd, m.velocity(t), rtol=0, atol=1e-6 * r["peak_velocity"])
    X = m.position(t)
    eta = w.eta(X, t - m.t0)
    np.testing.assert_allclose(m.velocity(t), w.c * eta / (D + eta), rtol=0,
                               atol=1e-6 * r["peak_velocity"])
    with pytest.raises(ValueError, match="closed_form"):
        GoringSolitary(w, method="closed_form")


def test_goring_options_and_errors():
    w = first_order(0.06, D, G)
    m = GoringSolitary(w, t0=2.5, t_end=6.0)
    assert m.t0 == 2.5 and m.report()["t_end"] == 6.0
    assert m.position(0.0) == 0.0
    with pytest.raises(ValueError, match="t0 = -1"):
        GoringSolitary(w, t0=-1)
    with pytest.raises(ValueError, match="start_tol = 0.5"):
        GoringSolitary(w, start_tol=0.5)
    with pytest.raises(ValueError, match="method = 'euler'"):
        GoringSolitary(w, method="euler")
    with pytest.raises(TypeError):
        GoringSolitary(0.06)


# --------------------------------------------------------------------------------------------
# Sinusoid
# --------------------------------------------------------------------------------------------

def test_sinusoid_ramp_is_smooth_and_velocity_analytic():
    A, T, tr = 0.02, 1.3, 2.0
    m = Sinusoid(A, T, ramp=tr)
    assert m.position(0.0) == 0.0 and m.velocity(0.0) == 0.0
    assert m.position(-1.0) == 0.0
    e = 1e-9
    assert m.velocity(tr - e) == pytest.approx(m.velocity(tr + e), abs=1e-7)
    assert m.position(tr - e) == pytest.approx(m.position(tr + e), abs=1e-9)
    t = np.linspace(0.0, 3 * tr, 3001)[1:]
    h = 1e-6
    fd = (m.position(t + h) - m.position(t - h)) / (2 * h)
    np.testing.assert_allclose(fd, m.velocity(t), rtol=0, atol=1e-7)
    after = t[t > tr]
    np.testing.assert_allclose(m.position(after), A * np.sin(2 * np.pi * after / T), atol=1e-15)
    r = m.report()
    assert r["stroke"] == 2 * A and r["peak_velocity"] >= 2 * np.pi * A / T
    assert r["duration"] == pytest.approx(T * math.asin(0.99) / math.pi)
    json.dumps(r)
    # no ramp: a plain sinusoid from t = 0, phase honoured
    p = Sinusoid(A, T, phase=math.pi / 2)
    assert p.position(0.0) == pytest.approx(A)
    assert p.velocity(0.0) == pytest.approx(0.0, abs=1e-15)
    for bad, match in (((0, T), "amplitude = 0"), ((A, -1), "period = -1"),
                       ((A, T, -2), "ramp = -2")):
        with pytest.raises(ValueError, match=match):
            Sinusoid(*bad)


# --------------------------------------------------------------------------------------------
# TimeSeries
# --------------------------------------------------------------------------------------------

def test_csv_round_trip(tmp_path):
    t = np.linspace(0.0, 4.0, 401)
    X = 0.1 * np.sin(t) ** 2
    f = tmp_path / "paddle.csv"
    rows = [f"{a:.17g},{b:.17g}" for a, b in zip(t, X)]
    rows[3] += "  # a trailing comment"
    lines = ["# paddle record", "t_s, X_m"] + rows
    lines.insert(10, "")
    f.write_text("\n".join(lines) + "\n")
    m = TimeSeries.from_csv(f)
    np.testing.assert_allclose(m.position(t), X, rtol=0, atol=1e-15)
    tm = 0.5 * (t[1:] + t[:-1])
    np.testing.assert_allclose(m.position(tm), 0.1 * np.sin(tm) ** 2, atol=1e-9)
    np.testing.assert_allclose(m.velocity(tm), 0.1 * np.sin(2 * tm), atol=1e-6)
    # constant outside the record, at rest
    assert m.position(-1.0) == X[0] and m.position(9.0) == pytest.approx(X[-1], abs=1e-15)
    assert m.velocity(-1.0) == 0.0 and m.velocity(9.0) == 0.0
    r = m.report()
    assert r["stroke"] == pytest.approx(0.1, rel=1e-6)
    assert r["peak_velocity"] == pytest.approx(0.1, rel=1e-5)
    assert r["samples"] == 401
    json.dumps(r)
    # white space separated, pchip, and the same from arrays
    g = tmp_path / "ws.txt"
    g.write_text("\n".join(f"{a:.17g} {b:.17g}" for a, b in zip(t, X)))
    p = TimeSeries.from_csv(g, kind="pchip")
    # PCHIP: third order, flattened at the extrema (X = 0 at t = 0, π): 2e-5 of the stroke
    np.testing.assert_allclose(p.position(tm), 0.1 * np.sin(tm) ** 2, atol=2e-6)
    np.testing.assert_allclose(p.position(t), X, atol=1e-15)
    np.testing.assert_allclose(TimeSeries(t, X).position(tm), m.position(tm), atol=1e-15)


def test_time_series_duration_of_a_monotone_stroke():
    """A Goring stroke sampled to a record reports the same duration as the law."""
    g = GoringSolitary(first_order(0.06, D, G))
    t = np.linspace(0.0, g.t_end, 2001)
    r1, r2 = g.report(), TimeSeries(t, g.position(t)).report()
    assert r2["duration"] == pytest.approx(r1["duration"], abs=1e-4)
    assert r2["stroke"] == pytest.approx(g.position(g.t_end), rel=1e-9)
    assert r2["peak_velocity"] == pytest.approx(r1["peak_velocity"], rel=1e-4)


@pytest.mark.parametrize("body,match", [
    ("t,X\n0,0\n1,0.1\n1,0.2\n", r"line 4: time t = 1\.0 s is not greater than t = 1\.0 s "
                                  r"on line 3"),
    ("0,0\n# c\n2,0.1\n1.5,0.2\n", r"line 4: time t = 1\.5"),
    ("0,0\n1,0.1,3\n", r"line 2: expected two columns"),
    ("t,X\n0,0\nabc,1\n", r"line 3: expected two numbers"),
    ("0,0\n1,nan\n", r"line 2: values must be finite"),
    ("t,X\n0,0\n", r"at least 2"),
])
def test_csv_errors(tmp_path, body, match):
    f = tmp_path / "bad.csv"
    f.write_text(body)
    with pytest.raises(ValueError, match=match):
        TimeSeries.from_csv(f)


def test_time_series_array_errors(tmp_path):
    with pytest.raises(ValueError, match=r"t\[2\] = 1.0 after t\[1\] = 2.0"):
        TimeSeries([0, 2, 1], [0, 0, 0])
    with pytest.raises(ValueError, match="shapes"):
        TimeSeries([0, 1], [0, 1, 2])
    with pytest.raises(ValueError, match="kind = 'linear'"):
        TimeSeries([0, 1], [0, 1], kind="linear")
    with pytest.raises(ValueError, match="cannot read"):
        TimeSeries.from_csv(tmp_path / "missing.csv")


# --------------------------------------------------------------------------------------------
# make_motion
# --------------------------------------------------------------------------------------------

def test_make_motion_kinds(tmp_path):
    m = make_motion({"kind": "solitary", "height": 0.06, "theory": "first_order"}, D, G, 10.0)
    assert isinstance(m, GoringSolitary) and m.method == "closed_form"
    assert m.wave == first_order(0.06, D, G)
    m = make_motion({"kind": "solitary", "height": 0.06, "theory": "grimshaw"}, D, G, 10.0)
    assert m.method == "ode" and m.wave.theory == "grimshaw_third_order"
    assert m.t_end == 10.0                       # integrated over the whole run
    assert m.velocity(9.0) >= 0.0 and m.position(10.0) == pytest.approx(m.position(9.0),
                                                                         rel=1e-4)
    m = make_motion({"kind": "sinusoid", "amplitude": 0.02, "period": 1.0, "ramp": 2.0},
                    D, G, 10.0)
    assert isinstance(m, Sinusoid) and m.ramp == 2.0
    f = tmp_path / "x.csv"
    f.write_text("0,0\n1,0.01\n2,0.02\n")
    m = make_motion({"kind": "csv", "file": str(f)}, D, G, 10.0)
    assert isinstance(m, TimeSeries) and m.position(1.0) == pytest.approx(0.01)


@pytest.mark.parametrize("spec,match", [
    ({"kind": "flap"}, r"'flap' is unknown; known kinds: csv, irregular, regular, sinusoid, solitary"),
    ({"height": 0.06}, r"None is unknown; known kinds"),
    ({"kind": "solitary"}, r"needs height"),
    ({"kind": "solitary", "height": 0.06, "theory": "cnoidal"}, r"theory 'cnoidal'"),
    ({"kind": "solitary", "height": -0.06}, r"height = -0.06"),
    ({"kind": "solitary", "height": 0.29}, r"H/d = 0\.9667"),
    ({"kind": "sinusoid", "amplitude": 0.02}, r"needs period"),
    ({"kind": "sinusoid", "amplitude": 0.02, "period": 1, "height": 1}, r"does not take height"),
    ({"kind": "csv"}, r"needs file"),
])
def test_make_motion_errors(spec, match):
    with pytest.raises(ValueError, match=match):
        make_motion(spec, D, G, 10.0)


def test_make_motion_argument_errors():
    spec = {"kind": "solitary", "height": 0.06}
    with pytest.raises(ValueError, match="depth = 0"):
        make_motion(spec, 0.0, G, 10.0)
    with pytest.raises(ValueError, match="t_end = -1"):
        make_motion(spec, D, G, -1)
    with pytest.raises(ValueError, match="mapping"):
        make_motion(["solitary"], D, G, 10.0)
