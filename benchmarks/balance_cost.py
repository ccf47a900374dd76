#!/usr/bin/env python
"""Cost of a step with solver.balance = "hydrostatic" against the paper's step (issue #28).

    python benchmarks/balance_cost.py [--case CASE] [--steps 100] [--reps 3]

Builds the case (the built-in default without --case: 1600 cells, 80 000 particles) with
``solver.balance = "none"`` and ``"hydrostatic"``, takes ``--warmup`` steps, times ``--steps``
steps at the case's Δt, interleaved ``--reps`` times, each variant keeping its least time per
step. Writes the ``balance_cost`` entry of ``benchmarks/results/bench.json`` (other entries
kept): ms per step, the ratio and each phase's ms (``balance`` is the hydrostatic part).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "validation"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from wavetank import load_case  # noqa: E402
from wavetank.build import build_model  # noqa: E402
from step_cost import run_settings, store_entry, time_steps  # noqa: E402

VARIANTS = {"none": ["solver.balance=none"], "hydrostatic": ["solver.balance=hydrostatic"]}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default=None)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--warmup", type=int, default=10)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--bench", default=str(ROOT / "benchmarks" / "results" / "bench.json"))
    args = ap.parse_args(argv)
    load_before = os.getloadavg()
    best: dict[str, tuple[float, dict]] = {}
    for rep in range(args.reps):
        for name, over in VARIANTS.items():
            case = load_case(args.case, over + args.overrides)
            per_step, phases = time_steps(build_model(case), case.time.dt, args.steps,
                                          args.warmup)
            print(f"rep {rep}  {name:12s} {1000 * per_step:7.2f} ms/step", flush=True)
            if name not in best or per_step < best[name][0]:
                best[name] = (per_step, phases)
    base = best["none"][0]
    args.case = args.case or "src/wavetank/default_case.toml"
    result = {**run_settings(args, load_before),
              "variants": {name: {"overrides": VARIANTS[name], "ms_per_step": 1000.0 * t,
                                  "ratio_to_none": t / base,
                                  "phases_ms": {k: round(v, 3) for k, v in ph.items()}}
                           for name, (t, ph) in best.items()}}
    for name, r in result["variants"].items():
        print(f"{name:12s} {r['ms_per_step']:8.2f} ms {r['ratio_to_none']:6.3f}×")
    store_entry(args.bench, "balance_cost", result)
    return result


if __name__ == "__main__":
    main()
