"""Regular and irregular waves (#8): linear wavemaker theory, paddle signals, analysis of gauge
records against synthetic signals with known answers, the damping zone and probes."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wavetank import Simulation, load_case
from wavetank.diagnostics.wave_analysis import (harmonic_heights, incident_reflected,
                                                mean_height, spectral_hs,
                                                spectrum, zero_crossing_heights)
from wavetank.output.timeseries import read_csv_series
from wavetank.waves.linear import (irregular_components, jonswap, period_of,
                                   piston_height_to_stroke, wavenumber)
from wavetank.waves.motion import make_motion

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("kd", [0.05, 0.5, 1.0, 2.5, 6.0])
def test_wavenumber_solves_the_dispersion_relation(kd):
    d = 0.5
    k = kd / d
    w = math.sqrt(9.81 * k * math.tanh(kd))
    assert wavenumber(w, d) == pytest.approx(k, rel=1e-12)
    assert period_of(k, d) == pytest.approx(2 * math.pi / w, rel=1e-14)


def test_biesel_piston_limits():
    # shallow water: H/S → kd; deep water: H/S → 2 (Dean & Dalrymple Fig. 6.4)
    assert piston_height_to_stroke(1e-3) == pytest.approx(1e-3, rel=1e-3)
    assert piston_height_to_stroke(10.0) == pytest.approx(2.0, rel=1e-6)
    assert piston_height_to_stroke(1.0) == pytest.approx(0.98181, rel=1e-4)


def test_regular_paddle_stroke_is_the_target_height_over_biesel():
    m = make_motion({"kind": "regular", "height": 0.04, "period": 1.2, "ramp": 2.0}, 0.5, 9.81, 10)
    r = m.report()
    assert r["stroke"] == pytest.approx(0.04 / piston_height_to_stroke(r["kd"]))
    assert m.position(0.0) == 0.0 and m.velocity(0.0) == 0.0
    t = np.linspace(0, 10, 20001)
    np.testing.assert_allclose(np.gradient(m.position(t), t)[100:-100], m.velocity(t)[100:-100],
                               atol=2e-4)


def test_jonswap_is_normalised_to_hs_and_irregular_signal_reproducible():
    f = np.linspace(0.01, 5, 200001)
    S = jonswap(f, 0.1, 1.5, 3.3)
    assert 4 * math.sqrt(np.trapezoid(S, f)) == pytest.approx(0.1, rel=2e-3)
    assert f[np.argmax(S)] == pytest.approx(1 / 1.5, rel=1e-3)
    a = irregular_components(0.1, 1.5, 3.3, 200.0, seed=7)
    b = irregular_components(0.1, 1.5, 3.3, 200.0, seed=7)
    c = irregular_components(0.1, 1.5, 3.3, 200.0, seed=8)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[2], c[2])
    m = make_motion({"kind": "irregular", "hs": 0.1, "tp": 1.5, "duration": 200.0, "seed": 7,
                     "ramp": 5.0}, 0.5, 9.81, 200.0)
    assert m.position(0.0) == 0.0 and m.report()["components"] == a[0].size


def test_zero_crossing_heights_of_a_sinusoid():
    t = np.linspace(0, 20, 40001)
    _, H = zero_crossing_heights(t, 0.03 * np.sin(2 * np.pi * t / 1.3 + 0.4))
    np.testing.assert_allclose(H, 0.06, rtol=1e-4)
    assert mean_height(t, 0.03 * np.sin(2 * np.pi * t / 1.3), 5, 15) == pytest.approx(0.06, rel=1e-4)


def test_harmonic_heights_separate_a_second_harmonic():
    """A Stokes-like record with a free second harmonic (a₂ = 0.3 a₁, its phase drifting) and
    a set-down: the fit returns 2a₁, 2a₂ and the mean, while the crest-to-trough height is off
    by the second harmonic's share."""
    T, a1, a2 = 1.7, 0.02, 0.006
    t = np.linspace(0, 30, 30001)
    w = 2 * np.pi / T
    eta = -0.001 + a1 * np.cos(w * t + 0.3) + a2 * np.cos(2 * w * t + 1.9)
    h = harmonic_heights(t, eta, T, 5.0, 29.0)
    assert h["first"] == pytest.approx(2 * a1, rel=1e-6)
    assert h["second"] == pytest.approx(2 * a2, rel=1e-5)
    assert h["mean"] == pytest.approx(-0.001, abs=1e-7)
    assert h["periods"] == 14
    assert abs(mean_height(t, eta, 5.0, 29.0) / (2 * a1) - 1) > 0.05
    assert harmonic_heights(t, eta, T, 5.0, 6.0) is None


