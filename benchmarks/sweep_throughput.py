"""Throughput of a sweep: N runs of the built-in default case one after another on all cores
(numba threads = cores) against the same N runs through ``wavetank sweep``'s local executor
(the cores split between runs), in one run of this script. Writes
``benchmarks/results/sweep.json``.

    python benchmarks/sweep_throughput.py            # 8 runs of the default case (15 s each)
    python benchmarks/sweep_throughput.py --runs 4 --end 3   # a shorter look

One untimed run first fills numba's cache, so neither side pays for compiling.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _run(cmd, env):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--end", type=float, default=None, help="time.end of each run (default: "
                    "the default case's 15 s)")
    ap.add_argument("--out", default=str(HERE / "results" / "sweep.json"))
    a = ap.parse_args(argv)
    cores = os.cpu_count() or 1
    work = Path(tempfile.mkdtemp(prefix="wavetank-sweep-bench-"))
    sets = ["--set", f"time.end={a.end}"] if a.end else []
    wt = [sys.executable, "-m", "wavetank.cli"]
    env = dict(os.environ, NUMBA_NUM_THREADS=str(cores))
    _run(wt + ["run", "--no-progress", "--out", str(work / "warm")] + sets, env)

    serial = [_run(wt + ["run", "--no-progress", "--out", str(work / f"serial{i}")] + sets, env)
              for i in range(a.runs)]
    names = ", ".join(f'"r{i}"' for i in range(a.runs))
    end = f'"time.end" = {a.end}\n' if a.end else ""
    (work / "bench.toml").write_text(f"[set]\n{end}\n[axes]\n\"run.name\" = [{names}]\n")
    workers = min(cores, a.runs)
    t_sweep = _run(wt + ["sweep", str(work / "bench.toml"), "--out", str(work / "sweep"),
                         "--workers", str(workers), "--threads", str(max(1, cores // workers)),
                         "--no-progress"], env)
    res = {"machine": platform.node(), "cores": cores, "runs": a.runs,
           "time_end": a.end or 15.0, "serial_threads_per_run": cores,
           "sweep_workers": workers, "sweep_threads_per_run": max(1, cores // workers),
           "serial_seconds": sum(serial), "serial_each": serial, "sweep_seconds": t_sweep,
           "ratio_sweep_over_serial": t_sweep / sum(serial),
           "when": time.strftime("%Y-%m-%d %H:%M:%S")}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=2) + "\n")
    print(json.dumps(res, indent=2))
    return res


if __name__ == "__main__":
    main()
