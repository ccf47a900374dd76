"""Regular and irregular wave trains (issue #8): generated height against the target, height
along the flume, reflection from the damping zone, and the measured spectrum of a JONSWAP sea.

Runs ``cases/regular_intermediate.toml`` (kd = 1.0), ``cases/regular_deep.toml`` (kd = 2.5) and
``cases/irregular_jonswap.toml`` at their resolution (stated in each file as cells and particles
per wavelength and per wave height) and writes, for each, the run's folder (gauges, probes,
``height_along_flume.png``, ``spectrum.png``) under ``--out`` and the figures into
``wave_trains.json`` there and in ``validation/results/``. About 5 min per case on two cores.

    python validation/wave_trains.py                      # all three
    python validation/wave_trains.py --cases regular_deep --set time.end=20
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from wavetank import Simulation, load_case
from wavetank.output.files import atomic_write_json

ROOT = Path(__file__).resolve().parents[1]
CASES = ["regular_intermediate", "regular_deep", "irregular_jonswap"]
KEYS = ["status", "kd", "wavelength", "target_height", "generated_height",
        "generated_height_over_target", "generated_height_gauge", "height_far_over_near",
        "height_far_gauge", "wavelengths_between", "height_at_gauges",
        "peak_frequency_at_gauges", "reflection_coefficient", "incident_height_at_array",
        "max_abs_surface_volume_drift", "volume_drift", "particles", "cells", "steps",
        "wall_seconds", "wavemaker"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=CASES, choices=CASES)
    ap.add_argument("--out", default=str(ROOT / "validation" / "out" / "wave_trains"))
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = ROOT / "validation" / "results"
    report_path = results / "wave_trains.json"
    report = json.loads(report_path.read_text()) if report_path.exists() else {}
    for name in args.cases:
        case = load_case(ROOT / "cases" / f"{name}.toml",
                         ["output.progress=false"] + args.overrides)
        s = Simulation(case, out / name).run()
        r = {k: s.get(k) for k in KEYS}
        r["overrides"] = args.overrides
        for k in ("target_peak_frequency", "spectral_bin"):
            if k in s:
                r[k] = s[k]
        report[name] = r
        print(name, json.dumps({k: r[k] for k in ("generated_height_over_target",
                                                   "height_far_over_near",
                                                   "reflection_coefficient", "wall_seconds")}),
              flush=True)
        for png in ("height_along_flume.png", "spectrum.png"):
            if (out / name / png).exists():
                shutil.copy(out / name / png, results / f"wave_trains_{name}_{png}")
        atomic_write_json(report_path, report)
        atomic_write_json(out / "wave_trains.json", report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
