"""Method study: the wave-train flume swept over kd, and lengthened to measure decay.

``--sweep`` measures the generated height against linear wavemaker theory for kd = 0.5, 1,
2, 2.5 and 3 (d = 0.5 m) with a piston and a flap hinged on the bed, each in a short flume
built from ``cases/regular_intermediate.toml`` at one resolution rule (stated in
:func:`sweep_case`), and writes ``research/results/wave_trains_sweep.json``. ``--refine``
multiplies the cells per wavelength, rows per wave height and particles per wave height
together (1.5: 60 cells per wavelength, 1.8 rows and 6 particles per H, as the cases run).
``--decay`` runs the sweep's flume lengthened to measure the settled train's decay per
wavelength (``wave_trains_decay.json``); with ``--auto LEVEL`` only the flume, the wave, the
gauges and the run time are the sweep's, and the tank chooses the rest (``numerics =
"wavetank"``, ``[resolution] level``: the mesh, particles, step, shift and damping zone).
Run from the repository root:

    python -m research.wave_train_sweep --sweep              # about 25 min on one core
    python -m research.wave_train_sweep --sweep --kd 2.5 --paddles piston
    python -m research.wave_train_sweep --sweep --refine 1.5
    python -m research.wave_train_sweep --decay --kd 2.5
    python -m research.wave_train_sweep --decay --kd 2 --wavelengths 9 --auto standard

Results and conclusions: docs/development/wave-trains.md.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from validation.wave_trains import _store, linear_theory, nls_theory
from wavetank import Simulation, load_case
from wavetank.diagnostics.wave_trains import SETTLE_PERIODS, gauge_positions
from wavetank.waves.linear import group_velocity, period_of

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "research" / "results"


SWEEP_KD = [0.5, 1.0, 2.0, 2.5, 3.0]


def sweep_case(kd: float, paddle: str, depth: float = 0.5, g: float = 9.81,
               per_height: float = 4.0, refine: float = 1.0) -> list[str]:
    """Overrides of ``regular_intermediate.toml`` for one kd. The rule (at ``refine`` = 1;
    ``refine`` multiplies the cells per wavelength, the rows per wave height and the particles
    per wave height together, as the cases' 1.5× resolution does): H = min(0.1 d,
    0.024 λ) (H/d ≤ 0.1, steepness ≤ 2.4%); 40 cells per wavelength, at least 1.2 rows per
    wave height with the still-water line on a row of nodes (the default transfer is not at
    rest when the surface cuts a row of cells: a still 0.5 m tank with the line 0.14 of a row
    off lost 2–3% of its surface volume in 10 s, on a row it changed by under 1%); air above
    to 0.7 m or more; cells at most 2 : 1; 4 particles per wave height (``per_height``,
    ``--particles-per-height``); Δt = T/800; a flume
    of 4 wavelengths (more where the groups are fast, below) with a damping zone of 1.5;
    gauges at 1 and 2 wavelengths, and an array at 1, 1.1 and 1.25 (Mansard & Funke's
    spacings) that splits off the reflected wave; run until 4 periods have passed the far
    gauge after the 3-period ramp and the group's travel."""
    k = kd / depth
    T = period_of(k, depth, g)
    lam = 2 * math.pi / k
    H = _sweep_wave_height(depth, lam)
    cg = group_velocity(k, depth, g)
    # the damping zone starts far enough out that a wave reflected there and again at the
    # paddle reaches the first gauge (1 λ) at least 4 periods after the fully ramped train
    # has settled there: 2 x_z / c_g − 2 T ≥ 5 T (2.5 λ for kd ≥ 2; 3.2 λ at kd = 0.5)
    x_zone = max(2.5 * lam, 3.5 * T * cg)
    L = x_zone + 1.5 * lam
    dy = _sweep_row_height(depth, H, refine)
    ny = int(math.ceil(0.7 / dy))
    height = ny * dy
    end = 3 * T + 2 * lam / cg + 6 * T
    return [f"domain.length={L:.6g}", f"domain.height={height:.9g}",
            f"mesh.nx={_sweep_nx(L, lam, dy, refine)}",
            f"mesh.ny={ny}", f"particles.spacing={H / (per_height * refine):.6g}",
            f"wavemaker.kind='{paddle}'",
            f"wavemaker.height={H:.6g}", f"wavemaker.period={T:.8g}",
            f"wavemaker.ramp={3 * T:.6g}", f"absorption.length={1.5 * lam:.6g}",
            f"time.dt={T / 800:.6g}", f"time.end={end:.6g}",
            f"gauges.x=[{lam * (1 + 1e-6):.6g}, {1.1 * lam:.6g}, {1.25 * lam:.6g}, "
            f"{2 * lam:.6g}]",
            f"gauges.array=[{lam * (1 + 1e-6):.6g}, {1.1 * lam:.6g}, {1.25 * lam:.6g}]",
            "gauges.near_array=[]", "probes.points=[]", "probes.wall_force=false", "output.fields_interval=0",
            "output.particles_interval=0", "output.plots=false", "output.progress=false",
            "checkpoint.interval=0"]


