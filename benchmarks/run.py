#!/usr/bin/env python
"""Benchmark harness for wavetank (issue #4): step cost per particle, threads, memory, JIT start-up,
and the memory-bandwidth floor, all measured in the same run.

Usage::

    python benchmarks/run.py [--sizes 1e4,1e5,5e5,2e6,8e6] [--threads 1,2] [--steps N]
                             [--warmup W] [--out benchmarks/results/bench.json] [--quick]

What it does
------------
* **Model.** The standing wave of Maljaars et al. (2017), Table 1 (``cases/standing_wave.toml``:
  20 m × 10 m, 80 × 40 cells × 2 triangles, spacing 0.02 m = 500 000 particles, ≈ 78 particles per
  cell). For a target count N the particle spacing is scaled by sqrt(N_case / N) and the mesh
  (``mesh.nx``, ``mesh.ny``) by sqrt(N / N_case), rounded, so the particles per cell stay ≈ 78.
* **One subprocess per size** (``--_worker``), so the peak RSS is per size. The worker first builds
  a tiny model and steps it once (kernels compiled or loaded from numba's cache, not counted), then
  builds the model, and for each thread count (``wavetank.jit.set_threads``) runs ``--warmup``
  steps, clears ``model.timer.seconds`` and times ``--steps`` steps of ``model.step(0.001)``.
  Finally it writes one particle VTU snapshot (``wavetank.output.vtk.write_particle_snapshot``)
  into a temp dir: the ``output`` phase.
* **Locate** is not a phase of its own: the RK3 walk in ``advect`` relocates every particle (each
  stage point is located by walking from the previous cell), so locate time is inside ``advect``.
* **Memory.** Linux only: ``/proc/self/status`` VmRSS/VmHWM; VmHWM is reset by writing ``5`` to
  ``/proc/self/clear_refs`` (where that fails the peak may include earlier transients; the JSON
  says ``hwm_reset``). Growth is counted from VmRSS just before ``build_model``.
* **JIT start-up.** Subprocesses that time ``import wavetank`` + building a tiny model (800
  particles) + 1 step, with ``NUMBA_CACHE_DIR`` set to a fresh empty temp dir (cold), then again
  with the same dir (warm). They also list every numba dispatcher in ``wavetank.*`` and whether it
  has an on-disk cache (``cache=True``) and the cache hits/misses.
* **Hardware floor.** A STREAM triad ``a[i] = b[i] + s*c[i]`` in numba (``parallel=True``,
  ``prange``) at each thread count, on three float64 arrays of at least 80 MB each and together
  at least 4 × the last-level cache from sysfs (this VM reports a 480 MiB L3, so 3 × 671 MB; with
  3 × 80 MB the 2-thread triad ran from L3 at ~2× DRAM speed), best of ``TRIAD_REPS`` runs
  (measured before and after the sizes; the best of both is used). ``--quick`` uses 3 × 80 MB. Bandwidth
  counts 3 × 8 bytes per element (STREAM's convention). Write-allocate is **not** counted: a
  cache that reads ``a``'s lines before writing them moves 4 × 8 bytes, so the bus moved
  ``4/3 ×`` the reported figure (``gbs_with_write_allocate``).
* **Bytes-per-step model** (the least traffic one step must move for the particle state, each
  array touched once per step)::

      position  read + write  2 float64   32 B
      velocity  read + write  2 float64   32 B
      density   read          1 float64    8 B
      phase     read          1 int8       1 B
      cell      read + write  1 int64     16 B      (Particles.cell is int64)
      --------------------------------------------
                                          89 B per particle per step

  ``floor_ns_per_particle_step = 89 / bandwidth[GB/s]`` and
  ``ratio_to_floor = measured ns_per_particle_step / floor_ns_per_particle_step``.
  (The mesh fields are small enough to stay in cache at ≈ 78 particles per cell and are left out.)

JSON (``--out``; all times in seconds unless the key says ns; "ns_per_particle_step" is the wall
time divided by particles × steps)
-----------------------------------------------------------------------------------------------
``schema``              "wavetank-bench/1"
``date``                ISO 8601 local time of the run
``command``             the argv
``machine``             ``cpu_model`` (/proc/cpuinfo), ``logical_cpus``, ``numba_max_threads``,
                        ``numba_version``, ``numba_threading_layer``, ``numpy_version``,
                        ``python``, ``platform``
``settings``            ``case``, ``sizes``, ``threads``, ``steps``, ``warmup_steps``, ``dt``, ``quick``
``floor``               ``bytes_per_particle_step`` (89), ``bytes_model`` (array → bytes),
                        ``triad``: ``array_bytes`` (each), ``arrays`` (3), ``reps``, ``llc_bytes``,
                        ``arrays_exceed_4x_llc``, ``bytes_counted_per_element`` (24),
                        ``write_allocate_counted`` (false), ``threads`` → {"1": {``gbs``,
                        ``gbs_with_write_allocate``, ``best_s``, ``runs_gbs``}, ...}
``runs``                one object per size:
  ``target``, ``particles``, ``cells``, ``nx``, ``ny``, ``spacing``, ``particles_per_cell``,
  ``build_s``, ``state_bytes_per_particle`` (nbytes of the particle arrays / n),
  ``memory``: ``rss_before_build_bytes``, ``resident_bytes_per_particle`` (RSS after build),
             ``build_peak_bytes_per_particle``, ``step_peak_bytes_per_particle``,
             ``peak_rss_bytes_per_particle`` (max of the two; all growth over the RSS before build),
             ``hwm_reset``,
  ``output``: ``seconds``, ``ns_per_particle``, ``file_bytes``,
  ``threads`` → {"1": {``effective_threads``, ``steps``, ``step_s`` (mean wall per step),
             ``ns_per_particle_step``, ``phases_ns_per_particle_step`` (phase → ns; only phases
             that ran), ``other_ns_per_particle_step`` (wall − Σ phases), ``phases_not_run``,
             ``floor_ns_per_particle_step``, ``ratio_to_floor``, ``own_cpu_cores`` (this
             process's CPU time / wall during the timed steps), ``foreign_cpu_cores`` (CPU time
             of *other* processes / wall, from /proc/stat over the timed steps or at least 0.5 s
             from their start: > ~0.2 means the machine was shared and the figures, above all
             the 2-thread ones, are disturbed)}, ...},
  ``speedup_vs_1_thread`` → {"2": t(1 thread) / t(2 threads)}   (when 1 is among the threads)
``jit_startup``         ``cold`` / ``warm``: ``process_s`` (whole subprocess, from the parent),
                        ``import_s``, ``build_s``, ``step_s``, ``in_process_s``, ``cache_hits``,
                        ``cache_misses``; ``kernels`` (name → cache class), ``uncached_kernels``,
                        ``all_kernels_cached``; in ``--quick`` mode only ``warm`` with the default
                        cache dir (``cache_dir`` "default", not emptied) is run
``max_foreign_cpu_cores`` the largest ``foreign_cpu_cores`` of all runs
``notes``               list of remarks (locate inside advect, write-allocate, ...; a
                        "SHARED MACHINE" note when ``max_foreign_cpu_cores`` > 0.2)
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "cases" / "standing_wave.toml"
DEFAULT_OUT = ROOT / "benchmarks" / "results" / "bench.json"
DT = 0.001
PHASES = ("to_mesh", "pressure", "projection", "to_particles", "move_mesh", "advect", "reseed")
TINY = ["particles.spacing=0.5", "mesh.nx=4", "mesh.ny=2"]   # 40 × 20 = 800 particles
TRIAD_N = 10_000_000          # float64 per array: 80 MB, three arrays
TRIAD_REPS = 10
LOAD_WINDOW_S = 0.5           # least window for the foreign-load sample (/proc/stat ticks)
BYTES_MODEL = {               # least bytes per particle per step (see the docstring)
    "pos_read_write": 2 * 2 * 8,
    "vel_read_write": 2 * 2 * 8,
    "rho_read": 8,
    "phase_read": 1,
    "cell_read_write": 2 * 8,
}
BYTES_PER_PARTICLE_STEP = sum(BYTES_MODEL.values())   # 89


# ------------------------------------------------------------------------------ helpers
def _proc_status() -> dict[str, int]:
    """VmRSS / VmHWM of this process in bytes (empty off Linux)."""
    out = {}
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(("VmRSS:", "VmHWM:")):
                    k, v = line.split(":", 1)
                    out[k] = int(v.split()[0]) * 1024
    except OSError:
        pass
    return out


def _reset_hwm() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _cpu_busy_s() -> float:
    """System-wide busy CPU seconds so far (all cores, /proc/stat), or NaN off Linux."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return float("nan")
    idle = v[3] + (v[4] if len(v) > 4 else 0)             # idle + iowait
    return (sum(v[:8]) - idle) / os.sysconf("SC_CLK_TCK")  # user..steal, no guest (in user)


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _llc_bytes() -> int:
    """Size of the last-level cache of cpu0 (bytes; 0 if unknown), from sysfs."""
    best_level, size = -1, 0
    base = Path("/sys/devices/system/cpu/cpu0/cache")
    for d in base.glob("index*"):
        try:
            level = int((d / "level").read_text())
            if (d / "type").read_text().strip() == "Instruction":
                continue
            txt = (d / "size").read_text().strip().upper()
        except (OSError, ValueError):
            continue
        mult = {"K": 1024, "M": 1024 ** 2, "G": 1024 ** 3}.get(txt[-1:], 1)
        val = int(txt[:-1] if txt[-1:] in "KMG" else txt) * mult
        if level > best_level:
            best_level, size = level, val
    return size


