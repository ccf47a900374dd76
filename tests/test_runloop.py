"""The run loop's extension points: writers and callbacks attached from Python, analyses
that apply by case and run guarded, and ``wavetank analyse`` on a run's files."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from wavetank import Simulation, load_case
from wavetank.analyses import Analysis, RunRecord, solitary_metrics
from wavetank.callbacks import Callback
from wavetank.output.checkpoint import list_checkpoints, read_checkpoint
from wavetank.schedules import Every, TimeInterval
from wavetank.writers import Writer

# the built-in standing wave, coarse: 20 × 10 cells, 20 000 particles, 0.5 s
SMALL = ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1", "time.end=0.5",
         "output.fields_interval=0", "output.particles_interval=0", "output.plots=false",
         "output.progress=false"]


class MaxSpeed(Writer):
    """A user's writer: the fastest particle every 0.1 s, kept in memory."""

    name = "max_speed"

    def __init__(self):
        self.schedule = TimeInterval(0.1)
        self.rows = []

    def write(self, model, clock):
        self.rows.append((model.time, float(np.abs(model.particles.vel).max())))

    def state(self):
        return {"rows": np.array(self.rows)}, {"n": len(self.rows)}


class StopAfter(Callback):
    name = "stop_after"

    def __init__(self, steps):
        self.schedule = Every(steps)

    def __call__(self, sim):
        sim.stop("stopped", f"stopped by a callback at step {sim.model.n_steps}")


class Boom(Analysis):
    name = "boom"

    def applies(self, case):
        return True

    def figures(self, record):
        raise ValueError("no such figure")


def test_a_writer_attached_from_python_writes_on_its_schedule_and_is_checkpointed(tmp_path):
    sim = Simulation(load_case(None, SMALL), tmp_path)
    w = MaxSpeed()
    sim.add_writer(w)
    s = sim.run()
    assert s["status"] == "completed"
    # every 0.1 s to the end: 0.1, 0.2, ..., 0.5 (the fixed step lands on each)
    assert [round(t, 9) for t, _ in w.rows] == [0.1, 0.2, 0.3, 0.4, 0.5]
    assert all(v >= 0 and math.isfinite(v) for _, v in w.rows)
    arrays, meta = read_checkpoint(list_checkpoints(tmp_path / "checkpoints")[-1])
    assert np.array_equal(arrays["max_speed.rows"], np.array(w.rows))
    assert meta["writers"]["max_speed"] == {"n": 5}


def test_add_writer_refuses_what_is_not_a_writer_or_a_taken_name(tmp_path):
    sim = Simulation(load_case(None, SMALL), tmp_path)
    with pytest.raises(TypeError, match="Writer"):
        sim.add_writer(lambda model, clock: None)
    taken = MaxSpeed()
    taken.name = "energy"
    with pytest.raises(ValueError, match="'energy' is already attached"):
        sim.add_writer(taken)


def test_callbacks_run_on_their_schedule_and_can_stop_the_run(tmp_path):
    sim = Simulation(load_case(None, SMALL + ["time.end=1.0"]), tmp_path)
    seen = []
    times = []
    sim.add_callback(Every(25), lambda model: seen.append(model.n_steps))
    sim.add_callback(TimeInterval(0.15), lambda model: times.append(round(model.time, 9)))
    sim.add_callback(StopAfter(120))
    s = sim.run()
    assert seen == [25, 50, 75, 100]
    assert times == [0.15, 0.3, 0.45, 0.6]      # 0.6: the step the stop came after
    assert s["status"] == "stopped" and s["steps"] == 120
    assert "step 120" in s["reason"]
    # the run ended after that step, before time.end
    assert s["t_end"] == pytest.approx(120 * 0.005) and s["t_end"] < 1.0 - 1e-9
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "stopped"


def test_an_analysis_that_raises_leaves_the_summary_and_the_other_figures(tmp_path):
    sim = Simulation(load_case(None, SMALL + ["time.end=1.0"]), tmp_path)
    sim.analyses.insert(0, Boom())
    s = sim.run()
    assert s["status"] == "completed"
    assert s["analysis_errors"] == {"boom": "ValueError: no such figure"}
    assert s["period_theory"] > 0                  # the standing-wave analysis still ran
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["analysis_errors"] == {"boom": "ValueError: no such figure"}
    assert on_disk["steps"] == s["steps"]


def test_analyse_reads_a_run_back_with_the_same_analyses(tmp_path):
    from wavetank.cli import main

    s = Simulation(load_case(None, SMALL + ["time.end=4.0", "time.step=adaptive"]),
                   tmp_path).run()
    assert s["period_measured"] is not None
    assert main(["analyse", str(tmp_path)]) == 0
    again = json.loads((tmp_path / "analysis.json").read_text())
    # energy.csv and gauges.csv keep 10 significant digits
    for k in ("period_theory", "period_measured", "fundamental_amplitude"):
        assert again[k] == pytest.approx(s[k], rel=1e-6), k
    assert not (tmp_path / "wave_trains.json").exists()    # not a wave-train run


def test_solitary_crest_keys_take_the_profile_time_and_keep_the_t8_names():
    case = load_case(Path(__file__).resolve().parents[1] / "cases" / "solitary_flat_h020.toml")
    H, d = case.wavemaker.height, case.initial.depth
    x = np.linspace(0.0, case.domain.length, 801)
    c = math.sqrt(9.81 * (d + H))
    k = math.sqrt(3 * H / (4 * d ** 3))

    def profile(x0):
        return x, H / np.cosh(k * (x - x0)) ** 2

    rec = RunRecord(case, np.zeros(0), np.zeros((0, 3)), np.zeros((0, 0)), np.zeros(0), d,
                    profiles={8.0: profile(c * 7.0), 5.0: profile(c * 4.0)}, paddle_t0=1.0)
    at8 = solitary_metrics(case, rec)
    assert at8["crest_profile_time"] == 8.0
    assert at8["crest_height"] == pytest.approx(H, rel=1e-3)
    assert at8["crest_position"] == pytest.approx(7.0 * c, rel=1e-3)
    for new, old in (("crest_height", "crest_height_t8"),
                     ("crest_position", "crest_position_t8"),
                     ("crest_height_over_target", "crest_height_t8_over_target")):
        assert at8[old] == at8[new]
    at5 = solitary_metrics(case, rec, t_profile=5.0)
    assert at5["crest_position"] == pytest.approx(4.0 * c, rel=1e-3)
    assert "crest_height_t8" not in at5
