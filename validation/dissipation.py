"""Numerical dissipation of the standing wave per transfer, at three resolutions (issue #5 item 3).

Runs ``cases/standing_wave.toml`` (Table 1: a = 0.5 m, L = 20 m, d = 5 m, 4 periods) for each
registered transfer variant at three resolutions, refining mesh, particles and Δt together
(cells per side × 2, particle spacing / 2, Δt / 2, so ~78 particles per cell and the same
Courant number on each):

    coarse  20 × 10 × 2 cells, Δx_p = 0.08 m, Δt = 0.004 s
    medium  40 × 20 × 2 cells, Δx_p = 0.04 m, Δt = 0.002 s
    fine    80 × 40 × 2 cells, Δx_p = 0.02 m, Δt = 0.001 s   (Table 1 itself)

For each run it records, every ``--sample`` seconds:

* ``E/E0``: the water particles' energy (kinetic + potential, as the paper's Fig. 4), over the
  initial potential budget E0 = ρ g a² L / 4;
* ``a1``: the amplitude of the fundamental, the projection of the surface profile η(x) (the
  gauges' hat kernel, 1 m apart) onto cos(kx), which the second harmonic does not leak into;
* ``com``: the part of E/E0 that is only the water particles' mean height moving (crowding
  or spreading of the particles, M g Δȳ / E0): the wave did not lose or gain it;
* ``scatter``: the particle-velocity scatter about the mesh field, rms over the water
  particles of |u_p − ũ(x_p)| over the rms of |ũ(x_p)| (FLIP noise: it must not grow).

and writes into ``--out`` (default ``validation/out/dissipation``) ``dissipation.json`` (per
variant and resolution: the energy loss after 4 periods, the period and the decay of a1 from a
damped-cosine fit, the amplitude ratio of a1 after 4 periods, the COM part, the scatter at the
start and end, wall time and steps; per variant the observed convergence rate of the loss,
log2(loss_coarse / loss_medium) and log2(loss_medium / loss_fine)) and ``dissipation.png``.

Cost: the fine runs are Table 1 (15 000 steps, about 5 min each on two cores); the medium and
coarse ones take about 30 s and 5 s.

    python validation/dissipation.py                          # all variants, all resolutions
    python validation/dissipation.py --levels coarse,medium   # a quicker look
    python validation/dissipation.py --variants mass
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wavetank import Simulation, load_case
from wavetank.diagnostics.analysis import fit_standing_wave, standing_wave_omega
from wavetank.diagnostics.gauges import surface_profile
from wavetank.output.timeseries import read_csv_series
from wavetank.particles.state import WATER
from wavetank.simulation import Every
from wavetank.transfer.m2p_kernels import interpolate_at_particles

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "standing_wave.toml"

#: the registered transfers (issue #5 item 1): the paper's as printed, and the two variants
#: wavetank adds behind the same interface
VARIANTS = {
    "paper": ["transfer.weighting=unweighted", "transfer.vertex_weighting=area"],
    "mass": ["transfer.weighting=mass", "transfer.vertex_weighting=area"],
    "mass_vmass": ["transfer.weighting=mass", "transfer.vertex_weighting=mass"],
}
LEVELS = {
    "coarse": (20, 10, 0.08, 0.004),
    "medium": (40, 20, 0.04, 0.002),
    "fine": (80, 40, 0.02, 0.001),
}
PAPER = {"energy_loss_after_4_periods": 0.40, "period_theory_s": 3.737}


class Recorder:
    """Samples a1, the water particles' mean height and the velocity scatter of a running Model."""

    def __init__(self, case, sample: float, dt: float):
        self.k = case.initial.wavenumber(case.domain.length)
        self.L = case.domain.length
        self.d = case.initial.depth
        self.every = Every(max(1, int(round(sample / dt))))
        self.rows: list[tuple[float, float, float, float]] = []

    def __call__(self, model) -> None:
        p = model.particles
        water = p.phase[: p.n] == WATER
        x, eta = surface_profile(p, 0.0, self.L, 0.1, 1.0, self.d)
        a1 = 2.0 * np.trapezoid(eta * np.cos(self.k * x), x) / self.L
        ybar = float(p.pos[: p.n][water, 1].mean())
        scatter = float("nan")
        if model.last is not None and model.last.cell_u is not None:
            vu = model.averager(model.last.cell_u, model.wall_velocity,
                                model.last.cell_rho if model.vertex_mass_weighted else None)
            ui = np.empty((p.n, 2))
            interpolate_at_particles(p.pos[: p.n], p.cell[: p.n], model.mesh.inverse_maps,
                                     model.mesh.triangles, model.last.cell_u, vu, ui)
            dev = p.vel[: p.n][water] - ui[water]
            ref = math.sqrt(np.mean(np.sum(ui[water] ** 2, axis=1)))
            if ref > 0:
                scatter = math.sqrt(np.mean(np.sum(dev ** 2, axis=1))) / ref
        self.rows.append((model.time, a1, ybar, scatter))


