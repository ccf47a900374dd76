"""Parameter studies: expansion and validation of a sweep file, a 4-point sweep on a Dask
LocalCluster, a failing point beside good ones, a killed sweep resumed, and the statistics."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wavetank.sweep import SweepError, load_sweep, richardson, run_sweep, seed_statistics
from wavetank.sweep.spec import folder_names

# the built-in default case made tiny: 10 x 5 cells, 800 particles, 0.005 s steps
TINY = {"mesh.nx": 10, "mesh.ny": 5, "particles.spacing": 0.25,
        "output.fields_interval": 1.0, "output.particles_interval": 1.0}


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _sweep_file(tmp_path, axes: str, end: float = 0.1, extra: str = "", collect=None) -> Path:
    sets = "\n".join(f'"{k}" = {v}' for k, v in {**TINY, "time.end": end}.items())
    collect = collect or ["period_theory", "volume_drift"]
    return _write(tmp_path / "study.toml", f"collect = {json.dumps(collect)}\n{extra}\n"
                  f"[set]\n{sets}\n\n[axes]\n{axes}\n")


def test_product_zip_range_linspace_and_names(tmp_path):
    f = _sweep_file(tmp_path, '"initial.amplitude" = {linspace = [0.1, 0.3, 3]}\n'
                    '"mesh.ny" = {range = [4, 5]}')
    sw = load_sweep(f)
    assert len(sw.points) == 6
    assert [p.params["initial.amplitude"] for p in sw.points[::2]] == pytest.approx([0.1, 0.2, 0.3])
    assert sw.points[0].name == "amplitude0.1_ny4"
    assert sw.out == Path("sweeps") / "study"
    assert "initial.amplitude=0.1" in sw.points[0].overrides
    z = _write(tmp_path / "z.toml", 'combine = "zip"\n[axes]\n"initial.amplitude" = [0.1, 0.2]\n'
               '"time.end" = [1.0, 2.0]\n')
    assert [p.params for p in load_sweep(z).points] == [
        {"initial.amplitude": 0.1, "time.end": 1.0}, {"initial.amplitude": 0.2, "time.end": 2.0}]
    bad = _write(tmp_path / "b.toml", 'combine = "zip"\n[axes]\n"initial.amplitude" = [0.1]\n'
                 '"time.end" = [1.0, 2.0]\n')
    with pytest.raises(SweepError, match="one length"):
        load_sweep(bad)
    # last parts that collide keep the whole key; equal names get apart
    assert folder_names(["a.x", "b.x"], [{"a.x": 1, "b.x": 2}]) == ["a-x1_b-x2"]
    assert folder_names(["a"], [{"a": "p q"}, {"a": "p/q"}]) == ["ap-q", "ap-q__2"]


def test_every_point_validated_before_any_run(tmp_path):
    f = _sweep_file(tmp_path, '"mesh.nx" = [10, -3]')
    with pytest.raises(SweepError) as err:
        load_sweep(f)
    msg = str(err.value)
    assert "point 1" in msg and "mesh.nx = -3" in msg and "mesh.nx" in msg.split(":", 1)[1]
    assert not (tmp_path / "sweeps").exists()
    with pytest.raises(SweepError, match="axis 'time.end'"):
        load_sweep(_write(tmp_path / "r.toml", '[axes]\n"time.end" = {range = [3, 1]}\n'))
    with pytest.raises(SweepError, match="unknown|Extra|extra"):
        load_sweep(_write(tmp_path / "k.toml", 'colect = []\n[axes]\n"time.end" = [1.0]\n'))


def test_four_points_on_a_local_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    f = _sweep_file(tmp_path, '"initial.amplitude" = [0.2, 0.4]\n"fluid.rho_air" = [1.0, 2.0]')
    sw = load_sweep(f, out=str(tmp_path / "out"))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        df = run_sweep(sw, scheduler=cluster.scheduler_address, threads=1, progress=False)
    assert len(df) == 4 and (df["status"] == "completed").all(), df[["name", "status", "reason"]]
    assert set(df.columns) >= {"initial.amplitude", "fluid.rho_air", "wall_seconds",
                               "period_theory", "volume_drift"}
    for _, row in df.iterrows():
        case = tomllib.loads((Path(row["folder"]) / "case.toml").read_text())
        assert case["initial"]["amplitude"] == row["initial.amplitude"]
        assert case["fluid"]["rho_air"] == row["fluid.rho_air"]
        # the collected figure is the run's own (linear theory of its depth, not a constant)
        summ = json.loads((Path(row["folder"]) / "summary.json").read_text())
        assert row["period_theory"] == pytest.approx(summ["period_theory"])
    table = pd.read_csv(tmp_path / "out" / "results.csv")
    assert len(table) == 4
    if (tmp_path / "out" / "results.parquet").exists():
        assert len(pd.read_parquet(tmp_path / "out" / "results.parquet")) == 4
    with pytest.raises(SweepError, match="--resume"):            # the folder is a sweep's now
        run_sweep(sw, progress=False)


def test_a_failing_point_does_not_stop_the_others(tmp_path):
    # max_speed = 1e-9 m/s: the guard stops that run at its first check (status failed)
    f = _sweep_file(tmp_path, '"guard.max_speed" = [1e3, 1e-9, 1e3]\n"initial.amplitude" = '
                    '[0.2, 0.3, 0.4]', extra='combine = "zip"')
    df = run_sweep(load_sweep(f, out=str(tmp_path / "out")), workers=2, threads=1,
                   progress=False)
    assert df["status"].tolist() == ["completed", "failed", "completed"]
    assert "speed" in df.loc[1, "reason"]


def test_killed_sweep_resumes_without_losing_or_repeating_runs(tmp_path):
    f = _sweep_file(tmp_path, '"initial.amplitude" = [0.2, 0.3, 0.4]', end=4.0,
                    extra="workers = 1\nthreads = 1")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "wavetank.cli", "sweep", str(f), "--out", str(out),
           "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    ckpts = out / "amplitude0.3" / "checkpoints"
    while time.time() < deadline:        # kill once the first point is done, the second going
        if (out / "amplitude0.2" / "summary.json").exists() and ckpts.exists() \
                and any(ckpts.glob("ckpt_*.npz")):
            break
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail("the sweep did not reach its second point in time")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    first = out / "amplitude0.2" / "summary.json"
    stamp = first.stat().st_mtime_ns
    # the child of the killed sweep is told to stop (SIGTERM) and writes its summary
    deadline = time.time() + 120
    while time.time() < deadline and not (out / "amplitude0.3" / "summary.json").exists():
        time.sleep(0.2)
    second = json.loads((out / "amplitude0.3" / "summary.json").read_text())["status"]
    assert second == "interrupted"
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    df = pd.read_csv(out / "results.csv")
    assert df["status"].tolist() == ["completed"] * 3
    assert first.stat().st_mtime_ns == stamp                      # not run again
    log = (out / "logs" / "amplitude0.3.log").read_text()
    assert "--restart" in log                                     # continued, not restarted
    assert (out / "logs" / "amplitude0.2.log").read_text().count("$ ") == 1
    e = pd.read_csv(out / "amplitude0.3" / "energy.csv", comment="#")
    assert e["t"].is_monotonic_increasing and e["t"].iloc[-1] == pytest.approx(4.0)


def test_seed_statistics_and_richardson():
    df = pd.DataFrame({"status": ["completed"] * 4 + ["failed"], "hs": [1.0, 2.0, 3.0, 4.0, 99.0],
                       "tp": [1, 1, 2, 2, 2]})
    s = seed_statistics(df, ["hs"])
    assert s.loc[0, "hs_mean"] == pytest.approx(2.5) and s.loc[0, "hs_count"] == 4
    assert s.loc[0, "hs_std"] == pytest.approx(np.std([1, 2, 3, 4], ddof=1))
    # t(0.975, 3) = 3.182446
    assert s.loc[0, "hs_ci95"] == pytest.approx(3.182446 * s.loc[0, "hs_std"] / 2, rel=1e-5)
    g = seed_statistics(df, ["hs"], by=["tp"])
    assert g["hs_mean"].tolist() == pytest.approx([1.5, 3.5])
    # f = 2 + 0.7 h^2 on a ladder of ratio 2 and on uneven ratios: order 2, limit 2
    for h in ([0.1, 0.2, 0.4], [0.1, 0.15, 0.4], [0.05, 0.1, 0.2, 0.4]):
        f = [2.0 + 0.7 * x ** 2 for x in h]
        r = richardson(h, f)
        assert r.order == pytest.approx(2.0, rel=1e-6)
        assert r.extrapolated == pytest.approx(2.0, rel=1e-9)
    r = richardson([0.1, 0.2, 0.4], [2.007, 2.028, 2.112])
    assert r.gci_fine == pytest.approx(1.25 * (0.021 / 2.007) / 3, rel=1e-6)
    with pytest.raises(ValueError, match="monotonically"):
        richardson([0.1, 0.2, 0.4], [1.0, 1.2, 1.1])


def test_the_example_sweep_file_is_valid():
    sw = load_sweep(Path(__file__).resolve().parents[1] / "examples" / "sweep_amplitude.toml")
    assert len(sw.points) == 6
    assert {p.name for p in sw.points} >= {"amplitude0.1_rho_air1", "amplitude0.5_rho_air1.2"}
