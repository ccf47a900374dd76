"""validation/dissipation.py (#5 item 3) on its coarsest level for one second, so it can't rot:
it must run, write its JSON and figure, and its fundamental-mode recorder must measure the
initial wave it is given."""
from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load():
    spec = importlib.util.spec_from_file_location("dissipation", ROOT / "validation" / "dissipation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_dissipation_study_runs_and_measures_the_initial_fundamental(tmp_path):
    mod = _load()
    assert mod.main(["--variants", "mass", "--levels", "coarse", "--set", "time.end=1",
                     "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "dissipation.json").read_text())
    assert (tmp_path / "dissipation.png").stat().st_size > 0
    r = rep["results"]["mass"]["coarse"]
    assert r["status"] == "completed" and r["steps"] == 250
    # a1 at t = 0: the cosine's 0.5 m amplitude seen through the profile's hat kernel of
    # half-width 1 m, which multiplies a mode of wavenumber k by sinc²(k h / 2) = 0.9918 here.
    # The seeded surface is quantised by the particle lattice: measured at t = 0 on this mesh,
    # a1 is 1.013, 1.002, 0.991 and 1.001 times that for spacings 0.08, 0.05, 0.04 and 0.02 m.
    k = 2 * math.pi / 20.0
    expected = 0.5 * (math.sin(k * 0.5) / (k * 0.5)) ** 2
    assert r["a1_initial"] == pytest.approx(expected, rel=0.02)
    # the mean-height part is zero at t = 0 and the scatter a small fraction at the start
    series = json.loads((tmp_path / "dissipation_series.json").read_text())["mass"]["coarse"]
    assert series["com"][0] == 0.0
    assert 0.0 < r["scatter_first"] < 0.5
    assert rep["convergence_rate_of_loss"] == {"mass": {}}
