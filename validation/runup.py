"""Solitary-wave run-up on a plane beach (``cases/runup_beach.toml``: H/d = 0.1 on 1:5)
against Synolakis's (1987) run-up law for non-breaking solitary waves,

    R / d = 2.831 √(cot β) (H / d)^(5/4),

with H the target height and, as Synolakis measured it, the height arriving at the toe of the
beach (the gauge at x = 7.5 m, 0.5 m before the toe). The run-up R is the largest height the
run-up gauge (``probes.runup``: the landward edge of the water on the bed) reads.

Writes ``runup.json`` (R, R/d, the law's value for both heights, their ratio, the time of
the maximum, the reading of the tank at rest before the wave comes, wall time) and
``runup.png`` (R(t) and the shoreline x(t)) into
``validation/results/``.

    python validation/runup.py                 # the case: about 10 min on two cores
    python validation/runup.py --reduced       # coarser (a look, ~2 min)
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from wavetank import Simulation, load_case
from wavetank.output.files import atomic_write_json
from wavetank.diagnostics.runup import runup_metrics

HERE = Path(__file__).resolve().parent
CASE = HERE.parent / "cases" / "runup_beach.toml"
REDUCED = ["mesh.size=0.06", "mesh.size_surface=0.03", "particles.spacing=0.008"]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--reduced", action="store_true")
    ap.add_argument("--out", default=None)
    ap.add_argument("--results", default=str(HERE / "results"))
    args = ap.parse_args(argv)
    tag = "_reduced" if args.reduced else ""
    out_dir = Path(args.out or HERE / "out" / f"runup{tag}")
    case = load_case(CASE, (REDUCED if args.reduced else []) + args.set)
    s = Simulation(case, out_dir, overwrite=True).run()
    m, (t, R, xs) = runup_metrics(out_dir, case)
    m.update(status=s["status"], wall_seconds=s["wall_seconds"], steps=s["steps"],
             particles=s["particles"], cells=s["cells"], volume_drift=s.get("volume_drift"),
             overrides=args.set, reduced=args.reduced)
    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    atomic_write_json(results / f"runup{tag}.json", m)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    ax[0].plot(t, R / case.initial.depth, label="wavetank")
    ax[0].axhline(m["synolakis_toe"], ls="--", c="k", label="Synolakis (H at the toe)")
    ax[0].axhline(m["synolakis_target"], ls=":", c="k", label="Synolakis (target H)")
    ax[0].set_ylabel("R / d")
    ax[0].legend()
    ax[1].plot(t, xs)
    ax[1].set_ylabel("shoreline x (m)")
    ax[1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(results / f"runup{tag}.png", dpi=120)
    print(json.dumps({k: m[k] for k in ("runup_max_over_depth", "runup_at_rest",
                                        "synolakis_toe", "runup_over_synolakis_toe",
                                        "runup_above_rest_over_synolakis_toe",
                                        "height_at_toe_over_target", "wall_seconds")}))
    return m


if __name__ == "__main__":
    main()