def _sweep_wave_height(depth: float, lam: float) -> float:
    """The sweep's wave height: H/d ≤ 0.1 and steepness H/λ ≤ 2.4%."""
    return min(0.1 * depth, 0.024 * lam)


def _sweep_row_height(depth: float, H: float, refine: float) -> float:
    """The sweep's row height: at least 1.2 ``refine`` rows per wave height, a whole number of
    rows over the depth (the still water on a row of nodes)."""
    return depth / int(math.ceil(1.2 * refine * depth / H - 1e-9))


def _sweep_nx(length: float, lam: float, dy: float, refine: float) -> int:
    """40 ``refine`` cells per wavelength, and cells at most 2 : 1."""
    return int(round(max(40 * refine * length / lam, length / (2 * dy))))


def decay_case(kd: float, per_height: float = 4.0, wavelengths: float = 5.0,
               depth: float = 0.5, g: float = 9.81, refine: float = 1.0) -> list[str]:
    """The sweep's flume and resolution for one kd (piston), made long enough to measure how
    the settled train decays: a near array at 1, 1.1 and 1.25 wavelengths, gauges at every
    wavelength, a far array ending ``wavelengths`` + 1 out (at 0.75 of a wavelength before
    the 1.5-wavelength damping zone), run until 8 periods past the settled window's start
    (ramp + x_far / c_g + 8 T; ``wave_train_figures``)."""
    k = kd / depth
    T = period_of(k, depth, g)
    lam = 2 * math.pi / k
    cg = group_velocity(k, depth, g)
    x_far = (1 + wavelengths) * lam
    L = x_far + 0.75 * lam + 1.5 * lam
    near = [lam * (1 + 1e-6), 1.1 * lam, 1.25 * lam]
    far = [x_far - 0.25 * lam, x_far - 0.15 * lam, x_far]
    singles = [n * lam for n in range(2, int(wavelengths) + 1)]
    xs = sorted(set(round(x, 6) for x in near + singles + far))
    end = 3 * T + x_far / cg + (SETTLE_PERIODS + 8) * T
    base = sweep_case(kd, "piston", depth, g, per_height, refine)
    dy = _sweep_row_height(depth, _sweep_wave_height(depth, lam), refine)
    return base + [f"domain.length={L:.6g}",
                   f"mesh.nx={_sweep_nx(L, lam, dy, refine)}",
                   f"time.end={end:.6g}", f"gauges.x={[round(x, 6) for x in xs]}",
                   f"gauges.array={[round(x, 6) for x in far]}",
                   f"gauges.near_array={[round(x, 6) for x in near]}"]


DECAY_KEYS = ["kd", "settled_window", "height_at_gauges_settled",
              "first_harmonic_height_at_gauges_settled", "height_far_over_near_settled",
              "first_harmonic_far_over_near_settled", "incident_height_near_array",
              "incident_height_at_array", "incident_far_over_near", "reflection_coefficient",
              "reflection_coefficient_near_array", "target_height", "surface_volume_drift",
              "particles", "cells", "steps", "wall_seconds", "status",
              "reflection_coefficient_first_harmonic_at_array",
              "reflection_coefficient_first_harmonic_near_array",
              "incident_first_harmonic_far_over_near", "wavenumber_over_linear_at_array",
              "wavenumber_over_linear_near_array", "generated_first_harmonic_over_target"]
