"""Does the scheme treat a wave travelling +x and one travelling −x alike? (issue #8)

The sweep flume's trains grow on the structured mesh's right diagonals and decay on its left
ones (``wave_trains_sweep.json``, ``_about_orientation``). A flume run costs 400–1900 s and
mixes the paddle, the ramp and the damping zone into the figure. This script measures the
same bias in isolation and in a few minutes: a linear wave packet in a closed tank (open
top), no paddle, no damping zone, started with linear theory's surface and velocities

    η = a G(x) cos(k (x − x_0)),   G = exp(−(x − x_0)² / (2 σ²)),
    (u, v) = s a ω G (cosh(k z) cos θ, sinh(k z) sin θ) / sinh(k d)   (water),

(θ = k (x − x_0), z = height above the bed, s = +1 for a packet travelling +x, −1 for −x:
the −x packet is the +x one with its velocities reversed;
the air gets the matching potential flow that decays upwards, with the normal velocity
continuous at the surface). Linear theory keeps the packet's energy. The script records
every ``--sample`` s the water's kinetic energy (particles) plus the potential energy of the
water-column heights the mesh sees (as ``dissipation.py``'s E_wave) and the packet's
centre of energy, and reports

* ``energy_ratio``: E_wave(t_end) / E_wave(t_0), t_0 = one period (after the start-up);
* ``amplitude_rate_per_wavelength``: the amplitude change per wavelength the packet's
  energy travelled, (E(t_end) / E(t_0))^(λ / (2 Δx_centre)): the figure that compares with
  the flume's first harmonic from 1 λ to 2 λ.

A scheme without a direction bias gives the same figures for ``+x`` and ``−x``; the mesh's
mirror image (``mesh.diagonal = "left"``) swaps them. The resolution is the sweep's at
``--refine`` (default 1.5: 60 cells per wavelength, 1.8 rows and 6 particles per wave
height, Δt = T/800). ``--set`` changes the base case (e.g. ``transfer.pic_fraction=1``).

    python -m research.direction_bias --kd 2 --direction +x --tag right
    python -m research.direction_bias --kd 2 --direction +x --set mesh.diagonal=left --tag left

Results go into ``research/results/direction_bias.json`` (``--report``), one entry per tag.
About 2 min a run at kd = 2 on one thread.
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from wavetank.build import build_model
from wavetank.case.load import apply_overrides, case_from_dict
from wavetank.diagnostics.energy import water_energy
from wavetank.model import BlowUpError
from wavetank.output.files import atomic_write_json
from wavetank.particles.seeding import initial_cells
from wavetank.particles.state import AIR, WATER
from wavetank.waves.linear import group_velocity, period_of

ROOT = Path(__file__).resolve().parents[1]
from research.wave_train_sweep import _sweep_nx, _sweep_row_height, _sweep_wave_height


def packet_case(kd: float, refine: float = 1.5, depth: float = 0.5, g: float = 9.81,
                wavelengths: float = 7.0, periods: float = 4.0, per_height: float = 4.0) -> dict:
    """The base case as a dict: the sweep's resolution rule at ``refine``, a tank of
    ``wavelengths`` λ, run for ``periods`` T."""
    k = kd / depth
    lam = 2 * math.pi / k
    T = period_of(k, depth, g)
    H = _sweep_wave_height(depth, lam)
    L = wavelengths * lam
    dy = _sweep_row_height(depth, H, refine)
    ny = int(math.ceil(0.7 / dy))
    return {
        "domain": {"length": L, "height": ny * dy},
        "mesh": {"kind": "structured", "nx": _sweep_nx(L, lam, dy, refine), "ny": ny},
        "initial": {"depth": depth},
        "particles": {"spacing": H / (per_height * refine), "shift_surface": "tangential"},
        "transfer": {"scheme": "xpic_adjoint", "pic_fraction": 0.02},
        "solver": {"volume_correction_time": 1.0},
        "boundaries": {"top": "open"},
        "time": {"step": "fixed", "dt": T / 800, "end": periods * T},
        "output": {"progress": False, "plots": False, "fields_interval": 0,
                   "particles_interval": 0},
        "checkpoint": {"interval": 0},
        "run": {"name": f"packet_kd{kd:g}", "threads": 1},
    }


def start_packet(model, case, kd: float, direction: int, sigma_wavelengths: float = 0.75):
    """Relabel the seeded lattice below η as water and set linear theory's velocities."""
    p = model.particles
    d = case.initial.depth
    k = kd / d
    lam = 2 * math.pi / k
    g = case.fluid.gravity
    omega = math.sqrt(g * k * math.tanh(kd))
    a = 0.5 * _sweep_wave_height(d, lam)
    L = case.domain.length
    x0 = 0.5 * L - 0.75 * direction * lam       # room to travel 1.5 λ towards the far wall
    sigma = sigma_wavelengths * lam
    x, z = p.pos[:, 0], p.pos[:, 1]
    G = np.exp(-0.5 * ((x - x0) / sigma) ** 2)
    th = k * (x - x0)
    eta = a * G * np.cos(th)
    water = z < d + eta
    p.phase[:] = np.where(water, WATER, AIR)
    p.rho[:] = np.where(water, case.fluid.rho_water, case.fluid.rho_air)
    amp = a * omega * G / math.sinh(kd)
    zw = np.minimum(z, d + eta)
    u = np.where(water, direction * amp * np.cosh(k * zw) * np.cos(th),
                 -direction * a * omega * G * np.exp(-k * (z - d)) * np.cos(th))
    v = np.where(water, direction * amp * np.sinh(k * zw) * np.sin(th),
                 direction * a * omega * G * np.exp(-k * (z - d)) * np.sin(th))
    p.vel[:, 0], p.vel[:, 1] = u, v
    p.cell[:] = initial_cells(model.mesh, p.pos)
    return {"k": k, "wavelength": lam, "omega": omega, "amplitude": a, "x0": x0,
            "sigma": sigma, "group_velocity": group_velocity(k, d, g)}