def test_spectral_hs_of_a_synthetic_sea():
    f, a, ph = irregular_components(0.08, 1.4, 3.3, 409.6, seed=3)
    t = np.arange(0, 409.6, 0.05)
    eta = np.cos(np.multiply.outer(t, 2 * np.pi * f) + ph) @ a
    fs, S = spectrum(t, eta)
    assert spectral_hs(fs, S) == pytest.approx(0.08, rel=0.02)   # Hann window leakage
    # the peak of the spectrum averaged over 8 segments, within one of its frequency bins
    f8, S8 = spectrum(t, eta, segments=8)
    assert abs(f8[np.argmax(S8)] - 1 / 1.4) <= f8[1] - f8[0]
    # one repeat period, untapered: every component on its own bin, Hs exact
    f1, S1 = spectrum(t, eta, taper=False)
    assert spectral_hs(f1, S1) == pytest.approx(4 * np.sqrt(0.5 * np.sum(a * a)), rel=1e-9)
    # a window that is not one period reads the sea's groups (here 0.887 of it)
    half = t < 0.37 * 409.6
    assert abs(spectral_hs(*spectrum(t[half], eta[half], taper=False)) / spectral_hs(f1, S1)
               - 1) > 0.01


@pytest.mark.parametrize("Kr", [0.0, 0.3, 0.8])
def test_incident_reflected_split_recovers_a_known_reflection(Kr):
    d, T = 0.5, 1.5
    k = wavenumber(2 * np.pi / T, d)
    t = np.arange(0, 60.0, 0.02)
    w = 2 * np.pi / T
    xs = np.array([5.0, 5.3, 5.75])
    eta = np.array([0.02 * np.cos(w * t - k * x) + Kr * 0.02 * np.cos(w * t + k * x + 0.7)
                    for x in xs])
    r = incident_reflected(t, eta, xs, d)
    assert r["reflection_coefficient"] == pytest.approx(Kr, abs=1e-3)
    assert r["hs_incident"] == pytest.approx(0.04 * math.sqrt(2) * 2 / 2, rel=0.05)
    assert r["misfit_over_incident"] < 1e-3                   # two waves explain it all


def test_split_misfit_measures_what_is_neither_wave():
    """Add to each of three gauges a 5% oscillation at the wave's frequency with a phase of
    its own (not a wave: no k fits it): the split's misfit reads it (0.02–0.05), and the
    'reflected' wave it also makes is of the same order, so a K_r under the misfit is not
    a resolved reflection."""
    d, T = 0.5, 1.5
    k = wavenumber(2 * np.pi / T, d)
    t = np.arange(0, 60.0, 0.02)
    w = 2 * np.pi / T
    xs = np.array([5.0, 5.3, 5.75])
    phases = [0.0, 2.1, 4.4]
    eta = np.array([0.02 * np.cos(w * t - k * x) + 0.001 * np.cos(w * t + p)
                    for x, p in zip(xs, phases)])
    r = incident_reflected(t, eta, xs, d)
    assert 0.02 < r["misfit_over_incident"] < 0.05
    assert 0.01 < r["reflection_coefficient"] < 0.1


@pytest.mark.parametrize("k_ratio", [1.0, 1.03])
def test_first_harmonic_split_is_exact_for_a_regular_wave_and_finds_its_wavenumber(k_ratio):
    """η = a cos(ωt − kx) + K a cos(ωt + kx + φ) + a bound second harmonic + a set-down, with
    k = k_ratio × linear theory's (a wave the model makes 3% slow): at the wave's frequency
    the split returns K and 2a to round-off when it knows k; with three gauges it finds
    k_ratio, and with linear theory's k the 3% slow wave reads as reflection."""
    from wavetank.diagnostics.wave_analysis import incident_reflected_harmonic

    d, T, a, K, phi = 0.5, 0.9032, 0.015, 0.04, 0.7
    w = 2 * np.pi / T
    k = k_ratio * wavenumber(w, d)
    xs = np.array([1.0, 1.1, 1.25]) * 2 * np.pi / k
    t = np.arange(0.0, 19 * T + 1e-9, 0.005)
    eta = np.array([a * np.cos(w * t - k * x) + K * a * np.cos(w * t + k * x + phi)
                    + 0.1 * a * np.cos(2 * (w * t - k * x)) - 1e-4 for x in xs])
    r = incident_reflected_harmonic(t, eta, xs, T, d)
    assert r["wavenumber_over_linear"] == pytest.approx(k_ratio, abs=1e-4)
    assert r["reflection_coefficient_fitted_k"] == pytest.approx(K, abs=1e-4)
    assert r["incident_height_fitted_k"] == pytest.approx(2 * a, rel=1e-4)
    if k_ratio == 1.0:
        assert r["reflection_coefficient"] == pytest.approx(K, abs=1e-9)
        assert r["incident_height"] == pytest.approx(2 * a, rel=1e-9)
    else:
        assert abs(r["reflection_coefficient"] - K) > 0.005


