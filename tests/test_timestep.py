"""The time-step controller (#4 item 4): the pure new-Δt rule, landing on output times, the
event clock, and the Courant kernel against its slow twin."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wavetank import Simulation, load_case
from wavetank.output.timeseries import read_csv_series
from wavetank.timestep import EventClock, land, max_courant_rate, new_dt

RULE = dict(cfl=0.5, gravity_cfl=0.5, dt_max=None, max_growth=1.2)


def test_courant_bound_binds_when_the_flow_is_fast():
    # rate 10 /s: Δt = 0.5 / 10 = 0.05 s; gravity bound 0.5 √(0.25 / 9.81) = 0.0798 s
    assert new_dt(1.0, 10.0, 0.25, 9.81, **RULE) == pytest.approx(0.05)


def test_gravity_bound_binds_in_still_water():
    assert new_dt(1.0, 0.0, 0.25, 9.81, **RULE) == pytest.approx(0.5 * math.sqrt(0.25 / 9.81))


def test_growth_is_limited_but_a_fall_is_immediate():
    assert new_dt(0.001, 0.0, 0.25, 9.81, **RULE) == pytest.approx(0.0012)
    assert new_dt(0.05, 100.0, 0.25, 9.81, **RULE) == pytest.approx(0.005)
    assert new_dt(1.0, 0.0, 0.25, 9.81, **(RULE | {"dt_max": 0.01})) == 0.01


@given(t=st.floats(0, 100), dt=st.floats(1e-4, 1.0), gap=st.floats(1e-6, 10.0))
@settings(max_examples=300, deadline=None)
def test_land_never_overshoots_and_never_leaves_a_sliver(t, dt, gap):
    t_next = t + gap
    step, exact = land(t, dt, t_next)
    assert 0 < step <= dt * (1 + 1e-9)
    if exact:
        assert step == pytest.approx(t_next - t, rel=1e-12, abs=1e-15)
    else:
        # what is left afterwards is at least half a step
        assert t_next - (t + step) >= 0.5 * step * (1 - 1e-9)


def test_event_clock_fires_each_event_once_at_its_time():
    c = EventClock(0.0, 1.0, 1e-12)
    c.every("sample", 0.25)
    c.at("profile", [0.4, 0.0, 2.0])             # 2.0 is after the end: dropped
    assert c.due("profile", 0.0)
    assert c.next_after(0.0) == 0.25
    assert not c.due("sample", 0.2)
    assert c.due("sample", 0.25) and not c.due("sample", 0.25)
    assert c.next_after(0.25) == pytest.approx(0.4)
    assert c.due("profile", 0.4) and c.next_after(0.4) == pytest.approx(0.5)
    c.skip_to(0.9)
    assert c.next_after(0.9) == 1.0


def test_max_courant_rate_matches_its_slow_twin():
    rng = np.random.default_rng(3)
    vel = rng.normal(size=(1001, 2))
    cell = rng.integers(0, 50, 1001)
    inv_h = rng.uniform(1, 5, 50)
    rate, p = max_courant_rate(vel, cell, inv_h)
    slow = np.hypot(vel[:, 0], vel[:, 1]) * inv_h[cell]
    assert rate == pytest.approx(slow.max(), rel=1e-14)
    assert p == int(np.argmax(slow))


def test_adaptive_steps_land_on_every_output_time(tmp_path):
    case = load_case(None, ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1",
                            "time.step=adaptive", "time.end=1", "output.interval=0.07",
                            "output.fields_interval=0", "output.particles_interval=0",
                            "output.plots=false", "output.progress=false"])
    s = Simulation(case, tmp_path).run()
    cols, d = read_csv_series(tmp_path / "energy.csv")
    t = d[:, 0]
    expected = np.r_[np.arange(0, 1.0, 0.07), 1.0]
    np.testing.assert_allclose(t, expected, atol=1e-9)
    dt = d[1:, cols.index("dt")]
    assert s["dt_largest"] <= 0.07 + 1e-12 and s["dt_smallest"] > 0
    # the controller grows the step from the first one by at most 20% per step
    assert s["steps"] < 1.0 / 0.005
    assert np.all(dt > 0)


def test_landing_on_frequent_outputs_does_not_hold_the_step_down(tmp_path):
    # h = 1 m, gravity bound 0.1 √(1 / 9.81) = 0.032 s, first step a tenth of it: the rule
    # grows the step by 20% per step until it is bounded by the output interval (0.02 s), and
    # landing on an output (or splitting the stretch before one in two) must not restart that
    # growth: from then on every sample interval is one step
    case = load_case(None, ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1",
                            "time.step=adaptive", "time.gravity_cfl=0.1", "time.end=2",
                            "output.interval=0.02", "output.fields_interval=0",
                            "output.particles_interval=0", "output.plots=false",
                            "output.progress=false"])
    s = Simulation(case, tmp_path).run()
    cols, d = read_csv_series(tmp_path / "energy.csv")
    dt = d[1:, cols.index("dt")]
    assert s["dt_largest"] == pytest.approx(0.02, rel=1e-9)
    # 13 steps of growth from 0.0032 s to 0.02 s, then 0.02 s to the end (2 s)
    assert s["steps"] <= 100 + 15
    assert np.all(np.abs(dt[20:] - 0.02) < 1e-9)


def test_gravity_cfl_default_follows_particle_shifting(tmp_path):
    # with the free shift (the default, τ = 0.1 s) the bound is 0.063 √(h/g), with none or the
    # tangential shift 0.025 √(h/g);
    # a value in the case wins over both. Checked on the steps the run takes: h = 1 m, one step
    # stretch of 0.5 s with no output in between, so the rule alone sets Δt
    from wavetank.timestep import default_gravity_cfl

    base = ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1", "time.step=adaptive",
            "time.end=0.5", "output.interval=0.5", "output.fields_interval=0",
            "output.particles_interval=0", "output.plots=false", "output.progress=false"]
    bound = np.sqrt(1.0 / 9.81)
    for i, (extra, cfl) in enumerate([([], 0.063), (["particles.shift_time=0"], 0.025),
                       (["particles.shift_surface=tangential"], 0.025),
                       (["particles.shift_surface=water"], 0.063),
                       (["time.gravity_cfl=0.04"], 0.04)]):
        case = load_case(None, base + extra)
        assert default_gravity_cfl(case) == cfl
        s = Simulation(case, tmp_path / f"{i}_{cfl}").run()     # one folder per run
        assert s["gravity_cfl"] == cfl
        assert s["dt_largest"] <= cfl * bound * (1 + 1e-12)
        assert s["dt_largest"] >= 0.5 * cfl * bound       # the bound, not something else, binds