def triad_elements(quick: bool) -> int:
    """float64 per triad array: at least TRIAD_N (80 MB), and the three arrays together at least
    4 × the last-level cache (a VM may report a big L3: 480 MiB here) unless ``quick``."""
    if quick:
        return TRIAD_N
    return max(TRIAD_N, math.ceil(4 * _llc_bytes() / 24))


def _parse_sizes(text: str) -> list[int]:
    return [int(round(float(s))) for s in text.split(",") if s.strip()]


def _parse_ints(text: str) -> list[int]:
    return [int(s) for s in text.split(",") if s.strip()]


def size_overrides(target: int, case_path: Path = CASE) -> tuple[list[str], dict]:
    """Overrides that scale the case's spacing and mesh to ``target`` particles."""
    from wavetank.case import load_case

    case = load_case(case_path)
    L, H, s0 = case.domain.length, case.domain.height, case.particles.spacing
    n0 = round(L / s0) * round(H / s0)
    f = math.sqrt(target / n0)
    s = s0 / f
    nx = max(1, round(case.mesh.nx * f))
    ny = max(1, round(case.mesh.ny * f))
    return ([f"particles.spacing={s!r}", f"mesh.nx={nx}", f"mesh.ny={ny}"],
            {"spacing": s, "nx": nx, "ny": ny})


