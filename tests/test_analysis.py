"""Diagnostics analysis: standing-wave fits, crests, interpolation, linear theory."""
from __future__ import annotations

import numpy as np
import pytest

from wavetank.diagnostics import (
    crests,
    fit_standing_wave,
    linear_standing_wave,
    standing_wave_period,
    value_at,
)


def _signal(t, w=1.6812, g=0.02, a=0.05, b=-0.02, w2=3.3624, c=0.004, d=0.002, e=0.001):
    return np.exp(-g * t) * (a * np.cos(w * t) + b * np.sin(w * t)) + c * np.cos(w2 * t) \
        + d * np.sin(w2 * t) + e


def test_fit_noiseless_with_harmonic_and_decay():
    w, w2, g = 1.6812, 2.0 * 1.6812 * 1.013, 0.02
    t = np.linspace(0.0, 40.0, 2001)
    eta = _signal(t, w=w, g=g, w2=w2)
    fit = fit_standing_wave(t, eta, omega_guess=w * 1.01, omega2_guess=2 * w)
    assert fit["period"] == pytest.approx(2 * np.pi / w, rel=1e-6)
    assert fit["omega"] == pytest.approx(w, rel=1e-6)
    assert fit["omega2"] == pytest.approx(w2, rel=1e-6)
    assert fit["decay_rate"] == pytest.approx(g, rel=1e-5)
    assert fit["amplitude"] == pytest.approx(np.hypot(0.05, 0.02), rel=1e-6)
    assert fit["amplitude2"] == pytest.approx(np.hypot(0.004, 0.002), rel=1e-5)
    assert fit["offset"] == pytest.approx(0.001, rel=1e-5)
    assert fit["rms_residual"] < 1e-10


def test_fit_noisy_within_half_percent():
    w, w2 = 1.6812, 2.0 * 1.6812
    t = np.linspace(0.0, 40.0, 2001)
    clean = _signal(t, w=w, w2=w2)
    rng = np.random.default_rng(12345)
    eta = clean + 0.01 * np.max(np.abs(clean)) * rng.standard_normal(t.size)
    fit = fit_standing_wave(t, eta, omega_guess=w * 0.99, omega2_guess=w2)
    assert fit["period"] == pytest.approx(2 * np.pi / w, rel=5e-3)
    assert fit["amplitude"] == pytest.approx(np.hypot(0.05, 0.02), rel=5e-2)


def test_fit_without_second_harmonic_and_shifted_time():
    w, g = 2.0, 0.05
    t = np.linspace(3.0, 30.0, 1500)                    # record starting at t0 = 3
    eta = np.exp(-g * t) * (0.1 * np.cos(w * t) + 0.05 * np.sin(w * t))
    fit = fit_standing_wave(t, eta, omega_guess=2.01)
    assert fit["omega"] == pytest.approx(w, rel=1e-8)
    assert fit["decay_rate"] == pytest.approx(g, rel=1e-6)
    assert fit["amplitude"] == pytest.approx(np.hypot(0.1, 0.05), rel=1e-6)   # at t = 0
    assert np.isnan(fit["omega2"]) and np.isnan(fit["amplitude2"])


def test_fit_input_errors():
    t = np.linspace(0, 1, 50)
    with pytest.raises(ValueError, match="omega_guess"):
        fit_standing_wave(t, np.sin(t), omega_guess=-1.0)
    with pytest.raises(ValueError, match="equal-length"):
        fit_standing_wave(t, np.sin(t)[:-1], omega_guess=1.0)
    with pytest.raises(ValueError, match="too few"):
        fit_standing_wave(t[:5], np.sin(t[:5]), omega_guess=1.0)


def test_crests_of_cosine():
    period = 3.737
    w = 2 * np.pi / period
    t = np.arange(0.013, 6 * period, period / 23.0)     # crests fall between samples
    eta = 0.2 * np.cos(w * t)
    tc, ec = crests(t, eta)
    expected = period * np.arange(1, 6)                 # t = 0 and 6T are outside or at the ends
    expected = expected[(expected > t[1]) & (expected < t[-2])]
    assert tc.size == expected.size
    np.testing.assert_allclose(tc, expected, atol=1e-3 * period)
    np.testing.assert_allclose(ec, 0.2, rtol=1e-2)


def test_crests_ignore_end_maxima_and_uneven_spacing():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    y = np.array([5.0, 1.0, 2.0, 1.0, 9.0])             # maxima at both ends are ignored
    tc, ec = crests(t, y)
    np.testing.assert_allclose(tc, [2.0])
    np.testing.assert_allclose(ec, [2.0])
    # parabola through uneven samples of y = 1 - (x - 1.3)^2 is exact
    t = np.array([0.0, 0.7, 1.5, 2.6])
    tc, ec = crests(t, 1.0 - (t - 1.3) ** 2)
    np.testing.assert_allclose(tc, [1.3])
    np.testing.assert_allclose(ec, [1.0])
    assert crests(t[:2], t[:2])[0].size == 0


