"""Numerical dissipation of the standing wave per transfer, at three resolutions (issue #5 item 3).

Runs ``cases/standing_wave.toml`` (Table 1: a = 0.5 m, L = 20 m, d = 5 m, 4 periods) for each
registered transfer variant at three resolutions, refining mesh, particles and Δt together
(cells per side × 2, particle spacing / 2, Δt / 2, so ~78 particles per cell and the same
Courant number on each):

    coarse  20 × 10 × 2 cells, Δx_p = 0.08 m, Δt = 0.004 s
    medium  40 × 20 × 2 cells, Δx_p = 0.04 m, Δt = 0.002 s
    fine    80 × 40 × 2 cells, Δx_p = 0.02 m, Δt = 0.001 s   (Table 1 itself)

For each run it records, every ``--sample`` seconds:

* ``E``: the water particles' energy, kinetic + potential (Σ m g y over the particles, as the
  paper's Fig. 4), over the initial potential budget E0 = ρ g a² L / 4;
* ``E_wave``: the same kinetic energy plus the potential energy of the water column heights
  H(x) that the mesh sees (the P0 water fraction φ = (ρ_c − ρ_a)/(ρ_w − ρ_a) summed up each
  column of cells): ½ ρ g ∫ (H² − H̄²) dx. Particles that crowd or spread inside the water do
  not change it (φ = 1 there); Σ m g y counts them, since every particle has the same mass;
* ``crowding = (E − E_wave) − (E − E_wave)(0)``: the part of E/E0 that is only the particles
  redistributing inside the water, not the wave;
* ``a1``: the amplitude of the fundamental, the projection of H(x) − H̄ onto cos(kx), which
  the second harmonic does not leak into;
* ``scatter``: the particle-velocity scatter about the mesh field, rms over the water
  particles of |u_p − ũ(x_p)| over the rms of |ũ(x_p)| (FLIP noise: it must not grow).

and writes into ``--out`` (default ``research/out/dissipation``) each run's
``<variant>/<level>/result.json`` as soon as it ends (``--reuse`` takes them instead of
running again), then ``dissipation.json`` (per
variant and resolution: both energy losses after 4 periods, the crowding part, the period and
the decay of a1 from a damped-cosine fit, the amplitude ratio of a1 after 4 periods, the
scatter at the start and end, wall time and steps; per variant the observed convergence rate
of each loss, log2(loss_coarse / loss_medium) and log2(loss_medium / loss_fine)) and
``dissipation.png``.

A run that blows up (the guard stops it) is recorded with ``status = "failed"``, its reason,
and the figures up to then. Cost: the fine runs are Table 1 (15 000 steps, about 5 min each
on two cores); the medium and coarse ones take about 1 min and 10 s.

    python -m research.dissipation                          # all variants, all resolutions
    python -m research.dissipation --levels coarse,medium   # a quicker look
    python -m research.dissipation --variants mass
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
from wavetank.model import BlowUpError
from wavetank.output.files import atomic_write_json
from wavetank.diagnostics.analysis import fit_standing_wave, standing_wave_omega
from wavetank.diagnostics.energy import water_energy
from wavetank.particles.state import WATER
from wavetank.simulation import Every
from wavetank.transfer.m2p_kernels import interpolate_at_particles

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "standing_wave.toml"

#: the registered transfers (issue #5 item 1): the paper's as printed and the two variants
#: wavetank adds behind the same interface, with and without particle shifting
VARIANTS = {
    "paper": ["transfer.weighting=unweighted", "transfer.vertex_weighting=area"],
    "mass": ["transfer.weighting=mass", "transfer.vertex_weighting=area"],
    "mass_vmass": ["transfer.weighting=mass", "transfer.vertex_weighting=mass"],
    # the same with particle shifting (wavetank.particles.shifting, τ = 0.1 s)
    "paper_shift": ["transfer.weighting=unweighted", "transfer.vertex_weighting=area",
                    "particles.shift_time=0.1"],
    "mass_shift": ["transfer.weighting=mass", "transfer.vertex_weighting=area",
                   "particles.shift_time=0.1"],
    # the adjoint transfers (always mass weighted), with shifting
    "adjoint_shift": ["transfer.scheme=pic_flip_adjoint", "particles.shift_time=0.1"],
    "xpic_shift": ["transfer.scheme=xpic_adjoint", "solver.projection_weighting=mass",
                   "particles.shift_time=0.1"],
    # the same with the shift tangential at the free surface (particles.shift_surface)
    "xpic_shift_tangential": ["transfer.scheme=xpic_adjoint",
                              "solver.projection_weighting=mass", "particles.shift_time=0.1",
                              "particles.shift_surface=tangential"],
    # xpic_shift with the moment-corrected vertex averaging away from the surface
    "xpic_shift_moments_inside": ["transfer.scheme=xpic_adjoint",
                                  "solver.projection_weighting=mass", "particles.shift_time=0.1",
                                  "transfer.vertex_averaging=moments_inside"],
}
LEVELS = {
    "coarse": (20, 10, 0.08, 0.004),
    "medium": (40, 20, 0.04, 0.002),
    "fine": (80, 40, 0.02, 0.001),
}
PAPER = {"energy_loss_after_4_periods": 0.40, "period_theory_s": 3.737}


class Recorder:
    """Samples the energies, a1 and the velocity scatter of a running Model."""

    def __init__(self, case, sample: float, dt: float):
        self.k = case.initial.wavenumber(case.domain.length)
        self.L = case.domain.length
        self.nx = case.mesh.nx
        self.fluid = case.fluid
        self.every = Every(max(1, int(round(sample / dt))))
        self.rows: list[tuple] = []

    def __call__(self, model) -> None:
        p, mesh, fl = model.particles, model.mesh, self.fluid
        water = p.phase == WATER
        e = water_energy(p, fl.rho_water, fl.gravity, self.L)
        # the water column heights the mesh sees (structured mesh: nx columns of cells)
        f = model.transfer.to_mesh(p, mesh)
        phi = np.clip((f.rho - fl.rho_air) / (fl.rho_water - fl.rho_air), 0.0, 1.0)
        dx = self.L / self.nx
        col = np.minimum((mesh.centroids[:, 0] / dx).astype(np.int64), self.nx - 1)
        H = np.bincount(col, weights=phi * mesh.areas, minlength=self.nx) / dx
        Hbar = H.mean()
        pe_wave = 0.5 * fl.rho_water * fl.gravity * dx * float(np.sum(H * H - Hbar * Hbar))
        xc = (np.arange(self.nx) + 0.5) * dx
        a1 = 2.0 * float(np.sum((H - Hbar) * np.cos(self.k * xc))) * dx / self.L
        scatter = float("nan")
        if model.last is not None and model.last.cell_u is not None:
            vu = model.averager(model.last.cell_u, model.wall_velocity,
                                model.last.cell_rho if model.vertex_mass_weighted else None)
            ui = np.empty((p.n, 2))
            interpolate_at_particles(p.pos, p.cell, mesh.inverse_maps, mesh.triangles,
                                     model.last.cell_u, vu, ui)
            dev = p.vel[water] - ui[water]
            ref = math.sqrt(np.mean(np.sum(ui[water] ** 2, axis=1)))
            if ref > 0:
                scatter = math.sqrt(np.mean(np.sum(dev ** 2, axis=1))) / ref
        self.rows.append((model.time, e["kinetic"], e["potential"], pe_wave, a1, scatter))


def run_one(variant: str, level: str, out: Path, overrides: list[str], sample: float) -> dict:
    nx, ny, dxp, dt = LEVELS[level]
    case = load_case(CASE, VARIANTS[variant] + [
        f"mesh.nx={nx}", f"mesh.ny={ny}", f"particles.spacing={dxp}", f"time.dt={dt}",
        "time.step=fixed", "output.fields_interval=0", "output.particles_interval=0",
        "output.progress=false", "output.plots=false", *overrides])
    sim = Simulation(case, out, overwrite=True)
    rec = Recorder(case, sample, dt)
    rec(sim.model)                                   # t = 0, before the first step
    sim.add_callback(rec.every, rec)
    t0 = time.perf_counter()
    try:
        s = sim.run()
    except BlowUpError as err:             # a variant that blows up is a result too
        s = {"status": "failed", "reason": str(err).splitlines()[0],
             "steps": sim.model.n_steps, "particles": sim.model.particles.n}
    wall = time.perf_counter() - t0
    t, ke, pe, pe_wave, a1, scatter = (np.array(c) for c in zip(*rec.rows))
    a, L, g = case.initial.amplitude, case.domain.length, case.fluid.gravity
    E0 = case.fluid.rho_water * g * a * a * L / 4.0
    E = (ke + pe) / E0
    E_wave = (ke + pe_wave) / E0
    crowding = (E - E_wave) - (E[0] - E_wave[0])
    omega = standing_wave_omega(rec.k, case.initial.depth, g)
    T = 2.0 * math.pi / omega
    fit = fit_standing_wave(t, a1, omega)
    j4 = int(np.argmin(np.abs(t - 4.0 * T)))
    if s["status"] != "completed":
        fit = dict.fromkeys(fit, float("nan"))
        j4 = len(t) - 1
    return {
        "variant": variant, "level": level, "cells": [nx, ny], "particle_spacing": dxp, "dt": dt,
        "status": s.get("status"), "reason": s.get("reason"), "steps": s.get("steps"),
        "particles": s.get("particles"),
        "wall_seconds": wall,
        "t_4_periods": float(t[j4]),
        "energy_loss_after_4_periods": float(1.0 - E[j4] / E[0]),
        "wave_energy_loss_after_4_periods": float(1.0 - E_wave[j4] / E_wave[0]),
        "crowding_part_after_4_periods": float(crowding[j4]),
        "a1_period": fit["period"], "period_theory": T,
        "a1_period_error": fit["period"] / T - 1.0,
        "a1_decay_rate_per_s": fit["decay_rate"],
        "a1_amplitude_ratio_after_4_periods": math.exp(-fit["decay_rate"] * 4.0 * T),
        "a1_initial": float(a1[0]),
        "scatter_first": float(scatter[1]) if scatter.size > 1 else float("nan"),
        "scatter_last": float(scatter[-1]),
        "scatter_max": float(np.nanmax(scatter)),
        "series": {"t": t.tolist(), "E": E.tolist(), "E_wave": E_wave.tolist(),
                   "crowding": crowding.tolist(), "a1": a1.tolist(),
                   "scatter": scatter.tolist()},
    }


def rates(results: dict) -> dict:
    """Observed convergence rate of each energy loss per variant: log2 of the ratio of the
    losses of two levels, divided by the number of halvings of h between them."""
    names = list(LEVELS)
    out = {}
    for v, per in results.items():
        order = [lv for lv in names if lv in per]
        r = {}
        for key in ("energy_loss_after_4_periods", "wave_energy_loss_after_4_periods"):
            for a, b in zip(order, order[1:]):
                la, lb = per[a][key], per[b][key]
                halvings = names.index(b) - names.index(a)
                r[f"{key}:{a}_to_{b}"] = (math.log2(la / lb) / halvings if la * lb > 0
                                          else None)
        out[v] = r
    return out


def figure(results: dict, path: Path) -> None:
    fig = Figure(figsize=(11, 7))
    axs = fig.subplots(2, 2)
    styles = {"coarse": ":", "medium": "--", "fine": "-"}
    for i, (v, per) in enumerate(results.items()):
        for lv, r in per.items():
            s = {k: np.array(x, dtype=float) for k, x in r["series"].items()}
            kw = dict(color=f"C{i}", ls=styles[lv], label=f"{v} {lv}")
            axs[0, 0].plot(s["t"], s["E_wave"], **kw)
            axs[0, 1].plot(s["t"], s["a1"], **kw)
            axs[1, 0].plot(s["t"], s["crowding"], **kw)
            axs[1, 1].plot(s["t"], s["scatter"], **kw)
    axs[0, 0].set(ylabel="E_wave / E0", title="wave energy (kinetic + column potential)")
    axs[0, 1].set(ylabel="a1 (m)", title="fundamental amplitude of H(x)")
    axs[1, 0].set(ylabel="(E − E_wave) / E0, from 0", title="particle crowding in E / E0")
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
    ap.add_argument("--out", default=str(ROOT / "research" / "out" / "dissipation"))
    ap.add_argument("--sample", type=float, default=0.05, help="sampling interval (s)")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    help="extra case overrides for every run (e.g. time.end=2 for a smoke test)")
    ap.add_argument("--reuse", action="store_true",
                    help="take a run's figures from its <out>/<variant>/<level>/result.json "
                         "when it exists (with the same overrides) instead of running it")
    ap.add_argument("--no-run", action="store_true",
                    help="run nothing: collect the result.json files there are into the report")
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
            done = out / v / lv / "result.json"
            if args.no_run and not done.exists():
                continue
            if (args.reuse or args.no_run) and done.exists():
                r = json.loads(done.read_text())
                if r.get("overrides") != VARIANTS[v] + args.overrides:
                    ap.error(f"{done} was run with {r.get('overrides')}, not "
                             f"{VARIANTS[v] + args.overrides}: drop --reuse or that folder")
            else:
                r = run_one(v, lv, out / v / lv, args.overrides, args.sample)
                r["overrides"] = VARIANTS[v] + args.overrides
                done.parent.mkdir(parents=True, exist_ok=True)
                atomic_write_json(done, r)          # each run is kept as soon as it ends
            results.setdefault(v, {})[lv] = r
            f = {k: (float("nan") if x is None else x) for k, x in r.items()}
            print(f"{v:13s} {lv:6s} loss {f['energy_loss_after_4_periods']:+.4f}, wave "
                  f"{f['wave_energy_loss_after_4_periods']:+.4f} (crowding "
                  f"{f['crowding_part_after_4_periods']:+.4f})  a1 period "
                  f"{f['a1_period']:.4f} s ({100 * f['a1_period_error']:+.2f}%)  a1 ratio "
                  f"{f['a1_amplitude_ratio_after_4_periods']:.4f}  scatter "
                  f"{f['scatter_first']:.3g} → {f['scatter_last']:.3g}  "
                  f"{f['wall_seconds']:.0f} s  {r['status']}", flush=True)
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
