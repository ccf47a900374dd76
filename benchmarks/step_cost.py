#!/usr/bin/env python
"""Cost of one time step per transfer, against the paper's (issue #5: "no more than 1.5× the
step cost of the paper's transfer").

    python -m benchmarks.step_cost [--steps 150] [--reps 3] [--case cases/standing_wave.toml]

Builds the model of the case (Table 1 by default: 80 × 40 × 2 cells, 500 000 particles) once
per variant of ``research/dissipation.py`` (the paper's scheme as printed; with particle
shifting; the adjoint transfer + shifting; adjoint XPIC + the ρ-weighted Eq. 12 + shifting),
takes ``--warmup`` steps, then times ``--steps`` steps at the case's Δt. The variants are
interleaved ``--reps`` times and each keeps its least time per step, so a burst of foreign load
on the shared machine inflates one repetition, not the ratio. The ratios are measured in this
one run. Writes the ``step_cost`` entry of ``benchmarks/results/bench.json`` (other entries
kept) with ms per step, the ratio to the paper's, each phase's ms (from the model's timer,
in the best repetition) and the load average before and after.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

from research.dissipation import VARIANTS
from wavetank import load_case
from wavetank.build import build_model
from wavetank.jit import get_threads
from wavetank.output.files import atomic_write_json

COMPARED = ["paper", "paper_shift", "adjoint_shift", "xpic_shift"]


def time_variant(case_path, over: list[str], steps: int, warmup: int) -> tuple[float, dict]:
    """Build the case (a path, or None: the built-in default) with ``over`` and time it."""
    case = load_case(case_path, over)
    return time_steps(build_model(case), case.time.dt, steps, warmup)


def time_steps(model, dt: float, steps: int, warmup: int) -> tuple[float, dict]:
    """Seconds per step over ``steps`` steps after ``warmup``, and each phase's ms per step."""
    for _ in range(warmup):
        model.step(dt)
    model.timer.seconds = {}
    t0 = time.perf_counter()
    for _ in range(steps):
        model.step(dt)
    per_step = (time.perf_counter() - t0) / steps
    return per_step, {k: 1000.0 * v / steps for k, v in model.timer.seconds.items()}


def interleaved_best(case_path, variants: dict[str, list[str]], extra: list[str], steps: int,
                     warmup: int, reps: int) -> dict[str, tuple[float, dict]]:
    """Each variant's least (seconds per step, phase ms) over ``reps`` interleaved
    repetitions, so a burst of foreign load inflates one repetition, not the ratios."""
    best: dict[str, tuple[float, dict]] = {}
    for rep in range(reps):
        for name, over in variants.items():
            per_step, phases = time_variant(case_path, over + extra, steps, warmup)
            print(f"rep {rep}  {name:14s} {1000 * per_step:7.2f} ms/step", flush=True)
            if name not in best or per_step < best[name][0]:
                best[name] = (per_step, phases)
    return best


def variant_results(best: dict, variants: dict[str, list[str]], baseline: str) -> dict:
    """The ``variants`` table of a bench.json entry: ms per step, the ratio to ``baseline``
    (key ``ratio_to_<baseline>``) and each phase's ms."""
    base = best[baseline][0]
    return {name: {"overrides": variants[name], "ms_per_step": 1000.0 * t,
                   f"ratio_to_{baseline}": t / base,
                   "phases_ms": {k: round(v, 3) for k, v in ph.items()}}
            for name, (t, ph) in best.items()}


def case_label(case: str) -> str:
    """The case's path relative to the repository, if it is in it."""
    path = Path(case).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else case


def run_settings(args, load_before) -> dict:
    """What a timing run was: the case, overrides, threads, steps, load before and after."""
    return {"case": case_label(args.case), "overrides": args.overrides,
            "threads": get_threads(), "steps": args.steps, "warmup": args.warmup,
            "reps": args.reps, "load_average_before": load_before,
            "load_average_after": os.getloadavg(),
            "date": time.strftime("%Y-%m-%dT%H:%M:%S")}


def store_entry(bench_path: str, key: str, result: dict) -> None:
    """Write ``result`` as the ``key`` entry of bench.json, keeping the other entries."""
    bench = Path(bench_path)
    data = json.loads(bench.read_text()) if bench.exists() else {}
    data[key] = result
    bench.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(bench, data)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "standing_wave.toml"))
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--variants", default=",".join(COMPARED))
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    help="extra case overrides for every variant (smoke tests only)")
    ap.add_argument("--bench", default=str(ROOT / "benchmarks" / "results" / "bench.json"))
    args = ap.parse_args(argv)
    names = args.variants.split(",")
    if "paper" not in names:
        ap.error("the variants must include 'paper' (the ratios are to it)")
    load_before = os.getloadavg()
    variants = {name: VARIANTS[name] for name in names}
    best = interleaved_best(args.case, variants, args.overrides, args.steps, args.warmup,
                            args.reps)
    result = {**run_settings(args, load_before),
              "variants": variant_results(best, variants, "paper")}
    print(f"\n{'variant':14s} {'ms/step':>8s} {'× paper':>8s}")
    for name, r in result["variants"].items():
        print(f"{name:14s} {r['ms_per_step']:8.2f} {r['ratio_to_paper']:8.2f}")
    store_entry(args.bench, "step_cost", result)
    return result


if __name__ == "__main__":
    main()
