"""A shallow, steep wave's energy gain at coarse steps, in a closed basin (issue #30).

A standing wave of the wave-train rule's cells and particles at ``standard`` (d = 0.5 m, 1.8
rows per wave height, cells at most 2 : 1, 0.00833 m particles, ``numerics = "wavetank"`` with
the free shift) in a basin one wavelength long, with no paddle and no damping zone: whatever
energy it gains, the method made. kd = 0.5 with a = 2.5 cm is the decay flume's wave (H λ² / d³
= 15.8); kd = 1 on the same cells is ``regular_intermediate``'s (3.8). The ``jonswap_*``
variants put the JONSWAP sea's peak wave (kd = 1.02, a = Hs / 2 = 2 cm) on that flume's cells
at the automatic level (553 x 40 over 24.6 x 0.8 m) and as shipped (480 x 24), with particle
spacings from 6.4 to 14.4 per triangle and each shift mode. Each variant runs
``--periods`` periods at a fixed step; per two periods the script keeps the water's energy
E / E0 and the half range of the surface at the wall, and fits the energy's growth per period
over all but the first two periods (the start-up).

    python -m research.steep_train_gain                  # every variant, about 40 min
    python -m research.steep_train_gain --only kd0.5_dt8 --only kd1_dt8
    python -m research.steep_train_gain --analyse-only   # re-read the run folders

Writes ``research/results/steep_train_gain.json``.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEPTH = 0.5
G = 9.81


def basin(kd: float, dt: float, alpha: float = 0.02, periods: float = 20.0,
          cells: tuple | None = None, spacing: float = 0.05 / 6.0,
          amplitude: float = 0.025, particles: dict | None = None) -> dict:
    """The closed basin of one wavelength at kd with the rule's standard cells (d = 0.5 m), or
    with ``cells = (dx, dy, height)`` (a flume's cells, the basin's length rounded to them)."""
    lam = 2.0 * math.pi * DEPTH / kd
    if cells is None:
        height = 0.708333333 if kd < 0.75 else 0.8333333333333334
        ny = 26 if kd < 0.75 else 30
        nx = int(round(lam / min(lam / 60.0, 2.0 * 0.05 / 1.8)))   # 60 per λ, 2 : 1 on H / 1.8
    else:
        dx, dy, height = cells
        nx, ny = int(round(lam / dx)), int(round(height / dy))
    T = period(kd)
    return {
        "numerics": "wavetank",
        "domain": {"length": lam, "height": height},
        "mesh": {"kind": "structured", "nx": nx, "ny": ny, "diagonal": "right"},
        "initial": {"depth": DEPTH, "surface": "cosine", "amplitude": amplitude,
                    "wavelength": lam},
        "particles": {"spacing": spacing, "shift_surface": "free", **(particles or {})},
        "transfer": {"pic_fraction": alpha},
        "boundaries": {"top": "open"},
        "time": {"step": "fixed", "dt": dt, "end": round(periods * T, 3)},
        "gauges": {"x": [0.0, lam / 2.0, lam]},
        "guard": {"max_energy_growth": 5.0},
        "output": {"interval": 0.02, "fields_interval": 0, "particles_interval": 0,
                   "plots": False, "progress": False},
        "run": {"name": f"basin_kd{kd:g}"},
    }


def period(kd: float) -> float:
    k = kd / DEPTH
    return 2.0 * math.pi / math.sqrt(G * k * math.tanh(kd))


# irregular_jonswap's cells: at the automatic level (553 x 40 over 24.6 x 0.8 m) and as
# shipped (480 x 24); its peak kd (Tp = 1.6 s) and a = Hs / 2
JONSWAP_KD = 1.02
JONSWAP_AUTO = (24.6 / 553, 0.02, 0.8)
JONSWAP_SHIPPED = (24.6 / 480, 0.8 / 24, 0.8)


def _jonswap(spacing: float, dt: float = 0.008, cells: tuple = JONSWAP_AUTO,
             **particles) -> tuple:
    """A VARIANTS entry: the JONSWAP sea's peak wave (a = 2 cm) on ``cells`` for 20 periods."""
    return (JONSWAP_KD, dt, 0.02, 20.0, {"cells": cells, "spacing": spacing,
                                          "amplitude": 0.02, "particles": particles})