def run_one(variant: str, level: str, out: Path, overrides: list[str], sample: float) -> dict:
    nx, ny, dxp, dt = LEVELS[level]
    case = load_case(CASE, VARIANTS[variant] + [
        f"mesh.nx={nx}", f"mesh.ny={ny}", f"particles.spacing={dxp}", f"time.dt={dt}",
        "time.step=fixed", "output.fields_interval=0", "output.particles_interval=0",
        "output.progress=false", "output.plots=false", *overrides])
    sim = Simulation(case, out)
    rec = Recorder(case, sample, dt)
    rec(sim.model)                                   # t = 0, before the first step
    sim.add_callback(rec.every, rec)
    t0 = time.perf_counter()
    s = sim.run()
    wall = time.perf_counter() - t0
    t, a1, ybar, scatter = (np.array(c) for c in zip(*rec.rows))
    cols, e = read_csv_series(out / "energy.csv")
    te = e[:, 0]
    E = e[:, cols.index("total")]                    # already over E0 (the potential budget)
    a, L, g = case.initial.amplitude, case.domain.length, case.fluid.gravity
    rho = case.fluid.rho_water
    E0 = rho * g * a * a * L / 4.0
    mass = rho * case.initial.depth * L              # the water's mass per metre width
    com = mass * g * (ybar - ybar[0]) / E0
    omega = standing_wave_omega(rec.k, case.initial.depth, g)
    T = 2.0 * math.pi / omega
    fit = fit_standing_wave(t, a1, omega)
    i4 = int(np.argmin(np.abs(te - 4.0 * T)))
    j4 = int(np.argmin(np.abs(t - 4.0 * T)))
    loss = float(E[0] - E[i4]) / float(E[0])
    return {
        "variant": variant, "level": level, "cells": [nx, ny], "particle_spacing": dxp, "dt": dt,
        "status": s.get("status"), "steps": s.get("steps"), "particles": s.get("particles"),
        "wall_seconds": wall,
        "energy_loss_after_4_periods": loss,
        "com_part_after_4_periods": float(com[j4]),
        "energy_loss_after_4_periods_without_com": loss + float(com[j4]) / float(E[0]),
        "a1_period": fit["period"], "period_theory": T,
        "a1_period_error": fit["period"] / T - 1.0,
        "a1_decay_rate_per_s": fit["decay_rate"],
        "a1_amplitude_ratio_after_4_periods": math.exp(-fit["decay_rate"] * 4.0 * T),
        "a1_initial": float(a1[0]),
        "scatter_first": float(scatter[1]) if scatter.size > 1 else float("nan"),
        "scatter_last": float(scatter[-1]),
        "scatter_max": float(np.nanmax(scatter)),
        "series": {"t": t.tolist(), "a1": a1.tolist(), "com": com.tolist(),
                   "scatter": scatter.tolist(), "t_energy": te.tolist(), "E": E.tolist()},
    }