def test_first_harmonic_split_is_not_fooled_by_a_slow_modulation():
    """An incident train only, its height swinging ±35% over 20 s and the swing travelling
    at 0.3 c_g (not a linear group; the kind regular_deep's far gauges show): over a window
    of 19 periods the band split (0.5–1.5 f) reads K_r 0.027, all of it the modulation's side
    bands, the split at the wave's frequency 0.009 (measured)."""
    from wavetank.diagnostics.wave_analysis import incident_reflected_harmonic
    from wavetank.waves.linear import group_velocity

    d, T, a = 0.5, 0.9032, 0.015
    w = 2 * np.pi / T
    k = wavenumber(w, d)
    xs = np.array([1.0, 1.1, 1.25]) * 2 * np.pi / k
    t = np.arange(0.0, 19 * T, 0.01)
    cm = 0.3 * group_velocity(k, d)
    eta = np.array([a * (1 + 0.35 * np.cos(2 * np.pi / 20.0 * (t - x / cm)))
                    * np.cos(w * t - k * x) for x in xs])
    band = incident_reflected(t, eta, xs, d, 9.81, 0.5 / T, 1.5 / T)["reflection_coefficient"]
    harmonic = incident_reflected_harmonic(t, eta, xs, T, d)["reflection_coefficient"]
    assert band > 0.02
    assert harmonic < 0.012
    assert harmonic < 0.4 * band


def test_probes_read_the_hydrostatic_pressure_and_the_wall_force(tmp_path):
    """A tank at rest (interface on a mesh line): p(y) = ρ_w g (d − y) + ρ_a g (h_top − d)
    relative to the reference node at the top, and ∫ p dy on the far wall is the same
    hydrostatic profile integrated (the P1 pressure is exact for it)."""
    # the paper's transfer keeps a tank at rest exactly at rest (the default adjoint one stirs
    # it a little: test_physics.py)
    case = load_case(None, ["transfer.scheme=pic_flip", "particles.shift_time=0",
                            "solver.projection_weighting=volume",
                            "initial.surface=flat", "initial.amplitude=0", "time.end=0.05",
                            "mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1",
                            "probes.points=[[10.0, 2.0], [7.0, 8.0]]", "probes.wall_force=true",
                            "output.interval=0.01"] + NO_FILES)
    Simulation(case, tmp_path).run()
    cols, p = read_csv_series(tmp_path / "probes.csv")
    g, rw, ra, d, H = 9.81, 1000.0, 1.0, 5.0, 10.0
    row = p[-1]
    assert row[cols.index("p_x10_y2")] == pytest.approx(rw * g * (d - 2.0) + ra * g * (H - d),
                                                        rel=2e-3)
    assert row[cols.index("p_x7_y8")] == pytest.approx(ra * g * (H - 8.0), rel=0.05)
    F = 0.5 * rw * g * d ** 2 + ra * g * (H - d) * d + 0.5 * ra * g * (H - d) ** 2
    assert row[cols.index("force_far_wall_N_per_m")] == pytest.approx(F, rel=2e-3)


def test_damping_zone_reflection_model():
    """The long-wave model behind absorption.strength's default: with no damping the wall
    reflects everything (|R| = 1 whatever the length); the default 2.5 ω over 1.5 wavelengths
    reflects 0.1%, σ_max = ω 5%, and the old rule 10 √(g d)/length at kd = 0.5 (σ_max/ω = 1.1)
    3.7%; a zone too strong for its length reflects again (1 λ: 4 ω is worse than 2.5 ω)."""
    from wavetank.waves.linear import damping_zone_reflection as R
    assert R(0.0, 1.5) == pytest.approx(1.0, abs=1e-8)
    assert R(0.0, 0.37) == pytest.approx(1.0, abs=1e-8)
    assert R(2.5, 1.5) < 0.002
    assert R(1.0, 1.5) > 0.04
    assert R(2.5, 1.0) < R(4.0, 1.0) < R(1.0, 1.0)
    assert R(2.5, 2.0) < 0.003


