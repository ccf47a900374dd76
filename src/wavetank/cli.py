"""``wavetank run [CASE] [--out DIR] [--set key=value ...] [--restart DIR]``.

Bad input exits with status 2 and one message (no traceback); a run that blows up exits with
status 1 after writing ``summary.json`` with ``"status": "failed"``.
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
                   "the case saved in DIR is used; outputs go on in DIR unless --out is given")
    s = sub.add_parser("show", help="print the resolved case (defaults filled in) and exit")
    s.add_argument("case", nargs="?")
    s.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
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
    from .build import build_model
    from .mesh import MeshError
    from .model import BlowUpError
    from .simulation import Simulation

    from .output.checkpoint import CheckpointError

    if args.out:
        out = Path(args.out)
    elif args.restart:
        r = Path(args.restart)
        out = r.parent.parent if r.is_file() else (r.parent if r.name == "checkpoints" else r)
    else:
        out = Path("runs") / case.run.name
    try:
        model = build_model(case)
        sim = Simulation(case, out, model=model,
                         progress=not args.no_progress and case.output.progress,
                         restart=args.restart)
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
    except OSError as err:
        print(f"wavetank: {err}", file=sys.stderr)
        return 2
    except BlowUpError as err:
        print(f"wavetank: run failed: {err}", file=sys.stderr)
        return 1
    keys = ["status", "steps", "wall_seconds", "period_theory", "period_measured",
            "energy_loss_after_4_periods", "amplitude_ratio_after_4_periods", "target_height",
            "crest_height_t8", "crest_position_t8", "crest_position_theory_t8",
            "celerity_measured", "celerity_theory", "volume_drift"]
    for k in keys:
        if k in summary and summary[k] is not None:
            v = summary[k]
            print(f"  {k:34s} {v:.6g}" if isinstance(v, float) else f"  {k:34s} {v}",
                  file=sys.stderr)
    if summary["status"] != "completed":
        print(f"wavetank: {summary['reason']}", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
