"""Full-resolution standing wave of Maljaars et al. (2017), Section 4.1, Table 1, Figs. 3-4.

Runs ``cases/standing_wave.toml`` (80 x 40 cells, 500 000 particles, dt = 0.001 s, 15 s) once per
velocity weighting of the P0 projection (``unweighted``: Eq. 5 as printed; ``mass``: ρ-weighted),
and writes, into ``--out`` (default ``validation/out/standing_wave``):

* ``<weighting>/``: the run's own outputs (CSV, ParaView series, plots, summary.json);
* ``fig3_gauge_mid.png``: η at x = L/2 against linear theory (the paper's Fig. 3);
* ``fig4_energy.png``: kinetic, potential and total water energy / E_p0 (Fig. 4);
* ``standing_wave.json``: period (fit), energy loss and 4th-crest amplitude after 4 periods,
  volume drift and wall time for each weighting, with the paper's figures beside them.

Expected run time: about 6 min per weighting on two cores.

    python validation/standing_wave.py                       # both weightings
    python validation/standing_wave.py --weighting mass      # one
    python validation/standing_wave.py --set time.end=4      # a quicker look
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wavetank import Simulation, load_case
from wavetank.diagnostics.analysis import linear_standing_wave
from wavetank.output.timeseries import read_csv_series

ROOT = Path(__file__).resolve().parents[1]
PAPER = {"energy_loss_after_4_periods": 0.40, "run_minutes_one_core": 176,
         "sph_energy_loss_after_4_periods": 0.69}
KEYS = ["period_theory", "period_measured", "energy_loss_after_4_periods",
        "amplitude_ratio_after_4_periods", "volume_drift", "wall_seconds", "steps",
        "particles", "cells", "seconds_per_step", "phase_seconds", "threads", "status"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weighting", choices=["unweighted", "mass", "both"], default="both")
    ap.add_argument("--out", default=str(ROOT / "validation" / "out" / "standing_wave"))
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--reuse", action="store_true",
                    help="use a completed run already in <out>/<weighting>/ if its case.toml "
                         "is the one this script would run")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    weightings = ["unweighted", "mass"] if args.weighting == "both" else [args.weighting]
    results, series = {}, {}
    for w in weightings:
        case = load_case(ROOT / "cases" / "standing_wave.toml",
                         [f"transfer.weighting={w}", *args.overrides])
        done = out / w / "summary.json"
        if (args.reuse and done.exists() and (out / w / "case.toml").exists()
                and load_case(out / w / "case.toml") == case
                and json.loads(done.read_text()).get("status") == "completed"):
            summary = json.loads(done.read_text())
        else:
            summary = Simulation(case, out / w, overwrite=True).run()
        results[w] = {k: summary.get(k) for k in KEYS}
        _, g = read_csv_series(out / w / "gauges.csv")
        cols, e = read_csv_series(out / w / "energy.csv")
        gcols, _ = read_csv_series(out / w / "gauges.csv")
        series[w] = (g[:, 0], g[:, gcols.index("eta_x10")], dict(zip(cols, e.T)))
        print(w, json.dumps(results[w], indent=1), file=sys.stderr)
    report = {"case": "cases/standing_wave.toml", "paper": PAPER, "results": results}
    (out / "standing_wave.json").write_text(json.dumps(report, indent=2))
    _figures(case, series, out)
    return 0


def _figures(case, series, out: Path) -> None:
    k = case.initial.wavenumber(case.domain.length)
    fig = Figure(figsize=(9, 3.5))
    ax = fig.add_subplot()
    for w, (t, eta, _) in series.items():
        ax.plot(t, eta, label=f"wavetank ({w})")
    t = next(iter(series.values()))[0]
    ax.plot(t, linear_standing_wave(10.0, t, case.initial.amplitude, k, case.initial.depth,
                                    case.fluid.gravity), "k--", label="linear theory")
    ax.set(xlabel="t (s)", ylabel="η (m)", title="Standing wave, x = L/2 (Fig. 3)")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig3_gauge_mid.png", dpi=120)
    fig = Figure(figsize=(9, 3.5))
    ax = fig.add_subplot()
    for i, (w, (_, _, e)) in enumerate(series.items()):
        c = f"C{i}"
        ax.plot(e["t"], e["total"], c, lw=2, label=f"total ({w})")
        ax.plot(e["t"], e["kinetic"], c, ls=":", label=f"kinetic ({w})")
        ax.plot(e["t"], e["potential"], c, ls="--", label=f"potential ({w})")
    ax.axhline(0.6, color="grey", lw=0.8)
    ax.text(0.2, 0.62, "paper: 40% loss after 4 T", color="grey", fontsize=8)
    ax.set(xlabel="t (s)", ylabel="E / E_p,0", title="Water energy (Fig. 4)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig4_energy.png", dpi=120)


if __name__ == "__main__":
    sys.exit(main())