def test_default_damping_strength_follows_the_wavemaker():
    from wavetank.build import default_damping_strength
    reg = load_case(ROOT / "cases" / "regular_intermediate.toml", [])
    assert default_damping_strength(reg) == pytest.approx(2.5 * 2 * math.pi / reg.wavemaker.period)
    irr = load_case(ROOT / "cases" / "irregular_jonswap.toml", [])
    assert default_damping_strength(irr) == pytest.approx(2.5 * 2 * math.pi / irr.wavemaker.tp)
    still = load_case(None, ["absorption.length=5"])
    assert default_damping_strength(still) == pytest.approx(10 * math.sqrt(9.81 * still.initial.depth) / 5)


def test_damping_zone_takes_energy_out_of_the_wave(tmp_path):
    """The built-in standing wave (coarsened) with a 5 m damping zone at the far wall loses
    much of its energy within about one period; without it, it keeps most of it. Measured
    after 4 s with the defaults (adjoint XPIC, shifting): 0.84 of E0 without the zone, 0.52
    with it. (With the paper's transfer and no shifting it read 0.88 and 0.35, but without
    shifting the particles' crowding counts as lost potential energy: 1.13 and 0.56 with it.)"""
    left = {}
    for length in (0.0, 5.0):
        case = load_case(None, ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1",
                                "time.end=4", f"absorption.length={length}"] + NO_FILES)
        Simulation(case, tmp_path / f"L{length}").run()
        cols, e = read_csv_series(tmp_path / f"L{length}" / "energy.csv")
        left[length] = e[-1, cols.index("total")]
    assert left[0.0] > 0.8
    assert left[5.0] < 0.7 * left[0.0]


NO_FILES = ["output.fields_interval=0", "output.particles_interval=0", "output.plots=false",
            "output.progress=false", "checkpoint.interval=0"]


def _two_array_case(end: float):
    """regular_intermediate (kd = 1, T = 1.6254 s) with an array near the paddle and one near
    the far end; nothing is run."""
    lam = 3.1415
    near = [lam, 1.1 * lam, 1.25 * lam]
    far = [10 * lam, 10.1 * lam, 10.25 * lam]
    return load_case(ROOT / "cases" / "regular_intermediate.toml", [
        f"gauges.x={near + [5 * lam] + far}", f"gauges.array={far}",
        f"gauges.near_array={near}", f"time.end={end}"]), near, far