def wave_energy(model, case) -> tuple[float, float, float]:
    """(kinetic, column potential, centre of the column potential energy's x)."""
    p, mesh, fl = model.particles, model.mesh, case.fluid
    e = water_energy(p, fl.rho_water, fl.gravity, case.domain.length)
    f = model.transfer.to_mesh(p, mesh)
    phi = np.clip((f.rho - fl.rho_air) / (fl.rho_water - fl.rho_air), 0.0, 1.0)
    nx = case.mesh.nx
    dx = case.domain.length / nx
    col = np.minimum((mesh.centroids[:, 0] / dx).astype(np.int64), nx - 1)
    Hc = np.bincount(col, weights=phi * mesh.areas, minlength=nx) / dx
    dens = 0.5 * fl.rho_water * fl.gravity * dx * (Hc - Hc.mean()) ** 2
    xc = (np.arange(nx) + 0.5) * dx
    return e["kinetic"], float(dens.sum()), float(np.sum(dens * xc) / dens.sum())


def run(kd: float, direction: int, overrides, refine: float, sample: float,
        periods: float, wavelengths: float = 7.0) -> dict:
    data = packet_case(kd, refine, periods=periods, wavelengths=wavelengths)
    case = case_from_dict(apply_overrides(data, overrides), "<packet>")
    model = build_model(case)
    info = start_packet(model, case, kd, direction)
    dt, T = case.time.dt, case.time.end / periods
    n = int(round(case.time.end / dt))
    every = max(1, int(round(sample / dt)))
    rows = []
    t_wall = time.perf_counter()
    status, reason = "completed", ""
    for i in range(n + 1):
        if i % every == 0:
            ke, pe, xc = wave_energy(model, case)
            rows.append((model.time, ke, pe, xc))
        if i == n:
            break
        try:
            model.step(dt)
            if i % 50 == 0:
                model.check_finite()
        except BlowUpError as err:
            status, reason = "failed", str(err)
            break
    wall = time.perf_counter() - t_wall
    t, ke, pe, xc = (np.array(c) for c in zip(*rows))
    E = ke + pe
    # smooth over one period (the kinetic–potential exchange of a packet not quite in
    # balance at the start), then compare one period in with the end
    w = max(1, int(round(T / (t[1] - t[0]))))
    Es = np.convolve(E, np.ones(w) / w, mode="valid")
    ts = np.convolve(t, np.ones(w) / w, mode="valid")
    xs = np.convolve(xc, np.ones(w) / w, mode="valid")
    i0 = int(np.argmin(np.abs(ts - T)))
    ratio = float(Es[-1] / Es[i0])
    travel = float(xs[-1] - xs[i0])
    rate = ratio ** (info["wavelength"] / (2.0 * abs(travel))) if travel else float("nan")
    front = float(xc[-1]) + 2.0 * direction * info["sigma"]
    if status == "completed" and not 0.0 < front < case.domain.length:
        status = "reached_wall"
        reason = (f"the packet's front (centre + 2 sigma = {front:.2f} m) reached the wall at "
                  f"{'x = L' if direction > 0 else 'x = 0'}: the figures include its "
                  "reflection; give it more --wavelengths or fewer --periods")
    # the water's packing in the layer 3 cm under the still surface (1 = as seeded): the
    # particle shift and volume correction should keep it there
    p = model.particles
    d = case.initial.depth
    lay = (p.phase == WATER) & (p.pos[:, 1] > d - 0.05) & (p.pos[:, 1] < d - 0.02)
    packing = float(lay.sum() * p.area / (0.03 * case.domain.length))
    return {"kd": kd, "direction": "+x" if direction > 0 else "-x", "refine": refine,
            "wavelengths": wavelengths, "periods": periods,
            "surface_layer_packing_end": packing,
            "overrides": list(overrides), "status": status, "reason": reason,
            "wall_seconds": round(wall, 1), "steps": model.n_steps,
            "cells": int(model.mesh.n_cells), "particles": int(model.particles.n),
            "energy_ratio": ratio, "travel_m": travel,
            "travel_expected_m": info["group_velocity"] * float(ts[-1] - ts[i0]),
            "amplitude_rate_per_wavelength": float(rate),
            "energy_at_t0_J_per_m": float(Es[i0]),
            "energy_linear_J_per_m": 0.5 * case.fluid.rho_water * case.fluid.gravity
            * info["amplitude"] ** 2 * info["sigma"] * math.sqrt(math.pi),
            # every fifth sample (0.05 s by default) of what the figures came from
            "series": {"t": t[::5].round(4).tolist(), "kinetic": ke[::5].round(8).tolist(),
                       "potential": pe[::5].round(8).tolist(),
                       "x_centre": xc[::5].round(4).tolist()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kd", type=float, default=2.0)
    ap.add_argument("--direction", choices=["+x", "-x"], default="+x")
    ap.add_argument("--refine", type=float, default=1.5)
    ap.add_argument("--periods", type=float, default=4.0)
    ap.add_argument("--sample", type=float, default=0.01)
    ap.add_argument("--wavelengths", type=float, default=7.0,
                    help="the tank's length in wavelengths (7: the front, centre + 2 sigma, stays "
                    "clear of the wall for 4 periods; the runs in direction_bias.json used 6, "
                    "where it just reaches it at the end)")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--tag", required=True)
    ap.add_argument("--report", type=Path,
                    default=ROOT / "research" / "results" / "direction_bias.json")
    args = ap.parse_args(argv)
    r = run(args.kd, 1 if args.direction == "+x" else -1, args.overrides, args.refine,
            args.sample, args.periods, args.wavelengths)
    name = f"kd{args.kd:g}_{args.direction}_{args.tag}"
    store = {}
    if args.report.exists():
        import json
        store = json.loads(args.report.read_text())
    store[name] = r
    atomic_write_json(args.report, store)
    print(f"{name}: {r['status']} energy {r['energy_ratio']:.4f} over {r['travel_m']:.3f} m "
          f"(expected {r['travel_expected_m']:.3f}); amplitude per wavelength "
          f"{r['amplitude_rate_per_wavelength']:.4f}; {r['wall_seconds']} s")
    if r["reason"]:
        print(r["reason"])
    return 0 if r["status"] == "completed" else 1


if __name__ == "__main__":
    raise SystemExit(main())