# ------------------------------------------------------------------------------ STREAM triad
def measure_triad(threads: list[int], n: int = TRIAD_N, reps: int = TRIAD_REPS) -> dict:
    """Best-of-``reps`` triad bandwidth (GB/s, 24 bytes per element) per thread count."""
    import numba
    import numpy as np

    @numba.njit(parallel=True, cache=False)
    def fill(a, v):
        for i in numba.prange(a.size):
            a[i] = v

    @numba.njit(parallel=True, cache=False)
    def triad(a, b, c, s):
        for i in numba.prange(a.size):
            a[i] = b[i] + s * c[i]

    a, b, c = np.empty(n), np.empty(n), np.empty(n)
    old = numba.get_num_threads()
    res = {}
    try:
        for th in threads:
            eff = max(1, min(th, numba.config.NUMBA_NUM_THREADS))
            numba.set_num_threads(eff)
            fill(a, 0.0), fill(b, 1.0), fill(c, 2.0)      # first touch by the same threads
            triad(a, b, c, 3.0)                            # compile / warm
            times = []
            for _ in range(reps):
                t0 = time.perf_counter()
                triad(a, b, c, 3.0)
                times.append(time.perf_counter() - t0)
            best = min(times)
            res[str(th)] = {"effective_threads": eff, "best_s": best,
                            "gbs": 24 * n / best / 1e9,
                            "gbs_with_write_allocate": 32 * n / best / 1e9,
                            "runs_gbs": [24 * n / t / 1e9 for t in times]}
        assert float(a[0]) == 7.0 and float(a[-1]) == 7.0
    finally:
        numba.set_num_threads(old)
    return res


