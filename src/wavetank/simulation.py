"""Run a model in time: schedules, callbacks, outputs and the summary.

    case = load_case("cases/standing_wave.toml")
    sim = Simulation(case, out_dir="runs/sw")
    summary = sim.run()

``Simulation`` writes into ``out_dir``: the resolved ``case.toml``, ``energy.csv``, ``gauges.csv``,
ParaView series ``fields.pvd`` (mesh: pressure, velocity, density) and ``particles.pvd``, plots
(PNG) and ``summary.json``. A blow-up stops the run with a message naming the step, time, cause
and place, and still writes ``summary.json`` with ``"status": "failed"``.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .build import build_model
from .case import Case, case_to_toml
from .diagnostics import analysis
from .diagnostics.energy import water_energy
from .diagnostics.gauges import surface_elevation, surface_profile
from .model import BlowUpError, Model
from .output.files import atomic_write_json, atomic_write_text
from .output.timeseries import CsvSeries
from .output.vtk import PvdSeries, write_mesh_snapshot, write_particle_snapshot
from .particles import AIR, WATER


@dataclass(frozen=True)
class Every:
    """Fires every ``n`` steps (an output interval rounded to a whole number of steps)."""
    n: int

    @classmethod
    def interval(cls, seconds: float, dt: float) -> "Every":
        return cls(max(1, int(round(seconds / dt))))

    def __call__(self, step: int) -> bool:
        return step % self.n == 0


class Diagnostics:
    """Energy, volume and gauges sampled on a schedule; CSVs flushed at every sample."""

    def __init__(self, case: Case, model: Model, out: Path):
        self.case, self.model = case, model
        L = case.domain.length
        xs = list(case.gauges.x)
        if case.initial.surface == "cosine" and not any(abs(x - 0.5 * L) < 1e-9 for x in xs):
            xs.append(0.5 * L)           # the standing-wave analysis reads the gauge at L/2
        self.gauge_x = np.array(xs)
        self.gauge_half_width = case.gauges.width or 4.0 * case.particles.spacing
        e = water_energy(model.particles, case.fluid.rho_water, case.fluid.gravity, L)
        self.volume0 = e["volume"]
        self.still_depth = self.volume0 / L
        self.e0 = e["potential"] if e["potential"] > 0 else 1.0
        self.rows_t, self.rows_e, self.rows_eta = [], [], []
        self.profiles: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.energy_csv = CsvSeries(
            out / "energy.csv",
            ["t", "kinetic", "potential", "total", "kinetic_J_per_m", "potential_J_per_m",
             "water_volume_m2", "n_water", "n_air", "empty_cells", "courant"],
            header={"energies": "water only, normalised by the initial potential energy "
                                f"budget E_p0 = {self.e0:.6g} J/m",
                    "potential": "relative to still water of the same volume"})
        self.gauges_csv = CsvSeries(
            out / "gauges.csv", ["t"] + [f"eta_x{x:g}" for x in self.gauge_x],
            header={"gauge_x_m": " ".join(f"{x:g}" for x in self.gauge_x),
                    "eta": "free-surface elevation above still water (m), from water particles "
                           f"(hat kernel half-width {self.gauge_half_width:g} m)"})

    def sample(self, dt: float) -> None:
        m, c = self.model, self.case
        e = water_energy(m.particles, c.fluid.rho_water, c.fluid.gravity, c.domain.length)
        eta = surface_elevation(m.particles, self.gauge_x, self.gauge_half_width,
                                c.domain.length, self.still_depth)
        ke, pe = e["kinetic"] / self.e0, e["potential"] / self.e0
        self.rows_t.append(m.time)
        self.rows_e.append((ke, pe, e["volume"]))
        self.rows_eta.append(eta)
        self.energy_csv.append([m.time, ke, pe, ke + pe, e["kinetic"], e["potential"],
                                e["volume"], e["n_water"], m.particles.count(AIR),
                                m.last.n_empty, m.max_courant(dt)])
        self.gauges_csv.append([m.time, *eta])

    def profile(self, out: Path) -> tuple[np.ndarray, np.ndarray]:
        """η(x) between the paddle (or x = 0) and the far wall, written to profile_t<t>.csv."""
        m, c = self.model, self.case
        x0 = float(m.mesh.nodes[:, 0].min())
        dx = c.output.profile_spacing or 2.0 * c.particles.spacing
        x, eta = surface_profile(m.particles, x0, c.domain.length, dx, self.gauge_half_width,
                                 self.still_depth)
        with CsvSeries(out / f"profile_t{m.time:g}.csv", ["x", "eta"],
                       header={"t": f"{m.time:.6g}", "eta": "m above still water"}) as f:
            for row in zip(x, eta):
                f.append(row)
        self.profiles[round(m.time, 9)] = (x, eta)
        return x, eta

    def close(self) -> None:
        self.energy_csv.close()
        self.gauges_csv.close()

    def arrays(self):
        t = np.array(self.rows_t)
        e = np.array(self.rows_e).reshape(-1, 3)
        eta = np.array(self.rows_eta).reshape(len(t), -1)
        return t, e, eta


class Simulation:
    def __init__(self, case: Case, out_dir: str | Path | None = None,
                 model: Model | None = None, progress: bool | None = None):
        self.case = case
        self.out = Path(out_dir if out_dir is not None else Path("runs") / case.run.name)
        self.model = model if model is not None else build_model(case)
        self.dt = case.time.dt
        self.n_total = int(round((case.time.end - case.time.start) / self.dt))
        self.progress = case.output.progress if progress is None else progress
        self.callbacks: list[tuple[Every, Callable[[Model], None]]] = []

    def add_callback(self, schedule: Every, fn: Callable[[Model], None]) -> None:
        self.callbacks.append((schedule, fn))

    # ---- the run ----------------------------------------------------------------------
    def run(self) -> dict:
        case, model, out = self.case, self.model, self.out
        try:
            out.mkdir(parents=True, exist_ok=True)
            probe = out / ".write_test"
            probe.write_text("")
            probe.unlink()
        except OSError as err:
            raise OSError(f"output folder '{out}' cannot be written ({err.strerror}); "
                          "choose another with --out") from None
        atomic_write_text(out / "case.toml", case_to_toml(case))
        diag = Diagnostics(case, model, out)
        fields = PvdSeries(out, "fields") if case.output.fields_interval else None
        parts = PvdSeries(out, "particles") if case.output.particles_interval else None
        sched_diag = Every.interval(case.output.interval, self.dt)
        sched_fields = (Every.interval(case.output.fields_interval, self.dt)
                        if fields else None)
        sched_parts = (Every.interval(case.output.particles_interval, self.dt)
                       if parts else None)
        n_water0 = model.particles.count(WATER)
        profile_steps = {int(round((tp - case.time.start) / self.dt))
                         for tp in case.output.profile_times}

        written: set[tuple[str, int]] = set()

        def snapshot(step: int, force: bool = False) -> None:
            # fields need a solved step (no pressure exists at t = 0); the last step is forced
            if (fields and (force or sched_fields(step)) and model.last.pressure is not None
                    and ("f", step) not in written):
                written.add(("f", step))
                write_mesh_snapshot(fields, model.time, model.mesh.nodes, model.mesh.triangles,
                                    model.last.pressure, model.last.cell_u, model.last.cell_rho)
            if parts and (force or sched_parts(step)) and ("p", step) not in written:
                written.add(("p", step))
                p = model.particles
                write_particle_snapshot(parts, model.time, p.pos, p.vel, p.phase,
                                        stride=case.output.particle_stride)

        status, reason = "completed", None
        wall0 = _time.perf_counter()
        diag.sample(self.dt)
        snapshot(0)
        bar = _progress_bar(case, self.progress)
        step = 0
        try:
            for step in range(1, self.n_total + 1):
                model.step(self.dt)
                if step % 10 == 0 or step == self.n_total:
                    model.check_finite()
                if sched_diag(step):
                    diag.sample(self.dt)
                if step in profile_steps:
                    diag.profile(out)
                snapshot(step)
                for sched, fn in self.callbacks:
                    if sched(step):
                        fn(model)
                if bar is not None:
                    bar.set_description_str(
                        f"{case.run.name}  t = {model.time:.3f}/{case.time.end:g} s",
                        refresh=False)
                    bar.update(1)
            if not sched_diag(step):
                diag.sample(self.dt)          # the time series always reach the last step
            snapshot(step, force=True)
        except BlowUpError as err:
            status, reason = "failed", str(err)
        except KeyboardInterrupt:
            status, reason = "interrupted", f"interrupted by the user at t = {model.time:.6g} s"
        finally:
            if bar is not None:
                bar.close()
            diag.close()
        wall = _time.perf_counter() - wall0
        summary = self._summary(diag, status, reason, wall, n_water0)
        atomic_write_json(out / "summary.json", summary)
        if case.output.plots and len(diag.rows_t) > 2:
            self._plots(diag)
        if status == "failed":
            raise BlowUpError(f"{reason}\n(outputs so far are in '{out}', summary.json has "
                              "\"status\": \"failed\")")
        return summary

    # ---- after the run ----------------------------------------------------------------
    def _summary(self, diag: Diagnostics, status, reason, wall, n_water0) -> dict:
        case, model = self.case, self.model
        t, e, eta = diag.arrays()
        vol = e[:, 2]
        s = {
            "status": status, "reason": reason,
            "case": case.run.name,
            "particles": int(model.particles.n),
            "particles_water": int(model.particles.count(WATER)),
            "particles_water_initial": int(n_water0),
            "cells": int(model.mesh.n_cells), "nodes": int(model.mesh.n_nodes),
            "steps": int(model.n_steps), "dt": self.dt, "t_end": float(model.time),
            "wall_seconds": wall,
            "seconds_per_step": wall / max(model.n_steps, 1),
            "phase_seconds": {k: round(v, 3) for k, v in model.timer.seconds.items()},
            "threads": _threads(),
            "volume_drift": float((vol[-1] - vol[0]) / vol[0]) if len(vol) else None,
            "max_abs_volume_drift": float(np.max(np.abs(vol - vol[0])) / vol[0]) if len(vol) else None,
        }
        names = {WATER: "water", AIR: "air"}
        s["particles_created"] = {names[k]: v for k, v in model.created.items()}
        s["particles_removed"] = {names[k]: v for k, v in model.removed.items()}
        if model.wavemaker is not None:
            s["wavemaker"] = model.wavemaker.report()
        if case.wavemaker is not None and case.wavemaker.motion == "solitary":
            s.update(solitary_metrics(case, model, diag))
        if case.initial.surface == "cosine":
            s.update(standing_wave_metrics(case, t, e, eta[:, list(diag.gauge_x).index(
                next(x for x in diag.gauge_x if abs(x - 0.5 * case.domain.length) < 1e-9))],
                diag.still_depth))
        return s

    def _plots(self, diag: Diagnostics) -> None:
        from .output.plots import plot_energy, plot_gauges

        case = self.case
        t, e, eta = diag.arrays()
        names = [f"x = {x:g} m" for x in diag.gauge_x]
        theory = None
        if case.initial.surface == "cosine":
            k = case.initial.wavenumber(case.domain.length)
            theory = {n: analysis.linear_standing_wave(x, t, case.initial.amplitude, k,
                                                       diag.still_depth, case.fluid.gravity)
                      for n, x in zip(names, diag.gauge_x)}
        plot_gauges(t, dict(zip(names, eta.T)), theory, self.out / "gauges.png",
                    title=f"{case.run.name}: surface elevation (dashed: linear theory)")
        plot_energy(t, e[:, 0], e[:, 1], self.out / "energy.png",
                    title=f"{case.run.name}: water energy")


def standing_wave_metrics(case: Case, t, e, eta_mid, depth) -> dict:
    """Period (fit over the whole record), energy loss and 4th-crest amplitude after 4 periods."""
    g = case.fluid.gravity
    k = case.initial.wavenumber(case.domain.length)
    T = analysis.standing_wave_period(k, depth, g)
    # two layers (air of thickness h_a under a rigid lid): ω² = gk(ρw − ρa)/(ρw coth kd + ρa coth kh_a)
    rw, ra = case.fluid.rho_water, case.fluid.rho_air
    h_air = case.domain.height - depth
    w2l = math.sqrt(g * k * (rw - ra) / (rw / math.tanh(k * depth) + ra / math.tanh(k * h_air)))
    out = {"period_theory": T, "period_theory_two_layer": 2 * math.pi / w2l,
           "period_measured": None, "energy_loss_after_4_periods": None,
           "amplitude_ratio_after_4_periods": None, "fundamental_amplitude": None,
           "fundamental_decay_rate": None}
    if len(t) < 10 or t[-1] - t[0] < T:
        return out
    w = 2 * math.pi / T
    w2 = math.sqrt(2 * k * g * math.tanh(2 * k * depth))
    fit = analysis.fit_standing_wave(t, eta_mid, w, w2)
    out["period_measured"] = fit["period"]
    out["fundamental_amplitude"] = fit["amplitude"]
    out["fundamental_decay_rate"] = fit["decay_rate"]
    total = e[:, 0] + e[:, 1]
    if t[-1] >= 4 * T:
        out["energy_loss_after_4_periods"] = float(1.0 - analysis.value_at(t, total, 4 * T)
                                                   / total[0])
    # at x = L/2 the surface starts in a trough (cos(kL/2) = -1 for k = 2π/L); crests at
    # T/2, 3T/2, ...: the 4th crest is near 3.5 T
    tc, ec = analysis.crests(t, eta_mid)
    keep = ec > 0.2 * case.initial.amplitude      # real crests, not ripples in a trough
    tc, ec = tc[keep], ec[keep]
    if len(tc) >= 4:
        out["amplitude_ratio_after_4_periods"] = float(ec[3] / case.initial.amplitude)
        out["fourth_crest_time"] = float(tc[3])
    return out


def solitary_metrics(case: Case, model: Model, diag: Diagnostics, t_profile: float = 8.0) -> dict:
    """Crest height and position from the profile at ``t_profile``, celerity from the gauges."""
    from .waves import exact_celerity, first_order

    H, d, g = case.wavemaker.height, case.initial.depth, case.fluid.gravity
    wave1 = first_order(H, d, g)
    out = {"target_height": H, "celerity_theory": exact_celerity(H, d, g),
           "celerity_sqrt_g_d_plus_h": math.sqrt(g * (d + H)),
           "crest_height_t8": None, "crest_position_t8": None,
           "crest_position_theory_t8": None, "crest_position_theory_exact_celerity_t8": None,
           "celerity_measured": None, "height_at_gauges": {}}
    t0 = getattr(model.wavemaker, "t0", None)
    prof = diag.profiles.get(round(t_profile, 9))
    if prof is not None:
        xc, ec, _ = analysis.highest_peak(*prof)
        out["crest_height_t8"] = float(ec)
        out["crest_height_t8_over_target"] = float(ec / H)
        out["crest_position_t8"] = float(xc)
        if t0 is not None:
            out["crest_position_theory_t8"] = float(wave1.c * (t_profile - t0))
            out["crest_position_theory_exact_celerity_t8"] = float(
                out["celerity_theory"] * (t_profile - t0))
    t, _, eta = diag.arrays()
    peaks = []
    for j, xg in enumerate(diag.gauge_x):
        if xg <= 0.0 or xg >= case.domain.length:
            continue
        tc, hc, interior = analysis.highest_peak(t, eta[:, j])
        if interior and hc > 0.5 * H:
            peaks.append((float(xg), tc, hc))
    peaks.sort()
    out["height_at_gauges"] = {f"x{xg:g}": h / H for xg, _, h in peaks}
    out["crest_time_at_gauges"] = {f"x{xg:g}": tc for xg, tc, _ in peaks}
    if len(peaks) >= 2:
        (xa, ta, _), (xb, tb, _) = peaks[0], peaks[-1]
        out["celerity_measured"] = (xb - xa) / (tb - ta)
        out["celerity_gauges"] = [xa, xb]
    return out


def _threads() -> int:
    from .jit import get_threads
    return get_threads()


def _progress_bar(case: Case, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    import sys

    n_steps = int(round((case.time.end - case.time.start) / case.time.dt))
    tty = sys.stderr.isatty()
    return tqdm(total=n_steps, desc=case.run.name, dynamic_ncols=True,
                mininterval=0.5 if tty else 30.0, file=sys.stderr,
                bar_format="{desc} {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")
