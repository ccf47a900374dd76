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
    # a1 at t = 0: the cosine's 0.5 m amplitude averaged over columns 1 m wide, which
    # multiplies a mode of wavenumber k by sinc(k Δx / 2) = 0.9959 here
    k = 2 * math.pi / 20.0
    expected = 0.5 * math.sin(k * 0.5) / (k * 0.5)
    assert r["a1_initial"] == pytest.approx(expected, rel=0.02)
    # the crowding part is zero at t = 0 by definition; the column potential energy starts at
    # E0 (it is E0 = ρ g a² L / 4 for the exact cosine) and the scatter is a small fraction
    series = json.loads((tmp_path / "dissipation_series.json").read_text())["mass"]["coarse"]
    assert series["crowding"][0] == 0.0
    assert series["E_wave"][0] == pytest.approx(1.0, rel=0.03)
    assert 0.0 < r["scatter_first"] < 0.5
    assert rep["convergence_rate_of_loss"] == {"mass": {}}