def test_wave_train_figures_split_the_reflected_wave_at_both_arrays():
    """Synthetic records of a train that decays along the flume, η = a e^{−μx} cos(ωt − kx),
    plus a reflected wave b cos(ωt + kx + φ) of constant amplitude: the near and far arrays
    return the incident height and K_r at each, their ratio is the decay e^{−μ Δx}, and each
    gauge's settled height is the two waves' sum 2 (a² + b² + 2ab cos(2kx + φ))^½ (what a
    gauge reads where a reflected wave is present). The settled window is whole periods from
    ramp + x_far / c_g + SETTLE_PERIODS T. The records are steady from t = 0, so the two
    windows read the same waves."""
    from wavetank.diagnostics.wave_trains import SETTLE_PERIODS, wave_train_figures
    from wavetank.waves.linear import group_velocity

    case, near, far = _two_array_case(80.0)
    d, T = 0.5, case.wavemaker.period
    w = 2 * math.pi / T
    k = wavenumber(w, d)
    a0, mu, b, phi = 0.025, 0.004, 0.002, 0.9
    xs = np.array(case.gauges.x)
    t = np.arange(0.0, 80.0 + 1e-9, 0.01)
    a = a0 * np.exp(-mu * xs)
    eta = (a[None, :] * np.cos(w * t[:, None] - k * xs[None, :])
           + b * np.cos(w * t[:, None] + k * xs[None, :] + phi))
    r = wave_train_figures(case, t, eta, xs)
    cg = group_velocity(k, d)
    t_s, t_e = r["settled_window"]
    assert t_s >= case.wavemaker.ramp + max(xs) / cg + SETTLE_PERIODS * T - 1e-9
    assert ((t_e - t_s) / T) % 1 == pytest.approx(0, abs=1e-6)
    a_near, a_far = a0 * np.exp(-mu * np.mean(near)), a0 * np.exp(-mu * np.mean(far))
    assert r["incident_height_near_array"] == pytest.approx(2 * a_near, rel=2e-3)
    assert r["incident_height_at_array"] == pytest.approx(2 * a_far, rel=2e-3)
    assert r["incident_far_over_near"] == pytest.approx(
        np.exp(-mu * (np.mean(far) - np.mean(near))), rel=3e-3)
    assert r["reflection_coefficient"] == pytest.approx(b / a_far, rel=0.03)
    assert r["reflection_coefficient_near_array"] == pytest.approx(b / a_near, rel=0.03)
    for x, ax in zip(xs, a):
        sum_height = 2 * math.sqrt(ax ** 2 + b ** 2 + 2 * ax * b * math.cos(2 * k * x + phi))
        assert r["first_harmonic_height_at_gauges_settled"][f"x{x:g}"] * 0.05 == \
            pytest.approx(sum_height, rel=2e-3)
    # the split at the wave's own frequency reads the same steady waves
    assert r["incident_first_harmonic_height_at_array"] == pytest.approx(2 * a_far, rel=2e-3)
    assert r["incident_first_harmonic_far_over_near"] == pytest.approx(
        np.exp(-mu * (np.mean(far) - np.mean(near))), rel=3e-3)
    assert r["reflection_coefficient_first_harmonic_at_array"] == pytest.approx(b / a_far,
                                                                                rel=0.03)
    assert r["wavenumber_over_linear_near_array"] == pytest.approx(1.0, abs=2e-3)
    # the far array's window is the settled one, and the near array's the same
    assert r["array_window"] == r["array_window_near_array"]
    assert r["array_window"][0] == pytest.approx(t_s, abs=0.011)


def test_wave_train_figures_need_a_settled_window():
    """A run that ends before the front has settled at the far gauges has no settled figures
    (and the arrays fall back to the window after ramp + x / c_g + 2T)."""
    from wavetank.diagnostics.wave_trains import wave_train_figures

    case, near, far = _two_array_case(30.0)
    xs = np.array(case.gauges.x)
    t = np.arange(0.0, 30.0, 0.01)
    eta = 0.02 * np.cos(2 * math.pi / case.wavemaker.period * t[:, None] - 2.0 * xs[None, :])
    r = wave_train_figures(case, t, eta, xs)
    assert "settled_window" not in r and "height_far_over_near_settled" not in r
    from wavetank.waves.linear import group_velocity
    cg = group_velocity(wavenumber(2 * math.pi / case.wavemaker.period, 0.5), 0.5)
    assert r["array_window"][0] >= case.wavemaker.ramp + max(far) / cg + \
        2 * case.wavemaker.period - 0.01
    # one period sampled at 0.01 s (not a whole number of samples): leakage of under 1%
    assert r["reflection_coefficient"] == pytest.approx(0.0, abs=0.01)
    assert r["incident_far_over_near"] == pytest.approx(1.0, abs=0.01)


def test_near_array_must_be_gauges_and_come_with_a_far_array():
    from wavetank.case import CaseError

    with pytest.raises(CaseError, match="not in gauges.x"):
        load_case(ROOT / "cases" / "regular_intermediate.toml",
                  ["gauges.near_array=[3.0, 3.3]"])
    with pytest.raises(CaseError, match="set gauges.array too"):
        load_case(ROOT / "cases" / "regular_intermediate.toml",
                  ["gauges.array=[]", "gauges.near_array=[3.1416, 6.28]"])
    with pytest.raises(CaseError, match="at least two"):
        load_case(ROOT / "cases" / "regular_intermediate.toml", ["gauges.near_array=[3.1416]"])