# ------------------------------------------------------------------------------ one size (worker)
def run_size(target: int, threads: list[int], steps: int, warmup: int,
             case_path: Path = CASE) -> dict:
    """Build, step and time one size in this process (meant to run in a fresh subprocess)."""
    import gc

    from wavetank.build import build_model
    from wavetank.case import load_case
    from wavetank.jit import set_threads
    from wavetank.output.vtk import PvdSeries, write_particle_snapshot

    # compile / load the kernels on a tiny model first, so neither time nor memory counts them
    tiny = build_model(load_case(case_path, TINY))
    tiny.step(DT)
    del tiny
    gc.collect()

    overrides, geom = size_overrides(target, case_path)
    case = load_case(case_path, overrides)
    hwm_reset = _reset_hwm()
    rss0 = _proc_status().get("VmRSS", 0)
    t0 = time.perf_counter()
    model = build_model(case)
    build_s = time.perf_counter() - t0
    st = _proc_status()
    hwm_build, rss_built = st.get("VmHWM", 0), st.get("VmRSS", 0)
    p = model.particles
    n = int(p.n)
    state_bytes = sum(getattr(p, k).nbytes for k in ("pos", "vel", "rho", "phase", "cell"))
    hwm_reset &= _reset_hwm()

    per_thread = {}
    for th in threads:
        eff = set_threads(th)
        for _ in range(warmup):
            model.step(DT)
        model.timer.seconds.clear()
        n_start = int(model.particles.n)
        busy0, own0 = _cpu_busy_s(), time.process_time()
        t0 = time.perf_counter()
        for _ in range(steps):
            model.step(DT)
        wall = time.perf_counter() - t0
        own = time.process_time() - own0
        # /proc/stat counts in clock ticks (10 ms): sample the other processes' load over at
        # least LOAD_WINDOW_S, idling after a short timed loop (the idle adds nothing of ours)
        if wall < LOAD_WINDOW_S:
            time.sleep(LOAD_WINDOW_S - wall)
        window = time.perf_counter() - t0
        own_window = time.process_time() - own0
        foreign = min(float(os.cpu_count() or 1),
                      max(0.0, (_cpu_busy_s() - busy0 - own_window) / window))
        secs = dict(model.timer.seconds)
        ps = n_start * steps
        phases = {k: secs[k] / ps * 1e9 for k in PHASES if k in secs}
        per_thread[str(th)] = {
            "effective_threads": eff, "steps": steps, "step_s": wall / steps,
            "ns_per_particle_step": wall / ps * 1e9,
            "phases_ns_per_particle_step": phases,
            "other_ns_per_particle_step": (wall - sum(secs.values())) / ps * 1e9,
            "phases_not_run": [k for k in PHASES if k not in secs],
            "own_cpu_cores": own / wall,
            "foreign_cpu_cores": foreign,
        }
    model.check_finite()
    hwm_step = _proc_status().get("VmHWM", 0)

    with tempfile.TemporaryDirectory(prefix="wavetank-bench-") as tmp:
        series = PvdSeries(tmp, "particles")
        p = model.particles
        t0 = time.perf_counter()
        path = write_particle_snapshot(series, model.time, p.pos, p.vel, p.phase)
        out_s = time.perf_counter() - t0
        file_bytes = os.path.getsize(path)

    cells = int(model.mesh.n_cells)
    return {
        "target": target, "particles": n, "cells": cells, "nx": geom["nx"], "ny": geom["ny"],
        "spacing": geom["spacing"], "particles_per_cell": n / cells, "build_s": build_s,
        "state_bytes_per_particle": state_bytes / n,
        "memory": {
            "rss_before_build_bytes": rss0,
            "resident_bytes_per_particle": (rss_built - rss0) / n,
            "build_peak_bytes_per_particle": (hwm_build - rss0) / n,
            "step_peak_bytes_per_particle": (hwm_step - rss0) / n,
            "peak_rss_bytes_per_particle": (max(hwm_build, hwm_step) - rss0) / n,
            "hwm_reset": bool(hwm_reset),
        },
        "output": {"seconds": out_s, "ns_per_particle": out_s / n * 1e9, "file_bytes": file_bytes},
        "threads": per_thread,
    }


