#!/usr/bin/env python
"""Time to solution of the paper's cases (issue #4 item 3): full runs, not extrapolations.

    python benchmarks/time_to_solution.py [--runs table1,table2,table1_adaptive] [--out DIR]

Each run is ``wavetank``'s ``Simulation`` on the case exactly as in ``cases/`` (Table 1:
80 × 40 × 2 cells, 500 000 particles, Δt = 0.001 s, 15 s; Table 2: 500 × 20 × 2 cells, 360 000
particles, Δt = 0.001 s, 10 s), with the case's own outputs (gauges, energy, snapshots), so the
wall time is what a user waits. ``table1_adaptive`` is Table 1 as printed with
``time.step = "adaptive"`` (``wavetank.timestep``; gravity_cfl 0.063, so Δt = 0.01 s) and
particle shifting (τ = 0.1 s); ``table1_adaptive_50T`` the same for 50 periods (no particle
snapshots); ``table1_adaptive_mass`` the mass-weighted fit with the default adaptive settings;
``table1_mass`` that fit at the fixed Δt, for comparison; ``table1_xpic``, ``table1_xpic_adaptive``
(``_50T``) and ``table2_xpic`` the same cases with wavetank's own transfer (adjoint XPIC, the
ρ-weighted Eq. 12, particle shifting: issue #5). The figures go into the
``time_to_solution`` entry of ``benchmarks/results/bench.json`` (the other entries, written by
``benchmarks/run.py``, are kept), with the thread count, steps, wall time, phase times and each
case's physics figures, and the ratio to the paper's 176 / 180 min on one core.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from wavetank import Simulation, load_case  # noqa: E402
from wavetank.output.files import atomic_write_json  # noqa: E402
from wavetank.output.timeseries import read_csv_series  # noqa: E402

PAPER_MIN = {"table1": 176.0, "table2": 180.0}
ADAPTIVE = ["time.step=adaptive", "time.gravity_cfl=0.063", "time.dt=0.01",
            "particles.shift_time=0.1"]
XPIC = ["transfer.scheme=xpic_adjoint", "solver.projection_weighting=mass",
        "particles.shift_time=0.1"]
RUNS = {
    "table1": ("cases/standing_wave.toml", [], "table1"),
    "table1_mass": ("cases/standing_wave.toml", ["transfer.weighting=mass"], "table1"),
    # Table 1 as printed (Eq. 5, α = 0.02) with adaptive steps: gravity_cfl 0.063 gives
    # Δt = 0.01 s (√(h/g) = 0.16 s), and particle shifting keeps the particles from layering
    "table1_adaptive": ("cases/standing_wave.toml", ADAPTIVE, "table1"),
    "table1_adaptive_50T": ("cases/standing_wave.toml",
                            ADAPTIVE + ["time.end=186.86", "output.particles_interval=0",
                                        "output.fields_interval=5"], "table1"),
    "table1_adaptive_mass": ("cases/standing_wave.toml",
                             ["transfer.weighting=mass", "time.step=adaptive"], "table1"),
    "table2": ("cases/solitary_flat_h020.toml", [], "table2"),
    # wavetank's transfer (issue #5): adjoint XPIC, the ρ-weighted Eq. 12, particle shifting
    "table1_xpic": ("cases/standing_wave.toml", XPIC, "table1"),
    "table1_xpic_adaptive": ("cases/standing_wave.toml", XPIC + ADAPTIVE, "table1"),
    "table1_xpic_adaptive_50T": ("cases/standing_wave.toml",
                                 XPIC + ADAPTIVE + ["time.end=186.86",
                                                    "output.particles_interval=0",
                                                    "output.fields_interval=5"], "table1"),
    "table2_xpic": ("cases/solitary_flat_h020.toml", XPIC, "table2"),
}
KEEP = ["status", "steps", "dt", "dt_smallest", "dt_largest", "wall_seconds", "seconds_per_step",
        "phase_seconds", "threads", "particles", "cells", "period_measured", "period_theory",
        "energy_loss_after_4_periods", "amplitude_ratio_after_4_periods", "crest_height_t8",
        "crest_height_t8_over_target", "celerity_measured", "celerity_theory",
        "max_abs_surface_volume_drift", "volume_drift"]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", default="table1,table2,table1_adaptive")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out"))
    ap.add_argument("--bench", default=str(ROOT / "benchmarks" / "results" / "bench.json"))
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    help="extra case overrides for every run (smoke tests only)")
    args = ap.parse_args(argv)
    results = {}
    for name in args.runs.split(","):
        path, over, paper = RUNS[name]
        case = load_case(ROOT / path, over + ["output.progress=false"] + args.overrides)
        t0 = time.perf_counter()
        s = Simulation(case, Path(args.out) / name, overwrite=True).run()
        total = time.perf_counter() - t0
        r = {k: s.get(k) for k in KEEP}
        cols, e = read_csv_series(Path(args.out) / name / "energy.csv")
        r["t_end"] = float(e[-1, 0])
        r["energy_at_end"] = float(e[-1, cols.index("total")])     # E / E0 (water particles)
        r["energy_max"] = float(e[:, cols.index("total")].max())
        r.update(case=path, overrides=over, wall_seconds_with_setup_and_output=total,
                 paper_minutes_one_core=PAPER_MIN[paper],
                 speedup_vs_paper=PAPER_MIN[paper] * 60.0 / total)
        results[name] = r
        print(f"{name:16s} {s['steps']:6d} steps  {total:7.1f} s  "
              f"({r['speedup_vs_paper']:.0f}x the paper's {PAPER_MIN[paper]:.0f} min)", flush=True)
    bench = Path(args.bench)
    data = json.loads(bench.read_text()) if bench.exists() else {}
    data.setdefault("time_to_solution", {}).update(results)
    data["time_to_solution_date"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    bench.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(bench, data)
    return results


if __name__ == "__main__":
    main()