def rates(results: dict) -> dict:
    """Observed convergence rate of the energy loss per variant (halving h each level)."""
    out = {}
    for v, per in results.items():
        order = [lv for lv in LEVELS if lv in per]
        r = {}
        for a, b in zip(order, order[1:]):
            la = per[a]["energy_loss_after_4_periods"]
            lb = per[b]["energy_loss_after_4_periods"]
            r[f"{a}_to_{b}"] = (math.log2(abs(la) / abs(lb))
                                if la != 0 and lb != 0 and la * lb > 0 else None)
        out[v] = r
    return out


def figure(results: dict, path: Path) -> None:
    fig = Figure(figsize=(11, 7))
    axs = fig.subplots(2, 2)
    styles = {"coarse": ":", "medium": "--", "fine": "-"}
    for i, (v, per) in enumerate(results.items()):
        for lv, r in per.items():
            s = r["series"]
            kw = dict(color=f"C{i}", ls=styles[lv], label=f"{v} {lv}")
            axs[0, 0].plot(s["t_energy"], s["E"], **kw)
            axs[0, 1].plot(s["t"], s["a1"], **kw)
            axs[1, 0].plot(s["t"], s["com"], **kw)
            axs[1, 1].plot(s["t"], s["scatter"], **kw)
    axs[0, 0].set(ylabel="E / E0 (water particles)", title="energy")
    axs[0, 1].set(ylabel="a1 (m)", title="fundamental amplitude of η(x)")
    axs[1, 0].set(ylabel="M g Δȳ / E0", title="particles' mean-height drift (in E / E0)")
    axs[1, 1].set(ylabel="rms |u_p − ũ| / rms |ũ|", title="velocity scatter (water)",
                  yscale="log")
    for ax in axs.flat:
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
    axs[0, 0].legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--levels", default=",".join(LEVELS))
    ap.add_argument("--out", default=str(ROOT / "validation" / "out" / "dissipation"))
    ap.add_argument("--sample", type=float, default=0.05, help="sampling interval (s)")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    help="extra case overrides for every run (e.g. time.end=2 for a smoke test)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, dict]] = {}
    for v in args.variants.split(","):
        if v not in VARIANTS:
            ap.error(f"unknown variant {v!r}; known: {', '.join(VARIANTS)}")
        for lv in args.levels.split(","):
            if lv not in LEVELS:
                ap.error(f"unknown level {lv!r}; known: {', '.join(LEVELS)}")
            r = run_one(v, lv, out / v / lv, args.overrides, args.sample)
            results.setdefault(v, {})[lv] = r
            print(f"{v:11s} {lv:6s} loss {r['energy_loss_after_4_periods']:+.4f} "
                  f"(COM part {r['com_part_after_4_periods']:+.4f})  a1 period "
                  f"{r['a1_period']:.4f} s ({100 * r['a1_period_error']:+.2f}%)  a1 ratio "
                  f"{r['a1_amplitude_ratio_after_4_periods']:.4f}  scatter "
                  f"{r['scatter_first']:.3g} → {r['scatter_last']:.3g}  "
                  f"{r['wall_seconds']:.0f} s", flush=True)
    report = {"case": str(CASE.relative_to(ROOT)), "levels": LEVELS, "paper": PAPER,
              "convergence_rate_of_loss": rates(results),
              "results": {v: {lv: {k: x for k, x in r.items() if k != "series"}
                              for lv, r in per.items()} for v, per in results.items()}}
    (out / "dissipation.json").write_text(json.dumps(report, indent=2))
    (out / "dissipation_series.json").write_text(json.dumps(
        {v: {lv: r["series"] for lv, r in per.items()} for v, per in results.items()}))
    figure(results, out / "dissipation.png")
    print(json.dumps(report["convergence_rate_of_loss"], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