def _spawn_size(target, threads, steps, warmup, case_path) -> dict:
    with tempfile.TemporaryDirectory(prefix="wavetank-bench-") as tmp:
        out = Path(tmp) / "size.json"
        cmd = [sys.executable, str(Path(__file__).resolve()), "--_worker", str(target),
               "--threads", ",".join(map(str, threads)), "--steps", str(steps),
               "--warmup", str(warmup), "--case", str(case_path), "--out", str(out)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0 or not out.exists():
            raise RuntimeError(f"size {target} failed (rc {r.returncode}):\n{r.stderr[-4000:]}")
        return json.loads(out.read_text())


# ------------------------------------------------------------------------------ JIT start-up
_STARTUP_CODE = r"""
import json, sys, time
t0 = time.perf_counter()
import wavetank
t1 = time.perf_counter()
from wavetank.build import build_model
from wavetank.case import load_case
m = build_model(load_case(sys.argv[1], sys.argv[2:]))
t2 = time.perf_counter()
m.step(0.001)
t3 = time.perf_counter()
from numba.core.dispatcher import Dispatcher
kernels, hits, misses = {}, 0, 0
for name, mod in sorted(sys.modules.items()):
    if not name.startswith("wavetank"):
        continue
    for attr, obj in sorted(vars(mod).items()):
        if isinstance(obj, Dispatcher) and getattr(obj, "__module__", "") == name:
            kernels[f"{name}.{attr}"] = type(obj._cache).__name__
            hits += sum(obj.stats.cache_hits.values())
            misses += sum(obj.stats.cache_misses.values())
print("BENCH-JSON " + json.dumps({"import_s": t1 - t0, "build_s": t2 - t1, "step_s": t3 - t2,
      "in_process_s": t3 - t0, "cache_hits": hits, "cache_misses": misses, "kernels": kernels}))
"""


def _startup_once(cache_dir: str | None, case_path: Path) -> dict:
    env = dict(os.environ)
    env.pop("NUMBA_DISABLE_JIT", None)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", _STARTUP_CODE, str(case_path), *TINY],
                       capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("BENCH-JSON ")]
    if r.returncode != 0 or not line:
        raise RuntimeError(f"start-up subprocess failed (rc {r.returncode}):\n{r.stderr[-4000:]}")
    d = json.loads(line[-1][len("BENCH-JSON "):])
    d["process_s"] = wall
    d["cache_dir"] = cache_dir or "default"
    if cache_dir is not None:
        d["cache_files"] = sum(len(f) for _, _, f in os.walk(cache_dir))
    return d


def measure_startup(case_path: Path, quick: bool) -> dict:
    res = {}
    if quick:
        res["warm"] = _startup_once(None, case_path)
        res["cold"] = None
    else:
        with tempfile.TemporaryDirectory(prefix="wavetank-numba-cache-") as cache:
            res["cold"] = _startup_once(cache, case_path)
            res["warm"] = _startup_once(cache, case_path)
    kernels = res["warm"].pop("kernels")
    if res["cold"] is not None:
        res["cold"].pop("kernels", None)
    res["kernels"] = kernels
    res["uncached_kernels"] = sorted(k for k, v in kernels.items() if v == "NullCache")
    res["all_kernels_cached"] = not res["uncached_kernels"]
    return res


# ------------------------------------------------------------------------------ report
def _fmt(x, w=8, p=1):
    return f"{x:{w}.{p}f}" if isinstance(x, (int, float)) and math.isfinite(x) else f"{'-':>{w}}"


