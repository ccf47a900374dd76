"""Long-run stability of the standing wave (issue #5: "stable for 50 periods, no noise growth").

Runs ``cases/standing_wave.toml`` (Table 1's mesh and particles: 80 × 40 × 2 cells, 500 000
particles) with one of ``research/dissipation.py``'s transfer variants for ``--periods``
periods of the linear theory (3.737 s each) and samples, with dissipation.py's ``Recorder``:
the wave energy E_wave / E0, the fundamental's amplitude a1 and the particle-velocity scatter
about the mesh field, rms |u_p − ũ(x_p)| / rms |ũ(x_p)| over the water particles (FLIP noise).

The scatter peaks at every flow reversal, where |ũ| → 0 while the noise does not, so it is
summarised per period by its median. "No noise growth" is read as: the median scatter of the
last five periods is no more than that of periods 2–6 (the first period carries the start-up).

    python -m research.stability                                 # xpic_shift, 50 periods, Δt = 0.001 s
    python -m research.stability --set time.step=adaptive --set time.gravity_cfl=0.063 \\
        --set time.dt=0.01 --tag adaptive                          # #4's adaptive settings

Writes ``<out>/<variant>_<tag>/stability.json`` and ``stability.png`` (default out
``research/out/stability``); the figures are kept as soon as the run ends or fails.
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

ROOT = Path(__file__).resolve().parents[1]
from research.dissipation import CASE, VARIANTS, Recorder
from wavetank import Simulation, load_case
from wavetank.diagnostics.analysis import standing_wave_omega
from wavetank.model import BlowUpError
from wavetank.output.files import atomic_write_json


def per_period(t, values, T, n_periods, reduce=np.median):
    """``reduce`` of ``values`` over each period [kT, (k+1)T)."""
    out = []
    for k in range(n_periods):
        sel = (t >= k * T) & (t < (k + 1) * T) & np.isfinite(values)
        out.append(float(reduce(values[sel])) if sel.any() else float("nan"))
    return out


def summarise(t, E_wave, a1, scatter, T, n_periods) -> dict:
    med = per_period(t, scatter, T, n_periods)
    amp = per_period(t, np.abs(a1), T, n_periods, reduce=np.max)
    energy = [float(np.interp(k * T, t, E_wave)) for k in range(n_periods + 1)
              if k * T <= t[-1] + 0.01 * T]
    early = float(np.nanmedian(med[1:6])) if n_periods >= 6 else float("nan")
    late = float(np.nanmedian(med[-5:])) if n_periods >= 10 else float("nan")
    return {
        "periods_completed": int((t[-1] + 0.01 * T) // T),
        "wave_energy_at_period_ends": energy,
        "a1_peak_per_period": amp,
        "scatter_median_per_period": med,
        "scatter_median_periods_2_to_6": early,
        "scatter_median_last_5_periods": late,
        "scatter_growth": late / early if early > 0 else float("nan"),
        "wave_energy_max": float(np.nanmax(E_wave)),
        "wave_energy_end": float(E_wave[-1]),
    }


def figure(t, E_wave, a1, scatter, T, path: Path, title: str) -> None:
    fig = Figure(figsize=(10, 7))
    axs = fig.subplots(3, 1, sharex=True)
    axs[0].plot(t / T, E_wave)
    axs[0].set(ylabel="E_wave / E0", title=title)
    axs[1].plot(t / T, a1)
    axs[1].set(ylabel="a1 (m)")
    axs[2].semilogy(t / T, scatter, lw=0.5)
    axs[2].set(ylabel="velocity scatter", xlabel="t / T (linear theory)")
    for ax in axs:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="xpic_shift", choices=sorted(VARIANTS))
    ap.add_argument("--periods", type=int, default=50)
    ap.add_argument("--sample", type=float, default=0.1, help="sampling interval (s)")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    help="extra case overrides (the time step, a coarser mesh for a smoke run)")
    ap.add_argument("--tag", default="fixed", help="name of this run's folder suffix")
    ap.add_argument("--out", default=str(ROOT / "research" / "out" / "stability"))
    args = ap.parse_args(argv)
    probe = load_case(CASE, VARIANTS[args.variant] + args.overrides)
    k = probe.initial.wavenumber(probe.domain.length)
    T = 2.0 * math.pi / standing_wave_omega(k, probe.initial.depth, probe.fluid.gravity)
    case = load_case(CASE, VARIANTS[args.variant] + [
        f"time.end={args.periods * T:.6f}", "output.fields_interval=0",
        "output.particles_interval=0", "output.progress=false", "output.plots=false",
        *args.overrides])
    out = Path(args.out) / f"{args.variant}_{args.tag}"
    sim = Simulation(case, out / "run", overwrite=True)
    # sample by steps of the smallest step the run can take (a fixed Δt: that step)
    rec = Recorder(case, args.sample, case.time.dt)
    rec(sim.model)
    sim.add_callback(rec.every, rec)
    t0 = time.perf_counter()
    try:
        s = sim.run()
    except BlowUpError as err:
        s = {"status": "failed", "reason": str(err).splitlines()[0]}
    wall = time.perf_counter() - t0
    if rec.rows[-1][0] < sim.model.time:
        rec(sim.model)                     # the end of the run, between two samples
    t, ke, pe, pe_wave, a1, scatter = (np.array(c) for c in zip(*rec.rows))
    a, L, g = case.initial.amplitude, case.domain.length, case.fluid.gravity
    E0 = case.fluid.rho_water * g * a * a * L / 4.0
    E_wave = (ke + pe_wave) / E0
    report = {"variant": args.variant, "overrides": VARIANTS[args.variant] + args.overrides,
              "periods_asked": args.periods, "period_theory": T, "status": s.get("status"),
              "reason": s.get("reason"), "steps": sim.model.n_steps,
              "particles": sim.model.particles.n, "wall_seconds": wall,
              "threads": s.get("threads"),
              **summarise(t, E_wave, a1, scatter, T, args.periods)}
    atomic_write_json(out / "stability.json", {**report, "series": {
        "t": t.tolist(), "E_wave": E_wave.tolist(), "a1": a1.tolist(),
        "scatter": scatter.tolist()}})
    figure(t, E_wave, a1, scatter, T, out / "stability.png",
           f"{args.variant} ({args.tag}): {report['periods_completed']} periods, "
           f"{report['status']}")
    print(json.dumps({k: v for k, v in report.items() if not isinstance(v, list)}, indent=1))
    return 0 if s.get("status") == "completed" else 1


if __name__ == "__main__":
    sys.exit(main())
