"""wavetank.open_run: a run's files read back as DataFrames and meshio meshes, and the VTK
series' shared time axis with TimeValue in each file."""
from __future__ import annotations

import json

import numpy as np
import pytest

import wavetank
from wavetank import Simulation, load_case

SMALL = ["mesh.nx=20", "mesh.ny=10", "particles.spacing=0.1", "time.end=0.5",
         "output.fields_interval=0.25", "output.particles_interval=0.25",
         "output.plots=false", "output.progress=false", "probes.points=[[10.0, 2.5]]"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "r"
    case = load_case(None, SMALL)
    summary = Simulation(case, out).run()
    assert summary["status"] == "completed"
    return out


def test_summary_and_case_round_trip(run_dir):
    r = wavetank.open_run(run_dir)
    assert r.summary == json.loads((run_dir / "summary.json").read_text())
    assert r.case.mesh.nx == 20 and r.case.time.end == 0.5


def test_time_series_are_frames_indexed_by_time(run_dir):
    r = wavetank.open_run(run_dir)
    g, e = r.gauges, r.energy
    assert g.index.name == "t" and e.index.name == "t"
    assert g.index[0] == 0.0 and g.index[-1] == pytest.approx(0.5)
    assert np.all(np.diff(g.index.to_numpy()) > 0)
    assert len(g.columns) == len(r.gauge_x) == 5
    # the initial cosine: η(x=0) = +a and η(x=L/2) = -a (a = 0.5 m); the gauge averages over
    # its strip and the particles' spacing, so within 15%
    assert g.iloc[0, 0] == pytest.approx(0.5, rel=0.15)
    assert g.iloc[0, 2] == pytest.approx(-0.5, rel=0.15)
    # a closed tank keeps its water: the volume column is constant
    vol = e["water_volume_m2"]
    assert vol.iloc[-1] == pytest.approx(vol.iloc[0], rel=1e-12)
    # probes read the solved pressure, so they start at the first output after t = 0; at
    # (10, 2.5) under the trough it is near hydrostatic, ρ g (d - a - y) = 19.6 kPa, plus the
    # standing wave's upward acceleration there
    pr = r.probes
    assert list(pr.index) == pytest.approx(list(g.index[1:]))
    assert pr["p_x10_y2.5"].iloc[0] == pytest.approx(1000 * 9.81 * (5.0 - 0.5 - 2.5), rel=0.2)


def test_fields_and_particles_nearest_time(run_dir):
    r = wavetank.open_run(run_dir)
    assert list(r.field_times) == pytest.approx([0.0, 0.25, 0.5])
    assert list(r.particle_times) == pytest.approx(list(r.field_times))   # one time axis
    m = r.fields(0.3)
    assert m.field_data["TimeValue"][0] == pytest.approx(0.25)
    assert m.cells[0].data.shape == (400, 3) and m.point_data["pressure"].shape == (231,)
    assert np.isfinite(m.point_data["pressure"]).all()
    # the initial snapshot has no solved pressure (NaN) but the particles' density
    m0 = r.fields(0.0)
    assert np.isnan(m0.point_data["pressure"]).all()
    rho = m0.cell_data["density"][0]
    assert rho.min() == pytest.approx(1.0, rel=0.01) and rho.max() == pytest.approx(1000.0, rel=0.01)
    p = r.particles(10.0)                      # past the end: the last snapshot
    assert p.field_data["TimeValue"][0] == pytest.approx(0.5)
    assert set(np.unique(p.point_data["phase"])) == {0, 1}


def test_bad_folder_names_the_problem(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a folder"):
        wavetank.open_run(tmp_path / "nope")
    with pytest.raises(FileNotFoundError, match="case.toml"):
        wavetank.open_run(tmp_path)


def test_partial_last_row_is_dropped(tmp_path, run_dir):
    import shutil
    d = tmp_path / "cut"
    shutil.copytree(run_dir, d)
    text = (d / "gauges.csv").read_text()
    (d / "gauges.csv").write_text(text + "0.525,0.1,0.")      # a killed run's half row
    g = wavetank.open_run(d).gauges
    assert g.index[-1] == pytest.approx(0.5)


def test_import_leaves_blas_threads_alone():
    import os
    import subprocess
    import sys
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS",
                                                            "MKL_NUM_THREADS")}
    code = "import os, wavetank; print(os.environ.get('OPENBLAS_NUM_THREADS'))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.strip()
    assert out == "None"