def format_table(res: dict) -> str:
    L = []
    m = res["machine"]
    L.append(f"wavetank benchmark {res['date']}  {m['cpu_model']}, {m['logical_cpus']} logical "
             f"CPUs, numba {m['numba_version']} ({m['numba_threading_layer']})")
    fl = res["floor"]
    tri = ", ".join(f"{k} thr {v['gbs']:.2f} GB/s" for k, v in fl["triad"]["threads"].items())
    L.append(f"STREAM triad (3x8 B/element, write-allocate not counted): {tri}")
    L.append(f"floor model: {fl['bytes_per_particle_step']} B per particle-step "
             f"({', '.join(f'{k} {v}' for k, v in fl['bytes_model'].items())})")
    L.append("times in ns per particle-step; 'advect' includes locate (the RK3 walk relocates "
             "particles); other = step wall - sum of phases;\n"
             "busy = CPU cores used by other processes during the timed steps (shared machine)")
    cols = ["to_mesh", "pressure", "projection", "to_particles", "advect"]
    hdr = (f"{'target':>8} {'particles':>9} {'cells':>6} {'p/cell':>6} {'thr':>3} "
           f"{'total':>8} " + " ".join(f"{c[:8]:>8}" for c in cols) +
           f" {'other':>8} {'floor':>6} {'ratio':>6} {'speedup':>7} {'busy':>4}")
    L.append(hdr)
    L.append("-" * len(hdr))
    for r in res["runs"]:
        for th, t in r["threads"].items():
            ph = t["phases_ns_per_particle_step"]
            sp = r.get("speedup_vs_1_thread", {}).get(th)
            L.append(f"{r['target']:>8.0e} {r['particles']:>9d} {r['cells']:>6d} "
                     f"{r['particles_per_cell']:>6.1f} {th:>3} {_fmt(t['ns_per_particle_step'])} "
                     + " ".join(_fmt(ph.get(c)) for c in cols)
                     + f" {_fmt(t['other_ns_per_particle_step'])}"
                     f" {_fmt(t['floor_ns_per_particle_step'], 6, 2)}"
                     f" {_fmt(t['ratio_to_floor'], 6, 0)} {_fmt(sp, 7, 2) if sp else '':>7}"
                     f" {_fmt(t.get('foreign_cpu_cores'), 4, 1)}")
    L.append("")
    hdr2 = (f"{'target':>8} {'build s':>8} {'state B/p':>9} {'resid B/p':>9} {'build pk':>9} "
            f"{'step pk':>9} {'peak B/p':>9} {'output ns/p':>11}")
    L.append("memory (RSS growth over the RSS before build, bytes per particle) and output write")
    L.append(hdr2)
    L.append("-" * len(hdr2))
    for r in res["runs"]:
        mm = r["memory"]
        L.append(f"{r['target']:>8.0e} {_fmt(r['build_s'], 8, 2)} "
                 f"{_fmt(r['state_bytes_per_particle'], 9, 0)} "
                 f"{_fmt(mm['resident_bytes_per_particle'], 9, 0)} "
                 f"{_fmt(mm['build_peak_bytes_per_particle'], 9, 0)} "
                 f"{_fmt(mm['step_peak_bytes_per_particle'], 9, 0)} "
                 f"{_fmt(mm['peak_rss_bytes_per_particle'], 9, 0)} "
                 f"{_fmt(r['output']['ns_per_particle'], 11, 1)}")
    js = res["jit_startup"]
    L.append("")
    for k in ("cold", "warm"):
        d = js.get(k)
        if d:
            L.append(f"JIT start-up {k:4s} (cache {d['cache_dir']}): process {d['process_s']:.2f} s "
                     f"= import {d['import_s']:.2f} + build {d['build_s']:.2f} + "
                     f"1 step {d['step_s']:.2f} (+ interpreter); cache hits {d['cache_hits']}, "
                     f"misses {d['cache_misses']}")
    L.append(f"kernels with an on-disk cache: {len(js['kernels']) - len(js['uncached_kernels'])}"
             f"/{len(js['kernels'])}" + (f"; WITHOUT cache=True: {', '.join(js['uncached_kernels'])}"
                                         if js["uncached_kernels"] else " (all cache=True)"))
    return "\n".join(L)


