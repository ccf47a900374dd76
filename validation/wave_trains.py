"""Regular and irregular wave trains (issue #8): generated height against the target, height
along the flume, reflection from the damping zone, and the measured spectrum of a JONSWAP sea.

Runs ``cases/regular_intermediate.toml`` (kd = 1.0), ``cases/regular_deep.toml`` (kd = 2.5) and
``cases/irregular_jonswap.toml`` at their resolution (stated in each file as cells and particles
per wavelength and per wave height) and writes, for each, the run's folder (gauges, probes,
``height_along_flume.png``, ``spectrum.png``) under ``--out`` and the figures into
``wave_trains.json`` there and in ``validation/results/``. About an hour per case on one core
(regular_intermediate 75 min and irregular_jonswap 60 min, each beside other jobs).

    python validation/wave_trains.py                      # all three
    python validation/wave_trains.py --cases regular_deep --set time.end=20

The method studies that use the same flume (the kd sweep, the decay runs) are in
``research/wave_train_sweep.py``.

``--reanalyse DIR`` recomputes the figures from a finished run's ``case.toml`` and
``gauges.csv`` (no simulation) and prints them; with ``--name`` they replace that entry's
figures in ``wave_trains.json`` (its run settings are kept).
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from wavetank import Simulation, load_case
from wavetank.output.files import atomic_write_json
from wavetank.diagnostics.wave_trains import (SETTLE_PERIODS, gauge_positions,
                                              linear_theory_figures, nls_theory_figures,
                                              wave_train_figures_of_run)

ROOT = Path(__file__).resolve().parents[1]
CASES = ["regular_intermediate", "regular_deep", "irregular_jonswap"]
KEYS = ["status", "kd", "wavelength", "target_height", "generated_height",
        "generated_height_over_target", "generated_height_gauge", "height_far_over_near",
        "height_far_gauge", "wavelengths_between", "height_at_gauges",
        "generated_first_harmonic_over_target", "first_harmonic_height_at_gauges",
        "second_over_first_harmonic_at_gauges", "mean_level_at_gauges",
        "peak_frequency_at_gauges", "spectral_bin", "target_peak_frequency",
        "reflection_coefficient", "incident_height_at_array",
        "max_abs_surface_volume_drift", "volume_drift", "particles", "cells", "steps",
        "wall_seconds", "wavemaker", "settled_window", "height_at_gauges_settled",
        "first_harmonic_height_at_gauges_settled", "height_far_over_near_settled",
        "first_harmonic_far_over_near_settled", "incident_height_near_array",
        "reflection_coefficient_near_array", "incident_far_over_near", "array_window",
        "array_window_is_repeat_period", "reflection_coefficient_peak_band",
        "split_misfit", "split_misfit_peak_band",
        "reflection_noise_floor", "reflection_coefficient_noise_corrected",
        "reflection_noise_floor_peak_band", "reflection_coefficient_noise_corrected_peak_band",
        "reflection_coefficient_bound_fitted", "split_misfit_bound_fitted",
        "bound_hs", "reflection_noise_floor_bound_fitted",
        "reflection_coefficient_noise_corrected_bound_fitted",
        "reflection_coefficient_first_harmonic_at_array",
        "reflection_coefficient_first_harmonic_near_array",
        "incident_first_harmonic_height_at_array", "incident_first_harmonic_height_near_array",
        "incident_first_harmonic_far_over_near", "wavenumber_over_linear_at_array",
        "wavenumber_over_linear_near_array", "reflection_coefficient_fitted_k_at_array",
        "reflection_coefficient_fitted_k_near_array"]
LINEAR_KEYS = ["height_at_gauges", "height_far_over_near", "height_at_gauges_settled",
               "height_far_over_near_settled", "first_harmonic_far_over_near_settled",
               "incident_far_over_near", "reflection_coefficient",
               "reflection_coefficient_peak_band",
               "incident_first_harmonic_far_over_near",
               "reflection_coefficient_first_harmonic_at_array"]


def linear_theory(case, gauge_x) -> dict:
    """The same figures of an ideal linear flume with the case's paddle motion and gauges."""
    lin = linear_theory_figures(case, gauge_x)
    return {k: lin[k] for k in LINEAR_KEYS if k in lin}


def nls_theory(case, gauge_x) -> dict | None:
    """The same figures of the weakly nonlinear (deep-water NLS) envelope, regular waves."""
    nls = nls_theory_figures(case, gauge_x)
    return None if nls is None else {k: nls[k] for k in LINEAR_KEYS if k in nls}


# figures the gauges give (what --reanalyse recomputes); the rest describe the run
FIGURES = ["linear_theory", "nls_theory"] + [k for k in KEYS if k not in (
    "status", "particles", "cells", "steps", "wall_seconds", "wavemaker",
    "max_abs_surface_volume_drift", "volume_drift")]


def _store(path: Path, name: str, entry: dict) -> dict:
    """Put one entry into the JSON report at ``path``, re-read just before writing so that
    runs in other processes writing other entries are kept."""
    report = json.loads(path.read_text()) if path.exists() else {}
    report[name] = entry
    atomic_write_json(path, report)
    return report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tag", default="", help="suffix of the entries' names (with --set)")
    ap.add_argument("--report", default=None, help="the JSON the figures go to (default: "
                    "validation/results/wave_trains.json)")
    ap.add_argument("--cases", nargs="+", default=CASES, choices=CASES)
    ap.add_argument("--out", default=str(ROOT / "validation" / "out" / "wave_trains"))
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--reanalyse", metavar="DIR", help="recompute a finished run's figures")
    ap.add_argument("--name", help="with --reanalyse: the wave_trains.json entry to update")
    args = ap.parse_args(argv)
    if args.reanalyse:
        run_dir = Path(args.reanalyse)
        fig = wave_train_figures_of_run(run_dir)
        saved = load_case(run_dir / "case.toml")
        fig["linear_theory"] = linear_theory(saved, gauge_positions(run_dir))
        fig["nls_theory"] = nls_theory(saved, gauge_positions(run_dir))
        print(json.dumps({k: fig.get(k) for k in FIGURES if k in fig}, indent=1))
        if args.name:
            path = ROOT / "validation" / "results" / "wave_trains.json"
            report = json.loads(path.read_text())
            entry = report.setdefault(args.name, {})
            entry.update({k: fig.get(k) for k in FIGURES})
            entry["reanalysed"] = True       # figures recomputed from the run's records
            atomic_write_json(path, report)
        return 0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = ROOT / "validation" / "results"
    report_path = Path(args.report) if args.report else results / "wave_trains.json"
    for name in args.cases:
        case = load_case(ROOT / "cases" / f"{name}.toml",
                         ["output.progress=false"] + args.overrides)
        entry = name + (f"_{args.tag}" if args.tag else "")
        s = Simulation(case, out / entry, overwrite=True).run()
        r = {k: s.get(k) for k in KEYS}
        r["linear_theory"] = linear_theory(case, gauge_positions(out / entry))
        r["nls_theory"] = nls_theory(case, gauge_positions(out / entry))
        r["overrides"] = args.overrides
        print(name, json.dumps({k: r[k] for k in ("generated_height_over_target",
                                                   "height_far_over_near",
                                                   "reflection_coefficient", "wall_seconds")}),
              flush=True)
        for png in ("height_along_flume.png", "spectrum.png"):
            if (out / entry / png).exists():
                shutil.copy(out / entry / png, results / f"wave_trains_{entry}_{png}")
        _store(report_path, entry, r)
        _store(out / "wave_trains.json", entry, r)
    return 0


if __name__ == "__main__":
    sys.exit(main())
