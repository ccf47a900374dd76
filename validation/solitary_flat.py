"""Full-resolution solitary waves over a flat bed: Maljaars et al. (2017), Section 4.2.1,
Table 2, Fig. 5.

Runs ``cases/solitary_flat_h020.toml`` and ``cases/solitary_flat_h035.toml`` (500 x 20 cells,
360 000 particles, dt = 0.001 s, 10 s) for each requested variant and writes into ``--out``
(default ``validation/out/solitary_flat``):

* ``<case>_<variant>/``: each run's outputs (gauges, profile at t = 8 s, summary.json, ...);
* ``fig5_profiles.png``: η(x) at t = 8 s against the analytical solitary wave placed where the
  first-order theory puts it (the paper's Fig. 5);
* ``solitary_flat.json``: crest height and position at t = 8 s, celerity (measured between the
  gauges and exact), volume drift, particle counts and wall time for every run.

Variants: ``paper`` (Eq. 5 as printed, first-order Goring paddle), ``mass`` (density-weighted P0
fit), ``mass_grimshaw`` (and a third-order paddle), ``xpic`` and ``xpic_grimshaw`` (wavetank's
default transfer: adjoint XPIC, the ρ-weighted Eq. 12, particle shifting, with either paddle),
``xpic_adaptive`` and ``xpic_grimshaw_adaptive`` (the same with wavetank's default adaptive
step instead of the paper's Δt = 0.001 s; the case's 0.001 s is then the first step),
``xpic_water_adaptive`` and ``xpic_grimshaw_water_adaptive`` (and the shift's crowding weighted
by the water fraction, ``particles.shift_surface = "water"``).
Crest heights, positions and times are sech² fits to each pulse's upper half (the largest
samples are in ``*_peak_sample``).
Expected: about 5 min per run on two cores.

    python validation/solitary_flat.py                               # all variants
    python validation/solitary_flat.py --variants mass --heights 020
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wavetank import Simulation, load_case
from wavetank.output.timeseries import read_csv_series
from wavetank.waves import first_order, grimshaw_third_order

ROOT = Path(__file__).resolve().parents[1]
XPIC = ["transfer.scheme=xpic_adjoint", "solver.projection_weighting=mass",
        "particles.shift_time=0.1"]
VARIANTS = {
    "paper": ["transfer.weighting=unweighted", "wavemaker.theory=first_order"],
    "mass": ["transfer.weighting=mass", "wavemaker.theory=first_order"],
    "mass_grimshaw": ["transfer.weighting=mass", "wavemaker.theory=grimshaw"],
    # wavetank's default transfer (adjoint XPIC, ρ-weighted Eq. 12, particle shifting)
    "xpic": XPIC + ["wavemaker.theory=first_order"],
    "xpic_grimshaw": XPIC + ["wavemaker.theory=grimshaw"],
    # the same with the shift tangential at the free surface (particles.shift_surface)
    "xpic_tangential": XPIC + ["wavemaker.theory=first_order",
                               "particles.shift_surface=tangential"],
    "xpic_grimshaw_tangential": XPIC + ["wavemaker.theory=grimshaw",
                                        "particles.shift_surface=tangential"],
    # Table 2's mesh and particles with wavetank's default time step (adaptive: gravity_cfl
    # 0.063 with shifting, Δt ≈ 3.4 ms here; wavetank.timestep.default_gravity_cfl). Issue #5's
    # solitary target is measured on these
    "xpic_adaptive": XPIC + ["wavemaker.theory=first_order", "time.step=adaptive"],
    "xpic_grimshaw_adaptive": XPIC + ["wavemaker.theory=grimshaw", "time.step=adaptive"],
    # the same with the shift's crowding weighted by the vertex water fraction
    # (particles.shift_surface = "water"): issue #3's figures at H/d = 0.35 are these
    "xpic_water_adaptive": XPIC + ["wavemaker.theory=first_order", "time.step=adaptive",
                                   "particles.shift_surface=water"],
    "xpic_grimshaw_water_adaptive": XPIC + ["wavemaker.theory=grimshaw", "time.step=adaptive",
                                            "particles.shift_surface=water"],
    # tangential, plus a slow free part that undoes the crowding it leaves (shift_slow_time)
    "xpic_grimshaw_tangential_slow": XPIC + ["wavemaker.theory=grimshaw",
                                             "particles.shift_surface=tangential",
                                             "particles.shift_slow_time=4.0"],
}
KEYS = ["status", "target_height", "crest_height_t8", "crest_height_t8_over_target",
        "crest_position_t8", "crest_position_theory_t8",
        "crest_position_theory_exact_celerity_t8", "celerity_measured", "celerity_theory",
        "celerity_sqrt_g_d_plus_h", "height_at_gauges", "height_at_gauges_peak_sample",
        "crest_height_t8_peak_sample_over_target", "crest_fit_rms_residual_t8_over_target",
        "crest_time_at_gauges", "volume_drift", "surface_volume_drift",
        "max_abs_surface_volume_drift",
        "particles_water", "particles_water_initial", "particles_created", "particles_removed",
        "wall_seconds", "steps", "particles", "cells", "phase_seconds", "wavemaker"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--heights", nargs="+", default=["020", "035"], choices=["020", "035"])
    ap.add_argument("--out", default=str(ROOT / "validation" / "out" / "solitary_flat"))
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report_path = out / "solitary_flat.json"
    report = json.loads(report_path.read_text()) if report_path.exists() else {}
    for h in args.heights:
        for v in args.variants:
            name = f"h{h}_{v}"
            case = load_case(ROOT / "cases" / f"solitary_flat_h{h}.toml",
                             VARIANTS[v] + args.overrides)
            s = Simulation(case, out / name, overwrite=True).run()
            report[name] = {k: s.get(k) for k in KEYS}
            report[name]["derived"] = _derived(s)
            report_path.write_text(json.dumps(report, indent=2))
            print(name, json.dumps(report[name]["derived"]), file=sys.stderr)
    _figure(out, report)
    return 0


def _derived(s: dict) -> dict:
    d = {}
    if s.get("crest_position_t8") is not None and s.get("crest_position_theory_t8"):
        # distance travelled since the crest passed the paddle's mean position (t0)
        w = s["wavemaker"]
        travelled = s["crest_position_theory_exact_celerity_t8"]
        d["crest_position_error_over_distance"] = (
            (s["crest_position_t8"] - travelled) / travelled)
        d["t0"] = w.get("t0")
    if s.get("celerity_measured"):
        d["celerity_error"] = s["celerity_measured"] / s["celerity_theory"] - 1
    h = s.get("height_at_gauges") or {}
    if "x3" in h and "x12" in h:
        d["height_12m_over_3m"] = h["x12"] / h["x3"]       # issue #5: at least 0.98
    return d


def _figure(out: Path, report: dict) -> None:
    """η(x) at t = 8 s per run, each with its own theory (the wave its paddle was driven by,
    centred where that wave's crest passed the paddle's mean position at t0)."""
    fig = Figure(figsize=(10, 6))
    for row, h in enumerate(["020", "035"]):
        ax = fig.add_subplot(2, 1, row + 1)
        x = np.linspace(0, 15, 3000)
        i = 0
        for name, r in report.items():
            f = out / name / "profile_t8.csv"
            if not name.startswith(f"h{h}_") or not f.exists():
                continue
            _, data = read_csv_series(f)
            variant = name.split("_", 1)[1]
            ax.plot(data[:, 0], data[:, 1], f"C{i}", label=f"wavetank ({variant})")
            w = r["wavemaker"]
            wave = (grimshaw_third_order if w["theory"] == "grimshaw" else first_order)(
                r["target_height"], 0.3)
            ax.plot(x, wave.eta(x, 8.0 - w["t0"]), f"C{i}--", lw=1,
                    label=f"{w['theory']} solitary wave (paddle of {variant})")
            i += 1
        ax.set(xlim=(6, 15), xlabel="x (m)", ylabel="η (m)",
               title=f"H/d = 0.{h[1:]}, t = 8 s (Fig. 5)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fig5_profiles.png", dpi=120)


if __name__ == "__main__":
    sys.exit(main())
