"""What each setting of the particle shift (and a finer mesh) costs a wave at regular_intermediate's
former resolution, and how the cost falls as the mesh and the particles are refined together.

Runs ``cases/standing_wave_kd1.toml`` (one wavelength of a kd = 1 basin, a = 0.025 m, the
flume's former 40 × 20 cells per wavelength and 0.0125 m particles, Δt = 0.002 s, 10 periods;
the flume now runs at ``refine_1.5``'s 60 × 30 and 1/120 m) once
per variant and records, every 0.02 s, what ``dissipation.Recorder`` records (the fundamental
a1 of the water column heights the mesh sees, the wave energy E_wave = kinetic + column
potential over its initial value, the velocity scatter). For each variant it writes:

* ``a1_ratio_per_period``: (last peak / first)^(1 / periods between them), the peaks being
  |a1|'s largest within ±0.15 T of each half period n T / 2 whose window lies in the record
  (0 to 9.5 T here);
* ``a1_peaks``: those peaks (m); ``wave_energy_after_10_periods``: E_wave(10 T);
* ``decay_rate_per_period_fit``: 1 − exp(−γ T) of the damped-cosine fit (as dissipation.py);
* status, wall time, steps.

into ``research/results/shift_dissipation.json`` (``--report``) as each run ends. About a
minute a run on one thread.

    python -m research.shift_dissipation                       # every variant
    python -m research.shift_dissipation --variants defaults,no_shift
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from wavetank import Simulation, load_case
from wavetank.diagnostics.analysis import fit_standing_wave, standing_wave_omega
from wavetank.model import BlowUpError
from wavetank.output.files import atomic_write_json

ROOT = Path(__file__).resolve().parents[1]
from research.dissipation import Recorder

CASE = ROOT / "cases" / "standing_wave_kd1.toml"
VARIANTS = {
    "defaults": [],                                   # free shift, τ = 0.1 s
    "no_shift": ["particles.shift_time=0"],
    "free_tau1": ["particles.shift_time=1.0"],
    "free_slow4": ["particles.shift_slow_time=4"],    # only the slow shift of the counts
    "tangential_vc1": ["particles.shift_surface=tangential",
                       "solver.volume_correction_time=1"],
    "carry_velocity": ["particles.shift_carry_velocity=true"],
    # the default shift on finer meshes under the same particles
    "mesh_nx50": ["mesh.nx=50"],
    "mesh_nx60": ["mesh.nx=60"],
    "mesh_ny24": ["mesh.ny=24"],
    "mesh_ny30": ["mesh.ny=30"],
    # finer particles under the same mesh
    "particles_0.01": ["particles.spacing=0.01"],
    # mesh and particles refined together (cells per particle kept; the still water stays on
    # a row of nodes: 12, 15, 18, 24 rows over the depth)
    "refine_1.25": ["mesh.nx=50", "mesh.ny=25", "particles.spacing=0.01"],
    "refine_1.5": ["mesh.nx=60", "mesh.ny=30", "particles.spacing=0.008333333333333333"],
    "refine_2": ["mesh.nx=80", "mesh.ny=40", "particles.spacing=0.00625"],
    # refine_1.5's rectangles, each crossed into four triangles (a mirror-symmetric mesh), with
    # the particles per triangle of refine_1.5 (10.4; with its own particles, 5.2 per
    # triangle, the energy doubled by 2.9 s and mesh.diagonal = 'crossed' now refuses them)
    "refine_1.5_crossed": ["mesh.nx=60", "mesh.ny=30", "mesh.diagonal='crossed'",
                           "particles.spacing=0.0058823529"],
    # refine_1.5 with the moment-corrected vertex averaging away from the surface
    "refine_1.5_moments_inside": ["mesh.nx=60", "mesh.ny=30",
                                  "particles.spacing=0.008333333333333333",
                                  "transfer.vertex_averaging='moments_inside'"],
    # irregular_jonswap's cells (0.077 m × 0.05 m, 0.8 m high) at a = Hs / 2: kd = 1 and the
    # 0.7 Hz component (wavelength 2.645 m), where that sea gains energy along the flume
    "irr_kd1": ["domain.height=0.8", "mesh.ny=16", "mesh.nx=41", "initial.amplitude=0.02"],
    "irr_f07": ["domain.height=0.8", "mesh.ny=16", "mesh.nx=34", "initial.amplitude=0.02",
                "domain.length=2.645", "initial.wavelength=2.645",
                "gauges.x=[0.0, 1.3225, 2.645]"],
}


def run_one(name: str, overrides: list[str], out: Path) -> dict:
    case = load_case(CASE, ["output.progress=false", "output.plots=false",
                            "checkpoint.interval=0", *VARIANTS[name], *overrides])
    sim = Simulation(case, out / name, overwrite=True)
    rec = Recorder(case, 0.02, case.time.dt)
    rec(sim.model)
    sim.add_callback(rec.every, rec)
    t0 = time.perf_counter()
    try:
        s = sim.run()
        status, reason = s["status"], None
    except BlowUpError as err:
        status, reason = "failed", str(err).splitlines()[0]
    wall = time.perf_counter() - t0
    t, ke, _, pe_wave, a1, scatter = (np.array(c) for c in zip(*rec.rows))
    omega = standing_wave_omega(rec.k, case.initial.depth, case.fluid.gravity)
    T = 2 * math.pi / omega
    # half periods whose whole ±0.15 T window is in the record (the simulated period is
    # about 1% longer than linear theory's, so the last peaks come late)
    peaks = [float(np.max(np.abs(a1[np.abs(t - n * T / 2) < 0.15 * T])))
             for n in range(int((t[-1] - 0.15 * T) / (T / 2)) + 1)]
    n_half = len(peaks) - 1
    e_wave = (ke + pe_wave) / (ke[0] + pe_wave[0])
    r = {"status": status, "reason": reason, "overrides": VARIANTS[name] + overrides,
         "wall_seconds": wall, "steps": sim.model.n_steps, "period_theory": T,
         "a1_peaks": peaks,
         "a1_ratio_per_period": (peaks[-1] / peaks[0]) ** (2.0 / n_half) if n_half else None,
         "half_periods": n_half,
         "wave_energy_after_10_periods": (float(e_wave[np.argmin(np.abs(t - 10 * T))])
                                          if t[-1] >= 10 * T - 0.05 else None),
         "scatter_last": float(scatter[-1])}
    if status == "completed":
        fit = fit_standing_wave(t, a1, omega)
        r["decay_rate_per_period_fit"] = 1.0 - math.exp(-fit["decay_rate"] * T)
        r["period_fit_over_theory"] = fit["period"] / T
    return r


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--out", default=str(ROOT / "research" / "out" / "shift_dissipation"))
    ap.add_argument("--report", default=str(ROOT / "research" / "results" /
                                            "shift_dissipation.json"))
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    help="extra case overrides for every run (e.g. time.end=1)")
    args = ap.parse_args(argv)
    out, path = Path(args.out), Path(args.report)
    out.mkdir(parents=True, exist_ok=True)
    for name in args.variants.split(","):
        if name not in VARIANTS:
            ap.error(f"unknown variant {name!r}; known: {', '.join(VARIANTS)}")
        r = run_one(name, args.overrides, out)
        report = json.loads(path.read_text()) if path.exists() else {}
        report[name] = r
        atomic_write_json(path, report)
        print(name, json.dumps({k: r[k] for k in ("status", "a1_ratio_per_period",
                                                  "wave_energy_after_10_periods",
                                                  "wall_seconds")}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
