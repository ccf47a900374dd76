"""research/dissipation.py (#5 item 3) on its coarsest level for one second, so it can't rot:
it must run, write its JSON and figure, and its fundamental-mode recorder must measure the
initial wave it is given."""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load():
    import research.dissipation
    return research.dissipation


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


def test_stability_script_runs_and_summarises_per_period(tmp_path):
    """research/stability.py on the coarse mesh for 2 periods: it runs the default variant
    (adjoint XPIC), writes its JSON and figure, and its per-period summary starts at the
    initial wave energy (E_wave(0) = E0 for the cosine, within the columns' averaging)."""
    import research.stability as mod
    assert mod.main(["--periods", "2", "--sample", "0.1", "--set", "mesh.nx=20",
                     "--set", "mesh.ny=10", "--set", "particles.spacing=0.1",
                     "--set", "time.dt=0.005", "--tag", "smoke", "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "xpic_shift_smoke" / "stability.json").read_text())
    assert (tmp_path / "xpic_shift_smoke" / "stability.png").stat().st_size > 0
    assert rep["status"] == "completed" and rep["periods_completed"] == 2
    e = rep["wave_energy_at_period_ends"]
    assert len(e) == 3 and e[0] == pytest.approx(1.0, rel=0.03)
    assert e[2] < e[0]                       # a dissipative transfer: it loses, never gains
    assert len(rep["scatter_median_per_period"]) == 2
    assert all(0.0 < s < 1.0 for s in rep["scatter_median_per_period"])


def test_step_cost_script_writes_its_ratios(tmp_path):
    """benchmarks/step_cost.py on a tiny mesh (no timing is checked: only that it runs every
    variant and stores the ratios to the paper's step)."""
    import benchmarks.step_cost as mod
    bench = tmp_path / "bench.json"
    bench.write_text(json.dumps({"kept": 1}))
    mod.main(["--steps", "3", "--warmup", "1", "--reps", "1", "--set", "mesh.nx=20",
              "--set", "mesh.ny=10", "--set", "particles.spacing=0.1",
              "--bench", str(bench)])
    d = json.loads(bench.read_text())
    assert d["kept"] == 1
    v = d["step_cost"]["variants"]
    assert set(v) == {"paper", "paper_shift", "adjoint_shift", "xpic_shift"}
    assert v["paper"]["ratio_to_paper"] == 1.0
    assert all(r["ms_per_step"] > 0 and "advect" in r["phases_ms"] for r in v.values())


def test_shift_dissipation_study_runs_and_measures_the_initial_fundamental(tmp_path):
    """research/shift_dissipation.py for 0.5 s: its JSON holds the run, and the first a1
    peak is the 0.025 m cosine averaged over 0.0785 m columns (sinc(k Δx / 2) = 0.9990)."""
    import research.shift_dissipation as mod
    report = tmp_path / "r.json"
    assert mod.main(["--variants", "defaults", "--set", "time.end=0.5", "--out",
                     str(tmp_path / "out"), "--report", str(report)]) == 0
    r = json.loads(report.read_text())["defaults"]
    assert r["status"] == "completed" and r["steps"] == 250
    k, dx = 2.0, math.pi / 40
    assert r["a1_peaks"][0] == pytest.approx(0.025 * math.sin(k * dx / 2) / (k * dx / 2),
                                             rel=0.03)
    assert r["wave_energy_after_10_periods"] is None         # 0.5 s is not 10 periods


@pytest.mark.parametrize("refine", [1.0, 1.5])
def test_wave_train_sweep_resolution_rule(refine):
    """``python -m research.wave_train_sweep --sweep --refine``: the flume for each kd loads, holds
    40 ``refine`` cells per wavelength (or more, to keep cells at most 2 : 1), at least 1.2
    ``refine`` rows and 4 ``refine`` particles per wave height, and the still water on a row
    of nodes."""
    import research.wave_train_sweep as mod
    from wavetank import load_case
    from wavetank.waves.linear import wavenumber
    for kd in mod.SWEEP_KD:
        case = load_case(ROOT / "cases" / "regular_intermediate.toml",
                         mod.sweep_case(kd, "piston", refine=refine))
        d, H, T = case.initial.depth, case.wavemaker.height, case.wavemaker.period
        lam = 2 * math.pi / wavenumber(2 * math.pi / T, d)
        dx = case.domain.length / case.mesh.nx
        dy = case.domain.height / case.mesh.ny
        assert lam / dx >= 0.99 * 40 * refine            # nx rounded to a whole number
        assert dx <= 2.01 * dy and dy <= 2.01 * dx           # at most 2 : 1, nx rounded
        assert H / dy >= 1.2 * refine - 1e-9
        assert H / case.particles.spacing == pytest.approx(4 * refine, rel=1e-4)
        assert d / dy == pytest.approx(round(d / dy), abs=1e-6)
