#!/usr/bin/env python
"""Cost of a step with mesh.diagonal = "switching" against the one-diagonal mesh (issue #8).

    python -m benchmarks.switching_cost [--case cases/regular_intermediate.toml] [--steps 150]

Builds the case (a piston flume: the mesh moves every step) with ``mesh.diagonal = "right"``
and with ``"switching"`` (``mesh.switch_steps`` 50 by default, so 150 steps hold three
switches), takes ``--warmup`` steps, times ``--steps`` steps at the case's Δt, interleaved
``--reps`` times, each variant keeping its least time per step. Writes the
``switching_cost`` entry of ``benchmarks/results/bench.json`` (other entries kept): ms per
step, the ratio, each phase's ms (``switch_mesh`` is the relocation at a switch, spread over
the steps) and the build time, which holds the second set of factorisations.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

from wavetank import load_case
from wavetank.build import build_model
from benchmarks.step_cost import run_settings, store_entry, time_steps

VARIANTS = {"right": ["mesh.diagonal=right"], "switching": ["mesh.diagonal=switching"]}


def time_variant(case_path: Path, over: list[str], steps: int, warmup: int):
    case = load_case(case_path, over)
    t0 = time.perf_counter()
    model = build_model(case)
    build = time.perf_counter() - t0
    per_step, phases = time_steps(model, case.time.dt, steps, warmup)
    return per_step, phases, build


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "regular_intermediate.toml"))
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--warmup", type=int, default=10)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--bench", default=str(ROOT / "benchmarks" / "results" / "bench.json"))
    args = ap.parse_args(argv)
    load_before = os.getloadavg()
    best: dict[str, tuple] = {}
    for rep in range(args.reps):
        for name, over in VARIANTS.items():
            r = time_variant(Path(args.case), over + args.overrides, args.steps, args.warmup)
            print(f"rep {rep}  {name:10s} {1000 * r[0]:8.2f} ms/step  build {r[2]:.1f} s",
                  flush=True)
            if name not in best or r[0] < best[name][0]:
                best[name] = r
    base = best["right"][0]
    result = {
        **run_settings(args, load_before),
        "variants": {name: {"overrides": VARIANTS[name], "ms_per_step": 1000.0 * t,
                            "ratio_to_right": t / base, "build_seconds": round(b, 2),
                            "phases_ms": {k: round(v, 3) for k, v in ph.items()}}
                     for name, (t, ph, b) in best.items()},
    }
    for name, r in result["variants"].items():
        print(f"{name:10s} {r['ms_per_step']:8.2f} ms/step  {r['ratio_to_right']:.3f} x right  "
              f"build {r['build_seconds']} s")
    store_entry(args.bench, "switching_cost", result)
    return result


if __name__ == "__main__":
    main()