# name: (kd, Δt, α, periods[, basin's keyword arguments])
VARIANTS = {
    "kd0.5_dt4": (0.5, 0.004, 0.02, 20.0),
    "kd0.5_dt8": (0.5, 0.008, 0.02, 20.0),
    "kd0.5_dt11": (0.5, 0.011, 0.02, 20.0),
    "kd0.5_dt14": (0.5, 0.014, 0.02, 20.0),
    "kd0.5_dt8_alpha0.04": (0.5, 0.008, 0.04, 10.0),
    "kd0.5_dt14_alpha0.07": (0.5, 0.014, 0.07, 10.0),
    "kd1_dt4": (1.0, 0.004, 0.02, 18.5),
    "kd1_dt8": (1.0, 0.008, 0.02, 18.5),
    # the JONSWAP flume's cells with its shipped particles (6.4 per triangle on the automatic
    # cells), the automatic level's (10), 12 and 14.4 per triangle, the shipped cells (12.3)
    "jonswap_auto_cells_p8.33": _jonswap(0.05 / 6.0),
    "jonswap_auto_cells_p6.67": _jonswap(0.02 / 3.0),
    "jonswap_auto_cells_p6.09": _jonswap(0.00609),
    "jonswap_auto_cells_p5.56": _jonswap(0.05 / 9.0),
    "jonswap_shipped_cells_p8.33": _jonswap(0.05 / 6.0, cells=JONSWAP_SHIPPED),
    # 6.4 per triangle at half the step, on cells of the same area stood upright (4.8
    # particle rows a cell), without the shift, with the shift carrying the velocity along,
    # and with the other two shift modes
    "jonswap_auto_cells_p8.33_dt4": _jonswap(0.05 / 6.0, dt=0.004),
    "jonswap_upright_cells_p8.33": _jonswap(0.05 / 6.0, cells=(JONSWAP_AUTO[0] / 2.0, 0.04,
                                                               0.8)),
    "jonswap_auto_cells_p8.33_noshift": _jonswap(0.05 / 6.0, shift_time=0.0),
    "jonswap_auto_cells_p8.33_carry": _jonswap(0.05 / 6.0, shift_carry_velocity=True),
    "jonswap_auto_cells_p8.33_tangential": _jonswap(0.05 / 6.0, shift_surface="tangential"),
    "jonswap_auto_cells_p8.33_water": _jonswap(0.05 / 6.0, shift_surface="water"),
    # regular_intermediate's cells at standard (0.052 x 0.028 m) with 6.4 per triangle
    "kd1_dt8_p10.6": (1.0, 0.008, 0.02, 18.5, {"spacing": 0.0106}),
}


def analyse(run: Path, kd: float, dt: float) -> dict:
    """Energy and wall amplitude per two periods, and the energy's growth per period."""
    from wavetank.output.timeseries import read_csv_series

    T = period(kd)
    ec, e = read_csv_series(run / "energy.csv")
    gc, g = read_csv_series(run / "gauges.csv")
    t, E = e[:, 0], e[:, ec.index("total")]
    tg, wall = g[:, 0], g[:, 1]
    n = int(t[-1] // (2.0 * T))
    energy, amp = [], []
    for k in range(n):
        m = (tg >= 2 * k * T) & (tg < 2 * (k + 1) * T)
        amp.append(float(0.5 * (wall[m].max() - wall[m].min())))
        energy.append(float(np.interp(2 * (k + 1) * T, t, E)))
    keep = t >= 2.0 * T
    # the energy relative to still water goes negative where unshifted particles crowd (the
    # potential energy's reference is the seeded density): the wall's range tells then
    slope = np.polyfit(t[keep] / T, np.log(E[keep]), 1)[0] \
        if keep.sum() > 10 and E[keep].min() > 0 else None
    amp_slope = np.polyfit(2.0 * np.arange(1, len(amp)), np.log(amp[1:]), 1)[0] \
        if len(amp) > 3 and min(amp) > 0 else None
    import tomllib
    case = tomllib.loads((run / "case.toml").read_text())
    L, H = case["domain"]["length"], case["domain"]["height"]
    dx, dy = L / case["mesh"]["nx"], H / case["mesh"]["ny"]
    h = math.sqrt(dx * dy)
    s = case["particles"]["spacing"]
    height = 2.0 * case["initial"]["amplitude"]
    return {"kd": kd, "dt": dt, "period": T, "steps_per_period": T / dt,
            "gravity_number": dt / math.sqrt(h / G),
            "ursell": height * (2 * math.pi * DEPTH / kd) ** 2 / DEPTH ** 3,
            "cell": [dx, dy], "particle_spacing": s,
            "particles_per_triangle": 0.5 * dx * dy / s ** 2,
            "particle_rows_per_cell_row": dy / s,
            "alpha": case["transfer"]["pic_fraction"],
            "t_end": float(t[-1]), "energy_every_2_periods": energy,
            "wall_half_range_every_2_periods": amp,
            "energy_growth_per_period": None if slope is None else float(math.expm1(slope)),
            "wall_range_growth_per_period": None if amp_slope is None
            else float(math.expm1(amp_slope))}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", default=[], help="variants to run")
    ap.add_argument("--out", default=str(ROOT / "research" / "out" / "steep_train_gain"))
    ap.add_argument("--analyse-only", action="store_true", help="re-read the run folders")
    ap.add_argument("--report", default=str(ROOT / "research" / "results"
                                            / "steep_train_gain.json"))
    args = ap.parse_args(argv)
    import json

    from wavetank import Simulation
    from wavetank.case import case_from_dict
    from wavetank.output.files import atomic_write_json

    report = Path(args.report)
    results = json.loads(report.read_text()) if report.exists() else {}
    for name in args.only or list(VARIANTS):
        kd, dt, alpha, periods, *extra = VARIANTS[name]
        run = Path(args.out) / name
        if not args.analyse_only:
            case = case_from_dict(basin(kd, dt, alpha, periods, **(extra[0] if extra else {})))
            try:
                Simulation(case, run, overwrite=True).run()
            except Exception as err:               # a blow-up: keep what was written
                print(f"{name}: {type(err).__name__}: {err}")
        if not (run / "energy.csv").exists():
            continue
        results[name] = analyse(run, kd, dt)
        r = results[name]
        eg, ag = r["energy_growth_per_period"], r["wall_range_growth_per_period"]
        print(f"{name:24s} G {r['gravity_number']:.3f}  growth per period: energy "
              + ("-" if eg is None else f"{eg:+.4f}") + ", wall range "
              + ("-" if ag is None else f"{ag:+.4f}") + "  E: "
              + " ".join(f"{x:.3f}" for x in r["energy_every_2_periods"]), flush=True)
        report.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(report, results)
    return results


if __name__ == "__main__":
    main()
