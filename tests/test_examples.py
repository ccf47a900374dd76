"""The examples in examples/ run (coarse, short) and give a number theory predicts; the
tutorials include these same files, so the documentation's cases are the tested ones."""
from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest

import wavetank
from wavetank import Simulation, load_case
from wavetank.waves.linear import wavenumber

EX = Path(__file__).resolve().parents[1] / "examples"
QUIET = ["output.plots=false", "output.progress=false", "checkpoint.interval=0",
         "output.fields_interval=0", "output.particles_interval=0"]
FLUME = ["mesh.nx=110", "mesh.ny=10", "particles.spacing=0.025", "time.dt=0.004",
         "time.end=1.2"]


def _run(name, overrides, tmp_path):
    case = load_case(EX / name, QUIET + overrides)
    s = Simulation(case, tmp_path / "r").run()
    assert s["status"] == "completed"
    return case, s, wavetank.open_run(tmp_path / "r")


def test_closed_basin(tmp_path):
    """Linear theory's period for kd = π/2, and the initial cosine at the wall gauge."""
    case, s, run = _run("closed_basin.toml", ["mesh.nx=20", "mesh.ny=10",
                                              "particles.spacing=0.1", "time.end=0.5"], tmp_path)
    k, d, g = 2 * math.pi / 20.0, 5.0, 9.81
    assert s["period_theory"] == pytest.approx(2 * math.pi / math.sqrt(g * k * math.tanh(k * d)),
                                               rel=1e-9)
    assert run.gauges.iloc[0, 0] == pytest.approx(0.5, rel=0.15)     # η(0, 0) = a
    assert s["volume_drift"] == 0.0                                   # closed: no water lost


def test_piston_flume(tmp_path):
    """The paddle's stroke is Biesel's piston transfer function for kd = 1, and the first
    wave has not reached the array's last gauge yet (it travels at about c_g)."""
    case, s, run = _run("piston_flume.toml", FLUME, tmp_path)
    wm = case.wavemaker
    k = wavenumber(2 * math.pi / wm.period, case.initial.depth)
    kd = k * case.initial.depth
    h_over_s = 2 * (math.cosh(2 * kd) - 1) / (math.sinh(2 * kd) + 2 * kd)
    assert s["wavemaker"]["stroke"] == pytest.approx(wm.height / h_over_s, rel=1e-3)
    far = run.gauges.iloc[:, -1]
    assert np.abs(far).max() < 0.1 * wm.height
    assert run.probes is not None and "p_x3.1416_y0.25" in run.probes


def test_irregular_sea(tmp_path):
    """The paddle's components carry the target spectrum: Hs = 4 √m0 from their amplitudes."""
    case, s, run = _run("irregular_sea.toml", FLUME[:-1] + ["mesh.nx=120", "time.end=0.4"],
                        tmp_path)
    from wavetank.output.timeseries import read_csv_series
    cols, comp = read_csv_series(tmp_path / "r" / "paddle_components.csv")
    a = comp[:, cols.index("wave_amplitude")]
    assert 4 * math.sqrt(np.sum(a ** 2) / 2) == pytest.approx(case.wavemaker.hs, rel=0.05)


def test_beach_runup(tmp_path):
    """Before the wave arrives the run-up probe finds the still shoreline where the 1:5 bed
    crosses the still-water level: x = 8 + 0.3 / 0.2 = 9.5 m."""
    case, s, run = _run("beach_runup.toml", ["mesh.size=0.1", "mesh.size_surface=0.05",
                                             "particles.spacing=0.015", "time.end=0.3",
                                             "gauges.x=[3.0]"], tmp_path)
    x = run.probes["runup_shoreline_x_m"]
    assert x.iloc[-1] == pytest.approx(9.5, abs=3 * 0.015 / 0.2)


def test_api_script(tmp_path):
    mod = runpy.run_path(str(EX / "flume_api.py"))
    run = mod["main"](QUIET + FLUME[:-1] + ["time.end=0.4"], out=str(tmp_path / "api"))
    assert run.summary["status"] == "completed"
    assert run.gauges.index[-1] == pytest.approx(0.4)


def test_your_flume_template(tmp_path):
    """The template loads as written, and a coarse short run of it keeps its water: the bed,
    the moving zone and the absorption together lose no water particle."""
    case, s, run = _run("your_flume.toml", ["mesh.size=0.15", "mesh.size_surface=0.06",
                                            "particles.spacing=0.02", "time.dt=0.004",
                                            "time.end=0.8"], tmp_path)
    assert case.bed is not None and case.absorption.length == 5.0
    assert s["particles_water"] == s["particles_water_initial"]
    assert len(run.gauges.columns) == 7
