"""The ``wavetank`` command, run as a user would: a subprocess, exit codes, files, messages."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from wavetank.case import case_to_toml, load_case
from wavetank.output import read_csv_series

SCRIPT = Path(sys.executable).with_name("wavetank")
TINY = ["--set", "mesh.nx=8", "--set", "mesh.ny=4", "--set", "particles.spacing=0.25",
        "--set", "time.end=0.05", "--set", "time.dt=0.01", "--set", "output.plots=false"]
TIMEOUT = 600      # generous: the first run may compile the numba kernels on a busy machine


def wavetank(*args, cwd, module=False):
    cmd = ([sys.executable, "-m", "wavetank.cli"] if module or not SCRIPT.exists()
           else [str(SCRIPT)])
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run(cmd + list(args), cwd=cwd, capture_output=True, text=True,
                          timeout=TIMEOUT, env=env)


def assert_clean_failure(r, *must):
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    assert r.stderr.startswith("wavetank: "), r.stderr
    for s in must:
        assert s in r.stderr, (s, r.stderr)


# ---------------------------------------------------------------- bad input

@pytest.mark.parametrize("command", ["run", "show"])
def test_bad_override_exits_2_without_traceback(tmp_path, command):
    r = wavetank(command, "--set", "transfer.pic_fraction=1.5", cwd=tmp_path)
    assert_clean_failure(r, "transfer.pic_fraction", "1.5")
    assert not (tmp_path / "runs").exists()                 # nothing was started


def test_bad_case_file_exits_2_without_traceback(tmp_path):
    text = (Path(__file__).resolve().parents[1] / "cases" / "standing_wave.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("[mesh]", "[mesh]\nnxx = 3"))
    r = wavetank("run", str(bad), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert_clean_failure(r, "mesh.nxx", "bad.toml")
    assert not (tmp_path / "out").exists()


def test_analyse_refuses_a_folder_that_is_not_a_wave_train_run(tmp_path):
    from wavetank.cli import main

    assert main(["analyse", str(tmp_path)]) == 2                   # no case.toml there
    (tmp_path / "case.toml").write_text(case_to_toml(load_case(None)))
    (tmp_path / "gauges.csv").write_text("t,eta_x1\n0,0\n")
    assert main(["analyse", str(tmp_path)]) == 2                   # no wavemaker
    assert not (tmp_path / "wave_trains.json").exists()
    r = wavetank("analyse", str(tmp_path / "nowhere"), cwd=tmp_path)
    assert_clean_failure(r, "case.toml", "not found")


def test_missing_case_file_exits_2(tmp_path):
    r = wavetank("run", str(tmp_path / "nope.toml"), cwd=tmp_path, module=True)
    assert_clean_failure(r, "nope.toml", "does not exist")


def test_bad_set_syntax_exits_2(tmp_path):
    r = wavetank("show", "--set", "time.end", cwd=tmp_path)
    assert_clean_failure(r, "time.end", "KEY=VALUE")


# ---------------------------------------------------------------- show

def test_show_prints_the_resolved_case(tmp_path):
    r = wavetank("show", "--set", "time.end=2", "--set", "transfer.weighting=mass", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    shown = tomllib.loads(r.stdout)
    want = load_case(None, ["time.end=2", "transfer.weighting=mass"])
    assert r.stdout == case_to_toml(want)
    assert shown["time"]["end"] == 2.0 and shown["transfer"]["weighting"] == "mass"
    assert shown["solver"]["project_gradient"] is True         # defaults filled in
    assert list(tmp_path.iterdir()) == []                        # show writes nothing


# ---------------------------------------------------------------- a tiny real run

@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """The default case shrunk to 8 × 4 cells, 3200 particles, 5 steps; mesh snapshots every
    2 steps so that fields.pvd exists."""
    base = tmp_path_factory.mktemp("cli")
    out = base / "out"
    r = wavetank("run", "--out", str(out), "--no-progress", *TINY,
                 "--set", "output.fields_interval=0.02", cwd=base)
    return r, out, base


def test_tiny_run_exits_0_and_writes_its_outputs(tiny_run):
    r, out, base = tiny_run
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    for name in ("case.toml", "energy.csv", "gauges.csv", "summary.json", "fields.pvd",
                 "particles.pvd"):
        assert (out / name).is_file(), (name, sorted(p.name for p in out.iterdir()))
    assert not (base / "runs").exists()                          # --out was honoured
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed"
    assert summary["steps"] == 5
    assert summary["cells"] == 64 and summary["particles"] == 3200
    assert summary["t_end"] == pytest.approx(0.05, abs=1e-12)
    assert not any(out.glob("*.png"))                            # output.plots = false


def test_tiny_run_writes_the_resolved_case(tiny_run):
    _, out, _ = tiny_run
    written = load_case(out / "case.toml")
    assert written == load_case(None, TINY[1::2] + ["output.fields_interval=0.02"])
    assert (written.mesh.nx, written.mesh.ny, written.time.dt) == (8, 4, 0.01)


def test_tiny_run_time_series(tiny_run):
    _, out, _ = tiny_run
    cols, data = read_csv_series(out / "energy.csv")
    assert cols[0] == "t" and "total" in cols and "water_volume_m2" in cols
    assert data.shape[0] >= 2 and data[0, 0] == 0.0
    # a tank released from the cosine surface, 5 small steps: the total stays within 5% of 1
    total = data[:, cols.index("total")]
    assert abs(total[0] - 1.0) < 1e-12 and abs(total - 1.0).max() < 0.05
    gcols, gdata = read_csv_series(out / "gauges.csv")
    assert gcols[0] == "t" and gdata.shape[0] == data.shape[0]
    pvd = (out / "fields.pvd").read_text()
    assert "fields_00000.vtu" in pvd and (out / "fields_00000.vtu").is_file()


def test_tiny_run_with_default_intervals_writes_fields(tmp_path):
    r = wavetank("run", "--out", str(tmp_path / "o"), "--no-progress", *TINY, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "o" / "particles.pvd").is_file()
    assert (tmp_path / "o" / "fields.pvd").is_file()


def test_time_series_end_at_the_final_time(tiny_run):
    _, out, _ = tiny_run
    cols, data = read_csv_series(out / "energy.csv")
    assert data[-1, 0] == pytest.approx(0.05, abs=1e-12)


# ---------------------------------------------------------------- unusable output folder

def test_unwritable_output_folder_exits_2(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    target = blocker / "out"
    r = wavetank("run", "--out", str(target), "--no-progress", *TINY, cwd=tmp_path)
    assert_clean_failure(r, str(target), "cannot be written", "--out")
    assert blocker.read_text() == "not a folder"


def test_infinite_end_time_exits_2(tmp_path):
    r = wavetank("run", "--out", str(tmp_path / "o"), "--no-progress", *TINY,
                 "--set", "time.end=inf", cwd=tmp_path)
    assert_clean_failure(r, "time.end")