# the sweep's overrides that --auto leaves to the tank (the resolution rule and the preset)
AUTO_LEAVES = ("mesh.", "particles.", "time.dt=", "wavemaker.ramp=", "absorption.length=")


def auto_decay_case(kd: float, level, wavelengths: float, overrides=()):
    """:func:`decay_case`'s flume, wave, gauges and run time, with the mesh, particles, step,
    shift and damping zone chosen by ``numerics = "wavetank"`` at ``[resolution] level``."""
    import tempfile

    import tomli_w

    from benchmarks.time_to_solution import auto_case_data

    keep = [o for o in decay_case(kd, wavelengths=wavelengths) if not o.startswith(AUTO_LEAVES)]
    data = auto_case_data(ROOT / "cases" / "regular_intermediate.toml", level)
    data["gauges"].pop("reflection_array", None)      # the sweep's arrays are given
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "auto_decay.toml"
        p.write_text(tomli_w.dumps(data))
        return load_case(p, keep + list(overrides))


def decay(kds, out: Path, overrides, tag: str, path: Path, per_height: float,
          wavelengths: float, refine: float = 1.0, auto=None) -> dict:
    """Run :func:`decay_case` (with ``auto``, :func:`auto_decay_case` at that level) for each
    kd; store the settled figures (and linear theory's)."""
    report = {}
    for kd in kds:
        if auto is not None:
            case = auto_decay_case(kd, auto, wavelengths, overrides)
        else:
            case = load_case(ROOT / "cases" / "regular_intermediate.toml",
                             decay_case(kd, per_height, wavelengths, refine=refine)
                             + list(overrides))
        name = f"decay_kd{kd:g}" + (f"_auto_{auto}" if auto is not None else "") \
            + (f"_{tag}" if tag else "")
        s = Simulation(case, out / name, overwrite=True).run()
        r = {k: s.get(k) for k in DECAY_KEYS}
        far, near = r.get("incident_height_at_array"), r.get("incident_height_near_array")
        if far and near:
            n = wavelengths - 0.25      # between the arrays' middles, in wavelengths
            r["incident_decay_per_wavelength"] = 1.0 - (far / near) ** (1.0 / n)
        r["linear_theory"] = linear_theory(case, gauge_positions(out / name))
        r["nls_theory"] = nls_theory(case, gauge_positions(out / name))
        r.update({"overrides": list(overrides), "particles_per_height": per_height * refine,
                  "refine": refine, "wavelengths": wavelengths})
        if auto is not None:
            r.update(level=auto, particles_per_height=None, refine=None,
                     derived={d.key: d.value for d in case.derived})
        print(name, json.dumps({k: r.get(k) for k in (
            "incident_far_over_near", "incident_decay_per_wavelength",
            "height_far_over_near_settled", "reflection_coefficient", "wall_seconds")}),
            flush=True)
        report = _store(path, name, r)
    return report


