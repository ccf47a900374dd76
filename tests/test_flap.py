"""The flap wavemaker (transfer function, moving mesh, wall conditions) and the piston's
second-order (Madsen 1971) correction."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from wavetank import build_model, load_case
from wavetank.case import CaseError
from wavetank.mesh import rectangle_mesh
from wavetank.mesh.moving import PaddleMeshMotion
from wavetank.transfer.vertex_values import VertexAverager
from wavetank.waves.linear import (flap_height_to_stroke, piston_height_to_stroke,
                                   piston_second_order_stroke)
from wavetank.waves.motion import make_motion

REGULAR = "cases/regular_intermediate.toml"
SMALL = ["domain.length=6.0", "domain.height=0.8", "mesh.nx=60", "mesh.ny=8",
         "particles.spacing=0.025", "absorption.length=1.5", "gauges.x=[1.0]", "gauges.array=[]",
         "gauges.near_array=[]", "probes.points=[]", "output.progress=false"]


def _profile_transfer(kd: float, f) -> float:
    """H/S by projecting the paddle's displacement profile f(z) (z from −d = −1 to 0) on the
    progressive mode cosh k(d + z), by quadrature: the obvious twin of the closed forms."""
    I = quad(lambda z: f(z) * math.cosh(kd * (1.0 + z)), -1.0, 0.0, limit=200,
             points=[-0.999999])[0]
    return 4.0 * kd * math.sinh(kd) * I / (math.sinh(2 * kd) + 2 * kd)


@pytest.mark.parametrize("kd", [0.1, 0.5, 1.0, 2.5, 3.0])
@pytest.mark.parametrize("hinge_fraction", [1.0, 0.7, 0.3])
def test_flap_transfer_function_matches_the_projected_profile(kd, hinge_fraction):
    hf = hinge_fraction
    f = lambda z: max(0.0, (z + hf) / hf)                       # noqa: E731
    assert flap_height_to_stroke(kd, hf) == pytest.approx(_profile_transfer(kd, f), rel=1e-9)
    # and the piston's (f = 1) closed form is the same projection
    assert piston_height_to_stroke(kd) == pytest.approx(_profile_transfer(kd, lambda z: 1.0),
                                                        rel=1e-9)


def test_flap_transfer_function_limits():
    # shallow water, hinge on the bed: the flap displaces half a piston's volume, H/S → kd/2
    assert flap_height_to_stroke(1e-3) == pytest.approx(0.5e-3, rel=1e-3)
    # deep water: only the top moves, flap and piston both → 2
    assert flap_height_to_stroke(12.0) == pytest.approx(2.0, rel=0.1)
    assert flap_height_to_stroke(30.0) == pytest.approx(2.0, rel=0.04)
    with pytest.raises(ValueError, match="hinge"):
        flap_height_to_stroke(1.0, 1.5)


def test_second_order_correction_scales_with_h_squared_and_its_shallow_limit():
    a = piston_second_order_stroke(0.02, 1.0, 0.5)
    assert piston_second_order_stroke(0.04, 1.0, 0.5) == pytest.approx(4 * a, rel=1e-12)
    # kd → 0: 3 cosh/sinh³ − 2/m1 → 3/(kd)³ (m1 → kd): X2 → 3 H² / (32 d (kd)³)
    kd = 0.02
    assert piston_second_order_stroke(0.01, kd, 1.0) == pytest.approx(
        3 * 0.01 ** 2 / (32 * kd ** 3), rel=1e-3)


def test_second_order_motion_is_consistent_and_refused_for_a_flap():
    spec = {"kind": "regular", "height": 0.05, "period": 1.6254, "ramp": 3.0,
            "second_order": True}
    m1 = make_motion({**spec, "second_order": False}, 0.5, 9.81, 20.0)
    m2 = make_motion(spec, 0.5, 9.81, 20.0)
    t = np.linspace(0.0, 20.0, 40001)
    X1, X2 = m1.position(t), m2.position(t)
    w = 2 * math.pi / 1.6254
    A2 = m2.report()["second_order_amplitude"]
    assert A2 > 0
    late = t > 3.0
    np.testing.assert_allclose((X2 - X1)[late], A2 * np.sin(2 * w * t[late]), atol=1e-15)
    np.testing.assert_allclose(np.gradient(X2, t)[100:-100], m2.velocity(t)[100:-100],
                               atol=1e-4)
    assert m2.position(0.0) == 0.0 and m2.velocity(0.0) == 0.0
    with pytest.raises(ValueError, match="piston only"):
        make_motion({**spec, "paddle": "flap"}, 0.5, 9.81, 20.0)


def test_flap_stretch_keeps_the_wall_straight_through_the_hinge():
    m = rectangle_mesh(4.0, 0.8, 40, 16)
    s = PaddleMeshMotion(m, hinge_y=0.2, still_level=0.5)
    assert not s.uniform and s.rotates
    s.move_to(0.06)
    left = m.boundary_nodes("left")
    y = m.nodes[left, 1]
    x = m.nodes[left, 0]
    np.testing.assert_allclose(x, 0.06 * np.maximum(0.0, (y - 0.2) / 0.3), atol=1e-15)
    assert np.allclose(m.nodes[m.boundary_nodes("right"), 0], 4.0)
    assert np.all(m.areas > 0)
    # the water in front of the flap lost the wedge it swept: ½ X (y_s − y_h) up to y_s
    v = s.wall_velocity(0.3)
    np.testing.assert_allclose(v[left, 0], 0.3 * np.maximum(0.0, (y - 0.2) / 0.3))


def test_flap_wall_normals_refresh_like_a_rebuild_and_vertices_take_the_flap_velocity():
    m = rectangle_mesh(4.0, 0.8, 40, 16)
    s = PaddleMeshMotion(m, hinge_y=0.0, still_level=0.5)
    is_open = np.array([name == "top" for name in m.boundary_names])
    avg = VertexAverager(m, is_open)
    s.move_to(0.08)
    avg.refresh_geometry(constraints=False)
    avg.refresh_wall_normals(m.tag("left"))
    fresh = VertexAverager(m, is_open)
    for a in ("one_nodes", "two_nodes"):
        np.testing.assert_array_equal(getattr(avg, a), getattr(fresh, a))
    np.testing.assert_allclose(avg.one_normal, fresh.one_normal, atol=1e-12)
    np.testing.assert_allclose(avg.two_normal, fresh.two_normal, atol=1e-12)
    U = 0.2
    avg.node_wall = (m.tag("left"), s.wall_velocity(U))
    rng = np.random.default_rng(3)
    vu = avg(rng.normal(size=(m.n_cells, 2)), np.zeros((len(m.boundary_names), 2)))
    left = m.boundary_nodes("left")
    theta = math.atan(0.08 / 0.5)
    n = np.array([-math.cos(theta), math.sin(theta)])      # outward normal of the flap
    top = left[m.nodes[left, 1] < 0.8 - 1e-9]               # the top corner is open
    ok = top[m.nodes[top, 1] > 1e-9]                        # the bed corner has two walls
    np.testing.assert_allclose(vu[ok] @ n, (s.wall_velocity(U)[ok] @ n), atol=1e-12)
    # walls at rest (the shift) ignore the flap's motion
    vr = avg(rng.normal(size=(m.n_cells, 2)), np.zeros((len(m.boundary_names), 2)),
             moving_wall=False)
    np.testing.assert_allclose(vr[ok] @ n, 0.0, atol=1e-12)


def test_flap_flux_is_the_swept_area_rate():
    case = load_case(REGULAR, SMALL + ["wavemaker.kind=flap", "wavemaker.hinge_depth=0.3"])
    model = build_model(case)
    t = 5.0
    model.stretch.move_to(float(model.wavemaker.position(t)))
    model.set_wall_velocity(t)
    U = float(model.wavemaker.velocity(t))
    X = model.stretch.X
    # the flap wall from the hinge (y = 0.2) to the top (0.8) at velocity U (y − 0.2)/0.3:
    # ∮ h·n = −U ∫ (y − 0.2)/0.3 dy over 0.6 m of height (n_x = −cos θ, length 1/cos θ)
    assert model.piston_flux().sum() == pytest.approx(-U * 0.6 ** 2 / (2 * 0.3), rel=1e-12)
    assert X != 0.0


def test_flap_case_errors():
    with pytest.raises(CaseError, match="solitary"):
        load_case("cases/solitary_flat_h020.toml", ["wavemaker.kind=flap"])
    with pytest.raises(CaseError, match="hinge_depth"):
        load_case(REGULAR, ["wavemaker.hinge_depth=0.2"])
    with pytest.raises(CaseError, match="second_order"):
        load_case(REGULAR, ["wavemaker.kind=flap", "wavemaker.second_order=true"])
    for k in ("absorption_drift_time", "absorption_zero_time"):
        with pytest.raises(CaseError, match=f"{k}.*active_absorption = true"):
            load_case(REGULAR, [f"wavemaker.{k}=5", "wavemaker.active_absorption=false"])
    with pytest.raises(ValueError, match="below the bed"):
        build_model(load_case(REGULAR, SMALL + ["wavemaker.kind=flap",
                                                "wavemaker.hinge_depth=0.7"]))
    r = make_motion({"kind": "regular", "height": 0.05, "period": 1.6254, "paddle": "flap",
                     "hinge_fraction": 1.0}, 0.5, 9.81, 10.0).report()
    assert r["stroke"] == pytest.approx(0.05 / flap_height_to_stroke(r["kd"]), rel=1e-12)


# ---- waves made and absorbed in reduced flumes ------------------------------------------------
NO_FILES = ["output.fields_interval=0", "output.particles_interval=0", "output.plots=false",
            "output.progress=false", "checkpoint.interval=0"]


# the flap run (2 min) is kept out of the default set; the piston run stays in it
@pytest.mark.parametrize("kind", ["piston", pytest.param("flap", marks=pytest.mark.slow)])
def test_reduced_regular_waves_have_the_linear_theory_height(kind, tmp_path):
    """kd = 1, H = 0.05 m, the case's resolution (40 cells per wavelength, 1 per wave height,
    4 particles per wave height) in a 2.5-wavelength flume with a 1-wavelength damping zone,
    13.5 s at Δt = 8 ms (T/203, the resolution rule's step): the mean height one wavelength
    from the paddle against Biesel's transfer function (piston H/S = 0.982, flap hinged on the
    bed 0.528). Measured: piston 1.020 H (1.027 at the case's 2 ms, 1.030 at 4 ms), flap
    1.006 H at 2 ms (the 13-wavelength case, 40 s: 0.994 H at 2 wavelengths). Tolerance 6%:
    the reduced run has K_r ≈ 5% from its short damping zone, which modulates heights by
    ±K_r."""
    case = load_case(REGULAR, NO_FILES + [
        f"wavemaker.kind='{kind}'", "domain.length=7.85", "mesh.nx=100", "time.end=13.5",
        "time.dt=0.008",
        "absorption.length=3.14", "gauges.x=[3.14]", "gauges.array=[]", "gauges.near_array=[]",
        "probes.points=[]",
        "probes.wall_force=false"])
    from wavetank import Simulation

    s = Simulation(case, tmp_path / kind).run()
    assert s["status"] == "completed"
    assert s["height_at_gauges"]["x3.14"] == pytest.approx(1.0, abs=0.06)
    # the figures re-measured from the run's saved case and gauge records are the run's own
    from wavetank.diagnostics.wave_trains import wave_train_figures_of_run
    again = wave_train_figures_of_run(tmp_path / kind)
    assert again["height_at_gauges"] == pytest.approx(s["height_at_gauges"], rel=1e-6)
    assert again["first_harmonic_height_at_gauges"] == pytest.approx(
        s["first_harmonic_height_at_gauges"], rel=1e-6)
    # and `wavetank analyse RUN_DIR` writes the same figures beside the run
    import json

    from wavetank.cli import main
    assert main(["analyse", str(tmp_path / kind)]) == 0
    written = json.loads((tmp_path / kind / "wave_trains.json").read_text())
    assert written["height_at_gauges"] == pytest.approx(s["height_at_gauges"], rel=1e-6)
    assert json.loads((tmp_path / kind / "summary.json").read_text())["status"] == "completed"


def test_active_absorption_keeps_a_reflected_train_a_standing_wave(tmp_path):
    """Regular waves (kd = 0.5, H = 0.04 m) into a 6.28 m flume (one wavelength) with a fully
    reflecting far wall and no damping zone. The wall sends the train back; a paddle that
    absorbs it leaves the incident + reflected standing wave, height 2H at the antinode
    (x = λ/2) and ≈ 0 at the node (λ/4), steady. Without absorption each round trip (6.3 s)
    adds another train: measured over 15–21 s, antinode 0.252 m (6.3 H) and node / antinode
    0.40 without, antinode 0.089 m (2.2 H) and node / antinode 0.19 with."""
    from wavetank import Simulation
    from wavetank.output.timeseries import read_csv_series

    case = load_case(REGULAR, NO_FILES + [
        "domain.length=6.28", "domain.height=0.8", "mesh.nx=80", "mesh.ny=16", "particles.spacing=0.0167",
        "wavemaker.period=2.9638", "wavemaker.height=0.04", "wavemaker.ramp=3.0",
        "wavemaker.active_absorption=true", "absorption.length=0", "time.end=21",
        "time.dt=0.004", "gauges.x=[1.57, 3.14]", "gauges.array=[]", "gauges.near_array=[]",
        "probes.points=[]",
        "probes.wall_force=false"])
    s = Simulation(case, tmp_path / "absorb").run()
    assert s["status"] == "completed" and s["wavemaker"]["active_absorption"]
    _, g = read_csv_series(tmp_path / "absorb" / "gauges.csv")
    late = g[:, 0] >= 15.0
    h = g[late, 1:].max(axis=0) - g[late, 1:].min(axis=0)
    node, antinode = h
    assert antinode == pytest.approx(2 * 0.04, rel=0.2)
    assert node < 0.3 * antinode


def test_active_absorption_target_is_linear_wavemaker_theory():
    from wavetank.waves.active_absorption import ActiveAbsorption, paddle_elevation_response

    g, d = 9.81, 0.5
    for kd, hf in ((0.5, None), (1.0, None), (2.5, None), (1.0, 0.6)):
        k = kd / d
        w = math.sqrt(g * k * math.tanh(kd))
        R = paddle_elevation_response(w, d, g, hinge_fraction=hf)
        hs = piston_height_to_stroke(kd) if hf is None else flap_height_to_stroke(kd, hf)
        # progressive part: H = 2 Re R · U0 with U0 = S ω / 2, so H/S = ω Re R
        assert w * R.real == pytest.approx(hs, rel=1e-10)
        # the evanescent series has converged
        assert abs(paddle_elevation_response(w, d, g, hinge_fraction=hf, modes=400) - R) \
            < 1e-5 * abs(R)
    # in phase with the displacement, and growing with kd (Dean & Dalrymple's near field)
    q = [paddle_elevation_response(math.sqrt(g * kd / d * math.tanh(kd)), d, g) for kd in
         (0.5, 1.0, 2.5)]
    assert 0 < q[0].imag / q[0].real < q[1].imag / q[1].real < q[2].imag / q[2].real
    law = make_motion({"kind": "regular", "height": 0.05, "period": 1.6254, "ramp": 3.0},
                      d, g, 20.0)
    ab = ActiveAbsorption(law, d, g, kernel_width=0.0, drift_time=0.0, zero_time=0.0)
    t = 10.0
    w = 2 * math.pi / 1.6254
    R = paddle_elevation_response(w, d, g)
    U0 = law.amplitude * w
    assert ab.target_elevation(t) == pytest.approx(
        U0 * (R.real * math.cos(w * t) + R.imag * math.sin(w * t)), rel=1e-12)
    # the correction: −√(g/d)(η_p − η_T), integrated by the trapezoidal rule
    eta_T = ab.target_elevation(t)
    ab.t = t
    du = ab.correct(t, 0.01, eta_T + 0.01)
    assert du == pytest.approx(-math.sqrt(g / d) * 0.01, rel=1e-12)
    assert ab.velocity(t) == pytest.approx(law.velocity(t))
    assert ab.velocity(t + 0.01) == pytest.approx(law.velocity(t + 0.01) + du)
    assert ab.position(t + 0.01) == pytest.approx(law.position(t + 0.01) + 0.005 * du)
    ab.commit(t + 0.01)
    assert ab.position(t + 0.01) == pytest.approx(law.position(t + 0.01) + 0.005 * du)
    with pytest.raises(CaseError, match="active_absorption"):
        load_case("cases/solitary_flat_h020.toml", ["wavemaker.active_absorption=true"])


def test_active_absorption_drift_control_ignores_a_steady_offset():
    """A steady level offset δ (the set-down of the paddle's own waves, water an outflow
    takes) is no wave to absorb. The pure feedback drives the paddle at G δ without end;
    with the drift control (τ) the correction's displacement peaks at G δ τ / e (a step
    through two first-order filters) and returns to zero, while an error
    at a wave period T ≪ 2πτ gets the same correction as without it."""
    from wavetank.waves.active_absorption import ActiveAbsorption

    g, d, dt = 9.81, 0.4, 0.02
    law = make_motion({"kind": "regular", "height": 0.05, "period": 1.4, "ramp": 0.0},
                      d, g, 200.0)
    delta = 5e-4

    def run(tau, err, t_end):
        ab = ActiveAbsorption(law, d, g, kernel_width=0.0, drift_time=tau, zero_time=0.0)
        t, X = 0.0, []
        while t < t_end - 1e-12:
            ab.correct(t, dt, ab.target_elevation(t) + err(t))
            ab.commit(t + dt)
            t += dt
            X.append(ab.dX)
        return np.array(X), ab

    G = math.sqrt(g / d)
    X0, _ = run(0.0, lambda t: delta, 60.0)
    assert X0[-1] == pytest.approx(-G * delta * 60.0, rel=1e-3)   # creeps on
    tau = 14.0
    X1, ab = run(None, lambda t: delta, 120.0)
    assert ab.drift_time == pytest.approx(10 * 1.4)
    # X'' + 2X'/τ + X/τ² = −G δ δ(t): X(t) = −G δ t e^{−t/τ}, peak −G δ τ/e at t = τ
    peak = -G * delta * tau / math.e
    assert X1.min() == pytest.approx(peak, rel=0.01)
    assert abs(X1[-1]) < 0.05 * abs(peak)
    # a wave-period error, once the start has died out (t ≫ τ): the correction's amplitude
    # is 1/(1 + 1/(ωτ)²) of that without drift control (0.99975 at ωτ = 63; the step's own
    # error at Δt = T/70 is of that order, so to 0.1%)
    w = 2 * math.pi / 1.4
    err = lambda t: 0.01 * math.sin(w * t)                           # noqa: E731
    Xa, _ = run(0.0, err, 200.0)
    Xb, _ = run(tau, err, 200.0)
    late = slice(int(190.0 / dt), None)
    tt = dt * np.arange(1, len(Xa) + 1)[late]
    basis = np.column_stack([np.sin(w * tt), np.cos(w * tt), np.ones_like(tt)])
    amp_a, amp_b = (float(np.hypot(*np.linalg.lstsq(basis, X[late], rcond=None)[0][:2]))
                    for X in (Xa, Xb))
    assert amp_b == pytest.approx(amp_a, rel=1e-3)


def test_active_absorption_zeroes_its_gauge_before_it_corrects():
    """An offset the gauge reads from the start (the tank at rest, read through the kernel)
    is taken as the gauge's zero over the first period: the paddle does not move for it,
    with or without drift control, and a wave error afterwards is corrected in full."""
    from wavetank.waves.active_absorption import ActiveAbsorption

    g, d, dt, T = 9.81, 0.4, 0.005, 1.4
    law = make_motion({"kind": "regular", "height": 0.05, "period": T, "ramp": 0.0},
                      d, g, 100.0)
    offset = 3e-3
    for tau in (None, 0.0):
        ab = ActiveAbsorption(law, d, g, kernel_width=0.0, drift_time=tau)
        assert ab.zero_time == pytest.approx(T)
        t = 0.0
        while t < 30.0 - 1e-12:
            ab.correct(t, dt, ab.target_elevation(t) + offset)
            ab.commit(t + dt)
            t += dt
            if t < T:
                assert ab.dX == 0.0
        # the zero's residual, offset e^{−4}, is all that moves the paddle
        bound = math.sqrt(g / d) * offset * math.exp(-4.0) * (30.0 if tau == 0.0 else 14.0)
        assert abs(ab.dX) < bound
        assert ab.ebar == pytest.approx(offset, rel=0.02)
        # a wave error now gets the plain correction
        du = ab.correct(t, dt, ab.target_elevation(t) + ab.ebar + 0.01)
        assert du == pytest.approx(-math.sqrt(g / d) * 0.01 - ab.dX / (ab.drift_time or np.inf),
                                   rel=0.01)