def test_linear_far_field_is_the_transfer_function_behind_the_front_and_rest_before_it():
    """A piston's ramped sinusoid (kd = 2.5, 3 s ramp): far behind the front the linear record
    is (H/2) cos(ωt − kx) with H = (H/S) S (Biesel), to 1e-3 H; before the fastest waves
    (√(g d)) could arrive it is at rest; the front itself travels at the group velocity
    (the record reaches half the height about ramp/2 + x / c_g after the start)."""
    from wavetank.waves.linear import group_velocity, linear_far_field

    d, T, H, ramp = 0.5, 0.9032, 0.03, 3.0
    m = make_motion({"kind": "regular", "height": H, "period": T, "ramp": ramp}, d, 9.81, 60.0)
    xs = [1.257, 12.5]
    t, eta = linear_far_field(m.position, xs, 60.0, d, dt=0.005)
    w = 2 * math.pi / T
    k = wavenumber(w, d)
    cg = group_velocity(k, d)
    for x, e in zip(xs, eta):
        late = t > ramp + x / cg + 15.0
        np.testing.assert_allclose(e[late], 0.5 * H * np.cos(w * t[late] - k * x),
                                   atol=1e-3 * H)
        early = t < x / math.sqrt(9.81 * d) - 0.5
        assert np.max(np.abs(e[early]), initial=0.0) < 1e-3 * H
        env = np.array([np.max(np.abs(e[(t >= s) & (t < s + T)])) for s in t[::40]])
        t_half = t[::40][np.argmax(env > 0.25 * H)]
        assert t_half == pytest.approx(0.5 * ramp + x / cg, abs=T)


def test_nls_envelope_uniform_train_takes_the_stokes_phase_and_keeps_its_amplitude():
    """A uniform train (no ramp: A = a everywhere in τ) keeps |A| = a and turns its phase by
    −k₀³ a² x (Stokes' shortening at fixed ω); ∫|A|² dτ of a ramped one is conserved."""
    from wavetank.waves.envelope import envelope_coefficients, nls_envelope

    T, d, a = 0.9032, 0.5, 0.015
    tau = np.arange(0.0, 40.0, 0.02)
    A, _ = nls_envelope(np.full(tau.size, a), tau, [5.0, 12.0], T, d)
    k0 = envelope_coefficients(T, d)["k0"]
    for x, row in zip([5.0, 12.0], A):
        np.testing.assert_allclose(np.abs(row), a, rtol=1e-9)
        np.testing.assert_allclose(np.angle(row), -k0 ** 3 * a * a * x, atol=1e-9)
    ramp = a * np.clip(np.minimum(tau - 5.0, 35.0 - tau) / 3.0, 0.0, 1.0)
    A, _ = nls_envelope(ramp, tau, [3.0, 13.0], T, d)
    e0 = np.sum(ramp ** 2)
    for row in A:
        assert np.sum(np.abs(row) ** 2) == pytest.approx(e0, rel=1e-9)


def test_nls_envelope_without_nonlinearity_is_linear_theory():
    """ν = 0: the envelope of a ramped piston train is linear theory's (``linear_far_field``,
    sampled as the largest |η| over each period) at 12.5 m (kd = 2.5): within 0.5% of H behind
    the front (from 25 s), and within 2% of H through the front, where the envelope equation's
    quadratic dispersion (narrow band) and the per-period sampling differ."""
    from wavetank.waves.envelope import nls_envelope
    from wavetank.waves.linear import linear_far_field

    T, d, H, ramp = 0.9032, 0.5, 0.03, 3.0
    m = make_motion({"kind": "regular", "height": H, "period": T, "ramp": ramp}, d, 9.81, 40.0)
    t, eta = linear_far_field(m.position, [12.5], 40.0, d, dt=0.01)
    tau = np.arange(-20.0, 100.0, 0.01)
    r = np.clip(np.minimum(tau, 60.0 - tau) / ramp, 0.0, 1.0)     # up at 0, down by 60 s
    a = 0.5 * H * 0.5 * (1 - np.cos(np.pi * r))
    A, tl = nls_envelope(a, tau, [12.5], T, d, nonlinear=False)
    # the linear record's envelope: the largest |η| over each period
    starts = np.arange(17.0, 38.0, T)
    env_lin = np.array([np.max(np.abs(eta[0][(t >= s) & (t < s + T)])) for s in starts])
    env_nls = np.interp(starts + 0.5 * T, tl[0], np.abs(A[0]))
    late = starts > 25.0
    np.testing.assert_allclose(env_nls[late], env_lin[late], atol=0.005 * H)
    np.testing.assert_allclose(env_nls, env_lin, atol=0.02 * H)