# ------------------------------------------------------------------------------ main
def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1e4,1e5,5e5,2e6,8e6")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--out", default=str(DEFAULT_OUT))
    ap.add_argument("--case", default=str(CASE))
    ap.add_argument("--quick", action="store_true",
                    help="sizes 1e3,1e4, 2 steps, 1 warm-up, no cold-cache start-up")
    ap.add_argument("--_worker", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    threads = _parse_ints(args.threads)
    case_path = Path(args.case).resolve()

    if args._worker is not None:
        res = run_size(args._worker, threads, args.steps, args.warmup, case_path)
        Path(args.out).write_text(json.dumps(res))
        return res

    if args.quick:
        sizes, steps, warmup = [1000, 10_000], 2, 1
    else:
        sizes, steps, warmup = _parse_sizes(args.sizes), args.steps, args.warmup
    if steps < 1 or warmup < 0:
        ap.error("--steps must be >= 1 and --warmup >= 0")

    import numba
    import numpy as np

    load_start = list(os.getloadavg())
    triad_reps = 5 if args.quick else TRIAD_REPS
    triad_n = triad_elements(args.quick)
    llc = _llc_bytes()
    triad_a = measure_triad(threads, n=triad_n, reps=triad_reps)
    runs = []
    for n in sizes:
        print(f"[bench] size {n:.0e}: threads {threads}, {warmup} warm-up + {steps} steps ...",
              file=sys.stderr, flush=True)
        r = _spawn_size(n, threads, steps, warmup, case_path)
        runs.append(r)
    print("[bench] JIT start-up ...", file=sys.stderr, flush=True)
    startup = measure_startup(case_path, args.quick)
    triad_b = measure_triad(threads, n=triad_n, reps=triad_reps)
    triad = {}
    for th in triad_a:
        a, b = triad_a[th], triad_b[th]
        best = a if a["gbs"] >= b["gbs"] else b
        triad[th] = dict(best, runs_gbs=a["runs_gbs"] + b["runs_gbs"])

    for r in runs:
        for th, t in r["threads"].items():
            floor_ns = BYTES_PER_PARTICLE_STEP / triad[th]["gbs"]     # B / (B/ns)
            t["floor_ns_per_particle_step"] = floor_ns
            t["ratio_to_floor"] = t["ns_per_particle_step"] / floor_ns
        if "1" in r["threads"]:
            t1 = r["threads"]["1"]["ns_per_particle_step"]
            r["speedup_vs_1_thread"] = {th: t1 / t["ns_per_particle_step"]
                                        for th, t in r["threads"].items() if th != "1"}

    res = {
        "schema": "wavetank-bench/1",
        "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "command": [Path(sys.argv[0]).name, *(argv if argv is not None else sys.argv[1:])],
        "machine": {
            "cpu_model": _cpu_model(), "logical_cpus": os.cpu_count(),
            "numba_max_threads": numba.config.NUMBA_NUM_THREADS,
            "numba_version": numba.__version__,
            "numba_threading_layer": numba.threading_layer(),
            "numpy_version": np.__version__, "python": platform.python_version(),
            "platform": platform.platform(),
            "loadavg_start": load_start, "loadavg_end": list(os.getloadavg()),
        },
        "settings": {"case": str(case_path), "sizes": sizes, "threads": threads, "steps": steps,
                     "warmup_steps": warmup, "dt": DT, "quick": bool(args.quick)},
        "floor": {
            "bytes_per_particle_step": BYTES_PER_PARTICLE_STEP,
            "bytes_model": dict(BYTES_MODEL),
            "triad": {"array_bytes": triad_n * 8, "arrays": 3, "reps": 2 * triad_reps,
                      "llc_bytes": llc, "arrays_exceed_4x_llc": 3 * 8 * triad_n >= 4 * llc > 0,
                      "bytes_counted_per_element": 24, "write_allocate_counted": False,
                      "threads": triad},
        },
        "runs": runs,
        "jit_startup": startup,
        "notes": [
            "locate is inside 'advect': the RK3 walk relocates each particle (no separate phase)",
            "triad bandwidth counts 3 x 8 B per element; with write-allocate the bus moves 4/3 of it",
            "floor = 89 B per particle-step / triad bandwidth at the same thread count",
            "'output' is one particle VTU snapshot (meshio, binary) into a temp dir, serial",
            "the machine may be shared: timings are rough",
        ],
    }
    foreign = max((t["foreign_cpu_cores"] for r in runs for t in r["threads"].values()),
                  default=0.0)
    res["max_foreign_cpu_cores"] = foreign
    if foreign > 0.2:
        res["notes"].append(f"SHARED MACHINE: other processes used up to {foreign:.1f} CPU cores "
                            "during the timed steps; those figures (above all with 2 threads, "
                            "whose parallel regions then wait for a descheduled thread) are "
                            "disturbed: rerun on a quiet machine")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists():
        # keep what the other benchmark scripts store in the same file (time_to_solution.py,
        # step_cost.py): this run replaces only its own keys
        try:
            old = json.loads(out.read_text())
        except ValueError:
            old = {}
        res = {**{k: v for k, v in old.items() if k not in res}, **res}
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(format_table(res))
    for note in res["notes"]:
        if note.startswith("SHARED"):
            print("\nWARNING: " + note)
    print(f"\nwrote {out}")
    return res


if __name__ == "__main__":
    main()
