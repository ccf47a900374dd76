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

With ``--auto`` (the shipped cases at their automatic resolution) the entries go into
``benchmarks/results/time_to_accuracy.json`` under ``runs``, each with the ``--rule`` text; the
``--runs`` cases of the same invocation go there too (as ``shipped_<name>``, with their
accuracy figures), with the wall-time ratio of each shipped run to each automatic one, so a
cost ratio comes from one run of the benchmark on one machine. ``--reanalyse NAME=DIR``
makes the same entry from a finished run folder of such a case (its ``case.toml`` and
``summary.json``; the wall time is the run's own, without set-up).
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
# the shipped validation cases at their automatic resolution (issue #30 item 4): the case
# with every numerics and resolution key removed, numerics = "wavetank" and one accuracy level
AUTO_CASES = {
    "table1": "cases/standing_wave.toml",
    "table2_h020": "cases/solitary_flat_h020.toml",
    "table2_h035": "cases/solitary_flat_h035.toml",
    "regular_intermediate": "cases/regular_intermediate.toml",
    "regular_deep": "cases/regular_deep.toml",
    "irregular_jonswap": "cases/irregular_jonswap.toml",
    "solitary_bar": "cases/solitary_bar.toml",
    "runup_beach": "cases/runup_beach.toml",
}
# what the bar and the beach meet as shipped (validation/results/solitary_bar.json, the run's
# own detector; runup_reduced.json): the automatic level must meet the same
BAR_SHIPPED = {"breaking_time": 4.37, "breaking_position": 8.42}
BAR_TOLERANCE = {"breaking_time": 0.1, "breaking_position": 0.1}   # s; m, 3 of its 0.032 m cells
RUNUP_TOLERANCE = 0.05          # R above the rest reading within 5% of Synolakis's law
# the keys a user no longer writes: the preset, the rule and the wave choose them
AUTO_DROP = {"mesh": None, "particles": None, "transfer": None, "solver": None,
             "absorption": None, "time": ("step", "dt"), "wavemaker": ("ramp", "theory"),
             "gauges": ("array", "near_array")}
IRREGULAR_FIGURES = ["generated_height_over_target", "height_far_over_near",
                     "reflection_coefficient_noise_corrected"]
WAVE_TRAIN_FIGURES = ["generated_first_harmonic_over_target",
                      "incident_first_harmonic_far_over_near",
                      "reflection_coefficient_first_harmonic_at_array"]


def auto_case_data(path: Path, level) -> dict:
    """The shipped case ``path`` as a user would write it with the tank choosing: no numerics,
    mesh, particle, transfer, solver, step or damping keys, ``numerics = "wavetank"`` and
    ``[resolution] level``; a wave train's reflection arrays by ``gauges.reflection_array``."""
    import tomllib

    data = tomllib.loads(path.read_text())
    data.pop("numerics", None)
    for table, keys in AUTO_DROP.items():
        if table not in data:
            continue
        if keys is None:
            del data[table]
        else:
            for k in keys:
                data[table].pop(k, None)
    data["numerics"] = "wavetank"
    data["resolution"] = {"level": level}
    wm = data.get("wavemaker", {})
    if wm.get("motion") in ("regular", "irregular"):
        g = data.setdefault("gauges", {})
        g["reflection_array"] = True
        g["x"] = [x for x in g.get("x", [])]
    return data


def accuracy(name: str, s: dict, run_dir: Path | None = None, case=None) -> dict:
    """The figure each case is validated on, and whether it meets its target (issue #30).
    The run-up beach reads its run folder (``run_dir``) and ``case``."""
    if name == "solitary_bar":
        f = {k: s.get(k) for k in ("breaking_time", "breaking_position", "breaking_depth",
                                    "breaker_type_predicted", "breaker_type_observed",
                                    "celerity_measured", "celerity_theory")}
        f["height_at_gauges"] = s.get("height_at_gauges")
        f["shipped"] = BAR_SHIPPED
        f["meets"] = bool(all(f[k] is not None and abs(f[k] - v) <= BAR_TOLERANCE[k]
                              for k, v in BAR_SHIPPED.items()))
        return f
    if name == "runup_beach":
        from wavetank.diagnostics.runup import runup_metrics
        m, _ = runup_metrics(run_dir, case)
        f = {k: m[k] for k in ("runup_max_over_depth", "runup_at_rest", "synolakis_toe",
                               "height_at_toe_over_target", "runup_above_rest_over_synolakis_toe")}
        f["meets"] = bool(abs(f["runup_above_rest_over_synolakis_toe"] - 1.0) <= RUNUP_TOLERANCE)
        return f
    if name == "table1":
        per = abs(s["period_measured"] / s["period_theory"] - 1.0)
        loss = s["energy_loss_after_4_periods"]
        return {"period_error": per, "energy_loss_after_4_periods": loss,
                "meets": bool(per <= 0.01 and loss <= 0.05)}
    if name.startswith("table2"):
        hg = s.get("height_at_gauges") or {}
        kept = hg.get("x12") / hg.get("x3") if hg.get("x12") and hg.get("x3") else None
        cel = (s["celerity_measured"] / s["celerity_theory"] - 1.0
               if s.get("celerity_measured") else None)
        need = 0.98 if name.endswith("h020") else 0.97
        return {"height_12m_over_3m": kept, "celerity_error": cel, "height_target": need,
                "meets": bool(kept is not None and cel is not None and kept >= need
                              and abs(cel) <= 0.005)}
    if name == "irregular_jonswap" and run_dir is not None:
        # an irregular sea: Hs one wavelength out, the far over near Hs, K_r above the
        # array's noise floor (validation/wave_trains.py's figures, from the run folder)
        from wavetank.diagnostics.wave_trains import wave_train_figures_of_run
        w = wave_train_figures_of_run(run_dir)
        keys = IRREGULAR_FIGURES
        f = {k: w.get(k) for k in keys + ["reflection_coefficient", "reflection_noise_floor"]}
    else:
        keys = WAVE_TRAIN_FIGURES
        f = {k: s.get(k) for k in keys}
    g, h, kr = (f[k] for k in keys)
    f["meets"] = bool(None not in (g, h, kr) and abs(g - 1.0) <= 0.03 and h >= 0.97
                      and kr < 0.05)
    return f


def accuracy_name(path: str) -> str | None:
    """The ``accuracy`` name of a shipped case file (None where it has no figure here)."""
    return next((n for n, p in AUTO_CASES.items() if p == path), None)


def run_auto(names, level, out: Path, overrides=(), tag: str = "",
             shipped: bool = False) -> dict:
    """Each shipped case at its automatic resolution: wall time, steps, cells, particles
    and its accuracy figure against the target; ``shipped``: the case as shipped too, first,
    with the same overrides (entry ``shipped_<name>``), for a cost ratio in one run."""
    import tempfile

    import tomli_w

    results = {}
    for name in names:
        path = ROOT / AUTO_CASES[name]
        runs = []
        if shipped:
            runs.append((f"shipped_{name}{tag}", load_case(
                path, ["output.progress=false", "output.plots=false"] + list(overrides)),
                "shipped"))
        with tempfile.TemporaryDirectory() as tmp:
            p = Path(tmp) / path.name
            p.write_text(tomli_w.dumps(auto_case_data(path, level)))
            runs.append((f"auto_{name}_{level}{tag}", load_case(
                p, ["output.progress=false", "output.plots=false"] + list(overrides)), level))
        for key, case, lev in runs:
            t0 = time.perf_counter()
            s = Simulation(case, out / key, overwrite=True).run()
            total = time.perf_counter() - t0
            r = {k: s.get(k) for k in KEEP}
            r.update(case=AUTO_CASES[name], level=lev, overrides=list(overrides),
                     wall_seconds_with_setup_and_output=total,
                     derived={d.key: d.value for d in case.derived},
                     accuracy=accuracy(name, s, out / key, case))
            results[key] = r
            print(f"{key:30s} {s['steps']:6d} steps  {total:7.1f} s  {r['accuracy']}",
                  flush=True)
    return results


def reanalyse(name: str, run_dir: Path, level) -> dict:
    """The ``run_auto`` entry of case ``name`` from its finished run folder ``run_dir``."""
    if name not in AUTO_CASES:
        raise SystemExit(f"--reanalyse {name}: not one of {', '.join(AUTO_CASES)}")
    summary = run_dir / "summary.json"
    if not summary.exists():
        raise SystemExit(f"--reanalyse: {summary} is missing; is the run finished?")
    s = json.loads(summary.read_text())
    case = load_case(run_dir / "case.toml")
    r = {k: s.get(k) for k in KEEP}
    r.update(case=AUTO_CASES[name], level=level, overrides=[], reanalysed=True,
             wall_seconds_with_setup_and_output=None,
             wall_seconds_all_legs=s.get("wall_seconds_all_legs"),    # a restarted run's sum
             derived={d.key: d.value for d in case.derived},
             accuracy=accuracy(name, s, run_dir, case))
    wall = s.get("wall_seconds_all_legs") or s["wall_seconds"]
    print(f"{run_dir.name:30s} {s['steps']:6d} steps  {wall:7.1f} s  {r['accuracy']}",
          flush=True)
    return {run_dir.name: r}


KEEP = ["status", "steps", "dt", "dt_smallest", "dt_largest", "wall_seconds", "seconds_per_step",
        "phase_seconds", "threads", "particles", "cells", "period_measured", "period_theory",
        "energy_loss_after_4_periods", "amplitude_ratio_after_4_periods", "crest_height_t8",
        "crest_height_t8_over_target", "celerity_measured", "celerity_theory",
        "max_abs_surface_volume_drift", "volume_drift", "height_at_gauges"] + WAVE_TRAIN_FIGURES


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", default=None, help="default: table1,table2,table1_adaptive "
                    "(none with --auto)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out"))
    ap.add_argument("--bench", default=str(ROOT / "benchmarks" / "results" / "bench.json"))
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    help="extra case overrides for every run (smoke tests only)")
    ap.add_argument("--auto", default="", help="shipped cases at their automatic resolution, "
                    f"comma-separated from {', '.join(AUTO_CASES)} (or 'all')")
    ap.add_argument("--level", default="standard", help="the accuracy level of --auto runs")
    ap.add_argument("--shipped", action="store_true", help="--auto: run each case as "
                    "shipped too, with the same --set overrides (a cost ratio in one run)")
    ap.add_argument("--json", default=None, help="--auto: write the results to this JSON "
                    "(default benchmarks/results/time_to_accuracy.json, entries merged)")
    ap.add_argument("--rule", default="final", help="--auto: which version of the resolution "
                    "rule made the cases (stored as each entry's 'rule')")
    ap.add_argument("--tag", default="", help="--auto: a suffix for this invocation's entry "
                    "names, so they do not replace earlier ones")
    ap.add_argument("--reanalyse", action="append", default=[], metavar="NAME=DIR",
                    help="the entry of --auto case NAME from its finished run folder DIR "
                    "(stored under the folder's name)")
    args = ap.parse_args(argv)
    tag = f"_{args.tag}" if args.tag else ""
    res = {}
    if args.reanalyse:
        for item in args.reanalyse:
            name, _, folder = item.partition("=")
            res.update(reanalyse(name, Path(folder), args.level))
        for r in res.values():
            r["rule"] = args.rule
        _store_accuracy(args, res, {})
        return res
    if args.auto:
        names = list(AUTO_CASES) if args.auto == "all" else args.auto.split(",")
        for lv in args.level.split(","):          # several levels run one after the other
            try:
                level = float(lv)
            except ValueError:
                level = lv
            res.update(run_auto(names, level, Path(args.out), args.overrides, tag,
                                 shipped=args.shipped and lv == args.level.split(",")[0]))
        for r in res.values():
            r["rule"] = args.rule
        if not args.runs:
            _store_accuracy(args, res, {})
            return res
    if args.runs is None:
        args.runs = "table1,table2,table1_adaptive"
    results = {}
    for name in [r for r in args.runs.split(",") if r]:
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
        if args.auto and accuracy_name(path):
            r["accuracy"] = accuracy(accuracy_name(path), s)
            r["rule"] = "the shipped case as in cases/ (no resolution rule)"
        results[name] = r
        print(f"{name:16s} {s['steps']:6d} steps  {total:7.1f} s  "
              f"({r['speedup_vs_paper']:.0f}x the paper's {PAPER_MIN[paper]:.0f} min)", flush=True)
    if args.auto:            # the baseline of the automatic runs: stored with them
        _store_accuracy(args, res, {f"shipped_{k}{tag}": v for k, v in results.items()})
        return {**res, **results}
    bench = Path(args.bench)
    data = json.loads(bench.read_text()) if bench.exists() else {}
    data.setdefault("time_to_solution", {}).update(results)
    data["time_to_solution_date"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    bench.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(bench, data)
    return results


def _store_accuracy(args, auto: dict, shipped: dict) -> None:
    """Merge this invocation's entries into the time-to-accuracy JSON's ``runs``, with the
    wall-time ratio of each shipped run to each automatic one (same machine, same run)."""
    dest = Path(args.json or ROOT / "benchmarks" / "results" / "time_to_accuracy.json")
    data = json.loads(dest.read_text()) if dest.exists() else {}
    data.setdefault("runs", {}).update(auto)
    data["runs"].update(shipped)
    wall = "wall_seconds_with_setup_and_output"
    for sk, sv in shipped.items():
        for ak, av in auto.items():
            data[f"cost_ratio_{sk}_over_{ak}"] = sv[wall] / av[wall]
    data["date"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    atomic_write_json(dest, data)


if __name__ == "__main__":
    main()
