"""Regular and irregular waves (#8): linear wavemaker theory, paddle signals, analysis of gauge
records against synthetic signals with known answers, the damping zone and probes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from wavetank import Simulation, load_case
from wavetank.diagnostics.wave_analysis import (incident_reflected, mean_height, spectral_hs,
                                                spectrum, zero_crossing_heights)
from wavetank.output.timeseries import read_csv_series
from wavetank.waves.linear import (irregular_components, jonswap, period_of,
                                   piston_height_to_stroke, wavenumber)
from wavetank.waves.motion import make_motion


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


def test_spectral_hs_of_a_synthetic_sea():
    f, a, ph = irregular_components(0.08, 1.4, 3.3, 409.6, seed=3)
    t = np.arange(0, 409.6, 0.05)
    eta = np.cos(np.multiply.outer(t, 2 * np.pi * f) + ph) @ a
    fs, S = spectrum(t, eta)
    assert spectral_hs(fs, S) == pytest.approx(0.08, rel=0.02)   # Hann window leakage
    # the peak of the spectrum averaged over 8 segments, within one of its frequency bins
    f8, S8 = spectrum(t, eta, segments=8)
    assert abs(f8[np.argmax(S8)] - 1 / 1.4) <= f8[1] - f8[0]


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


def test_damping_zone_absorbs_a_wave_and_probes_write(tmp_path):
    """A regular wave (kd = 1) runs into a damping zone of 1.5 wavelengths: the split of a
    gauge array in front of it gives a small reflection coefficient. Reduced resolution."""
    case = load_case("cases/regular_intermediate.toml", [
        "domain.length=18.85", "absorption.length=4.7", "gauges.x=[3.14, 9.0, 9.3, 9.75]",
        "gauges.array=[9.0, 9.3, 9.75]", "probes.points=[[9.0, 0.25]]",
        "mesh.nx=150", "mesh.ny=12", "particles.spacing=0.02", "time.dt=0.004", "time.end=25",
        "output.fields_interval=0", "output.particles_interval=0", "output.plots=false",
        "output.progress=false", "checkpoint.interval=0"])
    s = Simulation(case, tmp_path).run()
    assert s["status"] == "completed"
    cols, p = read_csv_series(tmp_path / "probes.csv")
    assert cols[-1] == "force_far_wall_N_per_m" and np.all(np.isfinite(p))
    assert s["reflection_coefficient"] < 0.15
    assert s["generated_height_over_target"] == pytest.approx(1.0, abs=0.15)