def test_irregular_split_over_one_repeat_period_reads_no_reflection_from_linear_theory():
    """irregular_jonswap's paddle through an ideal linear flume (incident waves only): where
    the record holds one repeat period of the paddle signal (60 s) after the peak's groups
    reach the array, the split takes exactly that period and reads K_r 0.0003 with the case's
    eight gauges (0.0005 with three; the components slower than the band's top reach the
    array by 40 s); a 70 s record cannot hold one and the split over 18.8–70 s reads 0.028
    (three gauges over 19.6–70 s: 0.055), from the bins' leakage alone."""
    from wavetank.diagnostics.wave_trains import linear_theory_figures

    xs = [3.08, *load_case(ROOT / "cases" / "irregular_jonswap.toml", []).gauges.array]
    long = linear_theory_figures(load_case(ROOT / "cases" / "irregular_jonswap.toml",
                                           ["time.end=100"]), xs)
    assert long["array_window_is_repeat_period"]
    assert long["array_window"][0] == pytest.approx(40.0, abs=0.03)
    assert long["reflection_coefficient"] < 0.002
    assert long["reflection_coefficient_peak_band"] < 0.001
    short = linear_theory_figures(load_case(ROOT / "cases" / "irregular_jonswap.toml",
                                            ["time.end=70"]), xs)
    assert not short["array_window_is_repeat_period"]
    assert short["reflection_coefficient"] > 0.02


def _jonswap_bins(fp, duration, d, rng):
    """Frequencies (the harmonics of 1/``duration`` above 0.3 Hz), amplitudes of a JONSWAP-like
    spectrum (γ = 3.3, Hs 0.04 m), wavenumbers in depth ``d`` and the incident and reflected
    phases, the first draws of ``rng``."""
    f = np.arange(1, int(2.0 * duration)) / duration
    f = f[f > 0.3]
    S = np.exp(-1.25 * (fp / f) ** 4) / f ** 5 * 3.3 ** np.exp(-(f - fp) ** 2
                                                             / (2 * 0.08 ** 2 * fp ** 2))
    a = np.sqrt(S)
    a *= 0.01 / np.sqrt(0.5 * np.sum(a * a))
    k = np.array([wavenumber(2 * np.pi * fj, d) for fj in f])
    ph_i, ph_r = rng.uniform(0, 2 * np.pi, (2, f.size))
    return f, a, k, ph_i, ph_r