def test_value_at():
    t = np.array([0.0, 1.0, 3.0])
    y = np.array([0.0, 2.0, -2.0])
    assert value_at(t, y, 0.5) == pytest.approx(1.0)
    assert value_at(t, y, 2.0) == pytest.approx(0.0)
    assert value_at(t, y, 3.0) == pytest.approx(-2.0)
    with pytest.raises(ValueError, match=r"t0 = 3.5.*\[0.0, 3.0\]"):
        value_at(t, y, 3.5)
    with pytest.raises(ValueError, match="t0 = -0.1"):
        value_at(t, y, -0.1)


def test_linear_standing_wave_period_and_shape():
    k, d = 2 * np.pi / 20.0, 5.0
    period = standing_wave_period(k, d)
    assert period == pytest.approx(3.737, abs=1e-3)
    x = np.linspace(0, 20, 5)[:, None]
    t = np.array([0.0, period / 4, period / 2])[None, :]
    eta = linear_standing_wave(x, t, 0.1, k, d)
    assert eta.shape == (5, 3)
    np.testing.assert_allclose(eta[:, 0], 0.1 * np.cos(k * x[:, 0]))
    np.testing.assert_allclose(eta[:, 1], 0.0, atol=1e-15)
    np.testing.assert_allclose(eta[:, 2], -0.1 * np.cos(k * x[:, 0]))
    # deep-water limit: ω² → g k
    assert standing_wave_period(k, 1e3) == pytest.approx(2 * np.pi / np.sqrt(9.81 * k), rel=1e-12)
    with pytest.raises(ValueError, match="positive"):
        standing_wave_period(k, 0.0)


def test_highest_peak_refines_a_sampled_parabola_exactly():
    from wavetank.diagnostics.analysis import highest_peak

    x = np.linspace(0.0, 1.0, 21)
    xc, yc, interior = highest_peak(x, 2.0 - 3.0 * (x - 0.437) ** 2)
    assert interior and xc == pytest.approx(0.437, abs=1e-12) and yc == pytest.approx(2.0)
    assert highest_peak(x, x)[2] is False              # maximum at the last sample


def test_fit_pulse_recovers_a_noisy_solitary_crest_that_the_peak_sample_overestimates():
    """A sech² pulse sampled like a Table 2 gauge (H = 0.06 m, w = 0.42 s, every 0.01 s) with
    the particles' ±1.5% noise: the fit's height is within 1% of H (about 3 σ for three
    parameters from ~75 samples) and its crest time within 0.01 s; the largest sample sits
    above H by about two noise deviations (the bias the fit removes)."""
    from wavetank.diagnostics.analysis import fit_pulse, highest_peak
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 8.0, 0.01)
    H, t0, w = 0.06, 4.123, 0.42
    clean = H / np.cosh((t - t0) / w) ** 2
    eta = clean + rng.normal(scale=0.015 * H, size=t.size)
    f = fit_pulse(t, eta)
    assert f["success"] and 50 < f["samples"] < 90
    assert f["height"] == pytest.approx(H, rel=0.01)
    assert f["x0"] == pytest.approx(t0, abs=0.01)
    assert f["width"] == pytest.approx(w, rel=0.03)
    assert f["rms_residual"] == pytest.approx(0.015 * H, rel=0.2)
    assert highest_peak(t, eta)[1] > 1.02 * H
    # without noise the fit is exact
    g = fit_pulse(t, clean)
    assert g["height"] == pytest.approx(H, rel=1e-6) and g["x0"] == pytest.approx(t0, abs=1e-6)
    # too few samples above half the peak: the three-point peak, flagged
    spike = np.zeros(50)
    spike[20] = 1.0
    assert fit_pulse(np.arange(50.0), spike)["success"] is False


def test_fit_keeps_the_fundamental_on_a_two_period_record():
    # a real gauge record (tests/data): 2.05 linear periods of the reduced standing wave. The
    # unbounded fit handed the fundamental to the second term (ω → 3.59, ω2 → 1.64, T = 1.75 s);
    # each frequency is now held on its side of the guesses' midpoint.
    from pathlib import Path

    d = np.loadtxt(Path(__file__).parent / "data" / "reduced_standing_wave_gauge_mid.csv",
                   delimiter=",")
    k, depth, g = 2 * np.pi / 20.0, 5.0, 9.81
    w = np.sqrt(g * k * np.tanh(k * depth))
    w2 = np.sqrt(2 * k * g * np.tanh(2 * k * depth))
    fit = fit_standing_wave(d[:, 0], d[:, 1], w, w2)
    assert fit["period"] == pytest.approx(2 * np.pi / w, rel=0.03)     # coarse mesh: +0.8%
    assert fit["amplitude"] > 0.4                                       # 0.5 m at t = 0
    assert fit["omega"] < 0.5 * (w + w2) <= fit["omega2"]
