"""``wavetank run [CASE] [--out DIR] [--set key=value ...] [--restart DIR]``,
``wavetank show [CASE] [--set ...]`` and ``wavetank analyse RUN_DIR``.

``analyse`` re-measures a finished or stopped wave-train run (regular or irregular paddle
motion) from its ``case.toml`` and ``gauges.csv``, prints the main figures and writes all of
them to ``RUN_DIR/wave_trains.json`` (``summary.json`` is left as the run wrote it).

Bad input exits with status 2 and one message (no traceback); so does an output folder that
is taken (another run's files there: ``--overwrite`` moves them aside; another run writing
there now: its PID is named; a stale lock: ``--take-over-lock``). A run that blows up, or that
an I/O error stops (a full disk), exits with status 1 after writing ``summary.json`` with
``"status": "failed"`` where space allows, naming the file and the restart command; a run
stopped by a signal exits with 130.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="wavetank", description="A hybrid particle-mesh numerical "
                                "wave tank (Maljaars et al. 2017).")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a case (no CASE: the built-in reduced standing wave)")
    r.add_argument("case", nargs="?", help="case file (TOML)")
    r.add_argument("--out", help="output folder (default: runs/<run.name>)")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a case entry by its dotted path, e.g. --set time.end=2")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--restart", metavar="DIR", help="continue the run from the newest checkpoint "
                   "in DIR (a run's output folder) or from one checkpoint file; with no CASE, "
                   "the case saved in DIR is used; outputs go on in DIR unless --out is given "
                   "(a new folder, started with DIR's time series; DIR is left as it is)")
    r.add_argument("--overwrite", action="store_true", help="the output folder may hold an "
                   "earlier run: its files are moved aside to <out>.old-<time> (nothing is "
                   "deleted)")
    r.add_argument("--take-over-lock", action="store_true", help="take over a stale lock "
                   "(<out>/.wavetank.lock of a process that is no longer running)")
    s = sub.add_parser("show", help="print the resolved case (defaults filled in) and exit")
    s.add_argument("case", nargs="?")
    s.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    a = sub.add_parser("analyse", help="re-measure a wave-train run's gauges (heights, "
                       "reflection) into RUN_DIR/wave_trains.json")
    a.add_argument("run_dir", metavar="RUN_DIR", help="a run's output folder")
    return p


# the wave-train figures printed after a run and by ``analyse`` (all are in the JSON)
WAVE_TRAIN_KEYS = ["generated_height_over_target", "generated_first_harmonic_over_target",
                   "height_far_over_near", "height_far_over_near_settled",
                   "incident_far_over_near", "incident_first_harmonic_far_over_near",
                   "reflection_coefficient", "reflection_coefficient_peak_band",
                   "split_misfit", "split_misfit_peak_band",
                   "reflection_noise_floor", "reflection_coefficient_noise_corrected",
                   "reflection_noise_floor_peak_band",
                   "reflection_coefficient_noise_corrected_peak_band",
                   "reflection_coefficient_bound_fitted", "split_misfit_bound_fitted",
                   "bound_hs", "reflection_noise_floor_bound_fitted",
                   "reflection_coefficient_noise_corrected_bound_fitted",
                   "reflection_coefficient_first_harmonic_at_array",
                   "reflection_coefficient_near_array",
                   "reflection_coefficient_first_harmonic_near_array",
                   "wavenumber_over_linear_at_array"]


def _print_figures(d: dict, keys) -> None:
    for k in keys:
        if k in d and d[k] is not None:
            v = d[k]
            print(f"  {k:48s} {v:.6g}" if isinstance(v, float) else f"  {k:48s} {v}",
                  file=sys.stderr)


def _analyse(run_dir: str) -> int:
    from .diagnostics.wave_trains import wave_train_figures_of_run
    from .output.files import atomic_write_json

    d = Path(run_dir)
    for need in ("case.toml", "gauges.csv"):
        if not (d / need).is_file():
            print(f"wavetank: {d / need} not found: RUN_DIR must be a run's output folder "
                  "(the --out of wavetank run)", file=sys.stderr)
            return 2
    try:
        fig = wave_train_figures_of_run(d)
    except ValueError as err:
        print(f"wavetank: cannot analyse {d}: {err}", file=sys.stderr)
        return 2
    atomic_write_json(d / "wave_trains.json", fig)
    print(f"wavetank: {d}: kd = {fig['kd']:.3g}, wavelength {fig['wavelength']:.4g} m, "
          f"target height {fig['target_height']:.4g} m", file=sys.stderr)
    _print_figures(fig, ["settled_window"] + WAVE_TRAIN_KEYS + ["height_at_gauges"])
    print(f"  all figures: {d / 'wave_trains.json'}", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "analyse":
        return _analyse(args.run_dir)
    from .case import CaseError, case_to_toml, load_case
    from .mesh import MeshError

    case_path = args.case
    if args.command == "run" and args.restart and case_path is None:
        saved = Path(args.restart) / "case.toml"
        if not saved.is_file() and Path(args.restart).is_file():
            saved = Path(args.restart).parent.parent / "case.toml"
        case_path = str(saved)
    try:
        case = load_case(case_path, args.overrides)
    except CaseError as err:
        print(f"wavetank: {err}", file=sys.stderr)
        return 2
    if args.command == "show":
        print(case_to_toml(case), end="")
        return 0
    return _run(case, args)


def _run(case, args) -> int:
    from .output.checkpoint import CheckpointError, latest_checkpoint
    from .output.run_folder import RunFolder, RunFolderError

    if args.out:
        out = Path(args.out)
    elif args.restart:
        r = Path(args.restart)
        out = r.parent.parent if r.is_file() else (r.parent if r.name == "checkpoints" else r)
    else:
        out = Path("runs") / case.run.name
    # the folder is claimed before the model is built, so a second run refuses at once
    try:
        same = True
        if args.restart:
            ck = latest_checkpoint(args.restart).resolve()
            src = ck.parent.parent if ck.parent.name == "checkpoints" else ck.parent
            same = src == out.resolve()
        folder = RunFolder.claim(out, restart=bool(args.restart) and same,
                                 overwrite=args.overwrite, take_over=args.take_over_lock)
    except CheckpointError as err:
        print(f"wavetank: cannot restart: {err}", file=sys.stderr)
        return 2
    except RunFolderError as err:
        print(f"wavetank: {err}", file=sys.stderr)
        return 2
    try:
        return _run_claimed(case, args, out, folder)
    finally:
        folder.release()


def _run_claimed(case, args, out, folder) -> int:
    from .build import build_model
    from .mesh import MeshError
    from .model import BlowUpError
    from .simulation import Simulation
    from .output.checkpoint import CheckpointError
    from .output.files import OutputError

    for note in folder.notes:
        print(f"wavetank: {note}", file=sys.stderr)
    try:
        model = build_model(case)
        sim = Simulation(case, out, model=model,
                         progress=not args.no_progress and case.output.progress,
                         restart=args.restart, folder=folder)
    except CheckpointError as err:
        print(f"wavetank: cannot restart: {err}", file=sys.stderr)
        return 2
    except (MeshError, ValueError) as err:
        print(f"wavetank: cannot set up the case: {err}", file=sys.stderr)
        return 2
    p = model.particles
    print(f"wavetank: {case.run.name}: {model.mesh.n_cells} cells, {p.n} particles "
          f"({p.count(0)} water, {p.count(1)} air), {sim.steps_planned} to t = "
          f"{case.time.end:g} s → {out}", file=sys.stderr)
    if sim.restart_from is not None:
        print(f"  restarting from {sim.restart_from}", file=sys.stderr)
    if model.wavemaker is not None:
        rep = model.wavemaker.report()
        print("  wavemaker: " + ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                                        for k, v in rep.items()), file=sys.stderr)
    try:
        summary = sim.run()
    except OutputError as err:
        print(f"wavetank: run stopped: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        from .output.files import describe_os_error
        print(f"wavetank: {describe_os_error(err)}", file=sys.stderr)
        return 1
    except BlowUpError as err:
        print(f"wavetank: run failed: {err}", file=sys.stderr)
        return 1
    keys = ["status", "steps", "wall_seconds", "period_theory", "period_measured",
            "energy_loss_after_4_periods", "amplitude_ratio_after_4_periods", "target_height",
            "crest_height_t8", "crest_position_t8", "crest_position_theory_t8",
            "celerity_measured", "celerity_theory", "volume_drift"] + WAVE_TRAIN_KEYS
    _print_figures(summary, keys)
    if summary["status"] != "completed":
        print(f"wavetank: {summary['reason']}", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