def _sea_at_gauges(xs, Kr, noise, seed, d=0.5, fp=0.625, duration=60.0, dt=0.02):
    """A JONSWAP-like sea (Hs 0.04 m) on the bins of one ``duration`` period, a reflected
    copy Kr times as high with phases of its own, and white noise of rms ``noise`` at each
    gauge, independent between gauges."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, dt)
    f, a, k, ph_i, ph_r = _jonswap_bins(fp, duration, d, rng)
    w = 2 * np.pi * f
    eta = np.array([
        np.sum(a[:, None] * np.cos(w[:, None] * t - (k * x - ph_i)[:, None]), axis=0)
        + Kr * np.sum(a[:, None] * np.cos(w[:, None] * t + (k * x + ph_r)[:, None]), axis=0)
        + noise * rng.standard_normal(t.size) for x in xs])
    return t, eta, fp


@pytest.mark.parametrize("n_gauges", [3, 8])
def test_noise_floor_and_corrected_reflection_of_a_noisy_array(n_gauges):
    """Noise at each gauge (rms 4 mm beside Hs 40 mm) reads as reflection: with K_r = 0.03
    the split reads 0.059 with three gauges (0.044 with eight). The residual estimates the
    noise's share (``reflection_noise_floor``), and taking it out recovers 0.03: over twelve
    seeds 0.028 ± 0.008 (three gauges) and 0.030 ± 0.0035 (eight). Without noise both are
    exact."""
    xs = np.array([15.0, 15.4, 16.0] if n_gauges == 3 else
                  [14.0, 14.3, 14.65, 15.0, 15.4, 16.0, 16.5, 17.1])
    t, eta, fp = _sea_at_gauges(xs, 0.03, 0.0, seed=3)
    r = incident_reflected(t, eta, xs, 0.5, 9.81, 0.5 * fp, 1.5 * fp)
    assert r["reflection_coefficient"] == pytest.approx(0.03, abs=1e-6)
    assert r["reflection_noise_floor"] < 1e-6
    assert r["reflection_coefficient_noise_corrected"] == pytest.approx(0.03, abs=1e-6)
    t, eta, fp = _sea_at_gauges(xs, 0.03, 0.004, seed=3)
    r = incident_reflected(t, eta, xs, 0.5, 9.81, 0.5 * fp, 1.5 * fp)
    assert r["reflection_coefficient"] > 0.035                 # the noise reads as reflection
    assert r["reflection_noise_floor"] > 0.02
    tol = 0.02 if n_gauges == 3 else 0.009                    # 2.5 × the seeds' spread
    assert r["reflection_coefficient_noise_corrected"] == pytest.approx(0.03, abs=tol)


def test_noise_floor_says_when_a_reflection_is_not_resolved():
    """No reflection, noise only: the split's K_r (0.044) is the noise floor's (within 15%),
    and the corrected K_r is well under it."""
    xs = np.array([15.0, 15.4, 16.0])
    t, eta, fp = _sea_at_gauges(xs, 0.0, 0.004, seed=5)
    r = incident_reflected(t, eta, xs, 0.5, 9.81, 0.5 * fp, 1.5 * fp)
    assert r["reflection_coefficient"] == pytest.approx(r["reflection_noise_floor"], rel=0.15)
    assert r["reflection_coefficient_noise_corrected"] < 0.5 * r["reflection_coefficient"]


def _bound_waves_at_gauges(xs, t, fp, d=0.5, duration=60.0, spread=0, scale=0.5, seed=7):
    """Incident waves locked to the sea of :func:`_sea_at_gauges` (same seed, no noise): at
    each sum f_i + f_j ≥ 1.5 f_p of bins at most ``spread`` apart, a wave of ``scale``
    a_i a_j / a_p travelling with k_i + k_j, in phase with the pair. A stand-in for
    second-order bound waves, made large enough (half the peak's amplitude at 2 f_p) to
    matter."""
    f, a, k, ph_i, _ = _jonswap_bins(fp, duration, d, np.random.default_rng(seed))
    w = 2 * np.pi * f
    eta = np.zeros((len(xs), t.size))
    for i in range(f.size):
        for j in range(i, min(i + spread + 1, f.size)):
            if f[i] + f[j] < 1.5 * fp - 1e-9:
                continue
            b = scale * a[i] * a[j] / a.max()
            for g, x in enumerate(xs):
                eta[g] += b * np.cos((w[i] + w[j]) * t - (k[i] + k[j]) * x + ph_i[i] + ph_i[j])
    return eta


@pytest.mark.parametrize("spread", [0, 3])
def test_split_fits_the_bound_harmonics_that_read_as_reflected(spread):
    """A sea with K_r = 0.03 and incident bound waves above it (each component's own second
    harmonic, ``spread`` 0, and also the sums of bins up to 3 apart, 0.05 Hz): over 0.5–3 f_p
    the two-wave split reads the bound waves partly as reflected. Fitting an incident bound
    wave with 2 k(f/2) from 1.5 f_p up recovers K_r exactly for the own harmonics and to
    within 0.001 for the sums (it reads 0.02999: their k_i + k_j differ from 2 k(f/2) by
    under 1%)."""
    xs = np.array([14.0, 14.3, 14.65, 15.0, 15.4, 16.0, 16.5, 17.1])
    t, eta, fp = _sea_at_gauges(xs, 0.03, 0.0, seed=7)
    eta = eta + _bound_waves_at_gauges(xs, t, fp, spread=spread)
    plain = incident_reflected(t, eta, xs, 0.5, 9.81, 0.5 * fp, 3.0 * fp)
    fitted = incident_reflected(t, eta, xs, 0.5, 9.81, 0.5 * fp, 3.0 * fp,
                                bound_from=1.5 * fp)
    assert plain["reflection_coefficient"] > 0.045
    assert plain["misfit_over_incident"] > 0.05
    tol = 1e-6 if spread == 0 else 0.001
    assert fitted["reflection_coefficient"] == pytest.approx(0.03, abs=tol)
    assert fitted["hs_bound"] > 0.1 * fitted["hs_incident"]
    if spread == 0:
        assert fitted["misfit_over_incident"] < 1e-6
        assert fitted["reflection_noise_floor"] < 1e-6
    # below bound_from, and with fewer than four gauges, it is the plain split
    r3 = incident_reflected(t, eta[:3], xs[:3], 0.5, 9.81, 0.5 * fp, 3.0 * fp,
                            bound_from=1.5 * fp)
    assert r3["reflection_coefficient"] == incident_reflected(
        t, eta[:3], xs[:3], 0.5, 9.81, 0.5 * fp, 3.0 * fp)["reflection_coefficient"]