def sweep(kds, paddles, out: Path, overrides, tag: str = "", path: Path | None = None,
          per_height: float = 4.0, refine: float = 1.0) -> dict:
    path = path or RESULTS / "wave_trains_sweep.json"
    report = {}
    for paddle in paddles:
        for kd in kds:
            case = load_case(ROOT / "cases" / "regular_intermediate.toml",
                             sweep_case(kd, paddle, per_height=per_height, refine=refine)
                             + list(overrides))
            name = f"{paddle}_kd{kd:g}" + (f"_{tag}" if tag else "")
            s = Simulation(case, out / f"sweep_{name}", overwrite=True).run()
            h = s.get("height_at_gauges", {})
            r = {"status": s["status"], "kd": s.get("kd"), "paddle": paddle,
                 "target_height": s.get("target_height"),
                 "height_over_target_1_wavelength": s.get("generated_height_over_target"),
                 "height_over_target_2_wavelengths": h.get(f"x{2 * s['wavelength']:.6g}"),
                 "height_at_gauges": h,
                 "first_harmonic_over_target_1_wavelength":
                     s.get("generated_first_harmonic_over_target"),
                 "first_harmonic_height_at_gauges": s.get("first_harmonic_height_at_gauges"),
                 "second_over_first_harmonic_at_gauges":
                     s.get("second_over_first_harmonic_at_gauges"),
                 "mean_level_at_gauges": s.get("mean_level_at_gauges"),
                 "incident_height_over_target": (s["incident_height_at_array"] / s["target_height"]
                                                 if s.get("incident_height_at_array") else None),
                 "reflection_coefficient": s.get("reflection_coefficient"),
                 "incident_first_harmonic_over_target": (
                     s["incident_first_harmonic_height_at_array"] / s["target_height"]
                     if s.get("incident_first_harmonic_height_at_array") else None),
                 "reflection_coefficient_first_harmonic":
                     s.get("reflection_coefficient_first_harmonic_at_array"),
                 "wavenumber_over_linear": s.get("wavenumber_over_linear_at_array"),
                 "surface_volume_drift": s.get("surface_volume_drift"),
                 "height_to_stroke": s["wavemaker"]["height_to_stroke"],
                 "stroke": s["wavemaker"]["stroke"], "cells": s["cells"],
                 "particles": s["particles"], "steps": s["steps"],
                 "wall_seconds": s["wall_seconds"], "overrides": list(overrides),
                 "particles_per_height": per_height * refine, "refine": refine,
                 "gauge_method": case.gauges.method}
            print(paddle, kd, json.dumps({k: r[k] for k in (
                "height_over_target_1_wavelength", "height_over_target_2_wavelengths",
                "first_harmonic_over_target_1_wavelength", "incident_height_over_target",
                "reflection_coefficient", "incident_first_harmonic_over_target",
                "reflection_coefficient_first_harmonic", "wall_seconds")}), flush=True)
            report = _store(path, name, r)
    return report


def _level(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", action="store_true", help="generated height for kd 0.5 to 3")
    ap.add_argument("--decay", action="store_true", help="the settled train's decay over "
                    "--wavelengths in the sweep's flume, lengthened (wave_trains_decay.json)")
    ap.add_argument("--kd", nargs="+", type=float, default=SWEEP_KD)
    ap.add_argument("--paddles", nargs="+", default=["piston", "flap"],
                    choices=["piston", "flap"])
    ap.add_argument("--particles-per-height", type=float, default=4.0,
                    help="the sweep's particles per wave height (default 4)")
    ap.add_argument("--refine", type=float, default=1.0,
                    help="multiply the cells per wavelength, rows per wave height and "
                    "particles per wave height (the cases run at 1.5)")
    ap.add_argument("--wavelengths", type=float, default=5.0)
    ap.add_argument("--auto", default=None, help="--decay: the tank chooses the mesh, "
                    "particles, step, shift and zone at this [resolution] level")
    ap.add_argument("--tag", default="", help="suffix of the entries' names (with --set)")
    ap.add_argument("--report", default=None, help="the JSON the figures go to (default: "
                    "research/results/wave_trains_sweep.json or wave_trains_decay.json)")
    ap.add_argument("--out", default=str(ROOT / "research" / "out" / "wave_trains"))
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.decay:
        decay(args.kd, out, args.overrides, args.tag,
              Path(args.report) if args.report else RESULTS / "wave_trains_decay.json",
              args.particles_per_height, args.wavelengths, args.refine,
              _level(args.auto) if args.auto else None)
        return 0
    if args.sweep:
        sweep(args.kd, args.paddles, out, args.overrides, args.tag,
              Path(args.report) if args.report else None, args.particles_per_height,
              args.refine)
        return 0
    ap.error("give --sweep or --decay")


if __name__ == "__main__":
    sys.exit(main())
