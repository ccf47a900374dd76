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
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .build import build_model
from .case import Case, case_to_toml
from .diagnostics import analysis
from .diagnostics.energy import water_energy
from .diagnostics.gauges import surface_elevation, surface_profile, surface_volume
from .model import BlowUpError, Model
from .diagnostics.probes import Probes
from .guard import Guard
from .output.checkpoint import (CheckpointError, latest_checkpoint, list_checkpoints,
                                read_checkpoint, write_checkpoint)
from .output.files import OutputError, atomic_write_json, atomic_write_text, describe_os_error
from .output.run_folder import RunFolder, copy_history, new_run_id
from .output.timeseries import CsvSeries
from .output.vtk import PvdSeries, write_mesh_snapshot, write_particle_snapshot
from .particles import AIR, WATER
from .timestep import EventClock, default_gravity_cfl, first_dt, land, max_courant_rate, new_dt


@dataclass(frozen=True)
class Every:
    """Fires every ``n`` steps (user callbacks; outputs run on the time-based EventClock)."""
    n: int

    def __call__(self, step: int) -> bool:
        return step % self.n == 0


class Diagnostics:
    """Energy, volume and gauges sampled on a schedule; CSVs flushed at every sample.

    ``resume``: the ``state()`` of an earlier run's diagnostics (restart); its CSVs are reopened,
    rows after the checkpoint dropped, and sampling continues in them.

    With a ``[bed]`` the energy, gauges, profiles and surface volume are measured against the
    bed, ``still_depth`` is the still-water level above y = 0, and a breaking detector
    (``diagnostics.breaking``) samples the free surface with the energy."""

    ENERGY_COLUMNS = ["t", "kinetic", "potential", "total", "kinetic_J_per_m",
                      "potential_J_per_m", "water_volume_m2", "n_water", "n_air", "empty_cells",
                      "courant", "dt", "surface_volume_m2"]

    def __init__(self, case: Case, model: Model, out: Path, resume: dict | None = None):
        self.case, self.model = case, model
        L = case.domain.length
        xs = list(case.gauges.x)
        if case.initial.surface == "cosine" and not any(abs(x - 0.5 * L) < 1e-9 for x in xs):
            xs.append(0.5 * L)           # the standing-wave analysis reads the gauge at L/2
        self.gauge_x = np.array(xs)
        self.gauge_half_width = case.gauges.width or 4.0 * case.particles.spacing
        self.gauge_fraction = None                       # (y_bottom, y_top, Δy) or the count
        if case.gauges.method == "fraction":
            self.gauge_fraction = (min(0.0, float(model.mesh.nodes[:, 1].min())),
                                   float(model.mesh.nodes[:, 1].max()),
                                   case.gauges.fraction_spacing or case.particles.spacing)
        self.rows_t, self.rows_e, self.rows_eta, self.rows_sv = [], [], [], []
        self.profiles: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.bed = case.bed.profile() if case.bed is not None else None
        if resume is None:
            e = water_energy(model.particles, case.fluid.rho_water, case.fluid.gravity, L,
                             bed=self.bed)
            self.volume0 = e["volume"]
            self.energy0 = e["kinetic"] + e["potential"]
            self.e0 = energy_scale(e["potential"], case)
        else:
            self.volume0, self.energy0, self.e0 = (resume[k] for k in ("volume0", "energy0", "e0"))
        self.still_depth = (self.volume0 / L if self.bed is None
                            else self.bed.still_level(self.volume0, 0.0, L))
        self._gauge_bed = (None if self.bed is None else
                           self.bed.kernel_mean(self.gauge_x, self.gauge_half_width, 0.0, L))
        self.breaking = None
        if self.bed is not None:
            from .diagnostics.breaking import BreakingDetector

            self.breaking = BreakingDetector(L, case.domain.height, case.particles.spacing,
                                             self.bed, self.still_depth, cell_size=float(
                                                 np.median(np.sqrt(2.0 * model.mesh.areas))))
            if resume is not None and resume.get("breaking") is not None:
                rows = np.asarray(resume["breaking"])
                self.breaking.rows = [tuple(r) for r in rows.tolist()
                                      if r[0] <= resume["until"]]
        gauge_cols = ["t"] + [f"eta_x{x:g}" for x in self.gauge_x]
        if resume is not None:
            until = resume["until"]
            self.energy_csv = CsvSeries.resume(out / "energy.csv", self.ENERGY_COLUMNS, until)
            self.gauges_csv = CsvSeries.resume(out / "gauges.csv", gauge_cols, until)
            t = list(resume["t"])
            keep = [i for i, ti in enumerate(t) if ti <= until]
            self.rows_t = [t[i] for i in keep]
            self.rows_e = [tuple(resume["e"][i]) for i in keep]
            self.rows_eta = [np.asarray(resume["eta"][i]) for i in keep]
            self.rows_sv = [float(resume["sv"][i]) for i in keep]
            self.profiles = {k: v for k, v in resume["profiles"].items() if k <= until}
            return
        self.energy_csv = CsvSeries(
            out / "energy.csv", self.ENERGY_COLUMNS,
            header={"energies": "water only, normalised by the initial potential energy "
                                f"budget E_p0 = {self.e0:.6g} J/m (at least a 1%-of-depth "
                                "wave's, 0.25 rho g (0.01 d)^2 L: a flat start has none)",
                    "potential": "relative to still water of the same volume",
                    "courant": "max over cells of |u| dt / h, h = sqrt(2 A)",
                    "surface_volume_m2": "area under the highest water particle of each "
                    "2-spacing column (falls if particles crowd; water_volume_m2 = n A_p cannot)"})
        self.gauges_csv = CsvSeries(
            out / "gauges.csv", gauge_cols,
            header={"gauge_x_m": " ".join(f"{x:g}" for x in self.gauge_x),
                    "eta": "free-surface elevation above still water (m), " + (
                        "the water fraction integrated up the strip" if self.gauge_fraction
                        else "the water particles' area in the strip") +
                           f" (hat kernel half-width {self.gauge_half_width:g} m)"})

    def sample(self, dt: float) -> float:
        """One row of each series; returns the water's energy (J/m) for the guard."""
        m, c = self.model, self.case
        e = water_energy(m.particles, c.fluid.rho_water, c.fluid.gravity, c.domain.length,
                         bed=self.bed)
        eta = surface_elevation(m.particles, self.gauge_x, self.gauge_half_width,
                                c.domain.length, self.still_depth, bed=self.bed,
                                bed_mean=self._gauge_bed, fraction=self.gauge_fraction)
        if self.breaking is not None:
            self.breaking.sample(m.time, m.particles)
        ke, pe = e["kinetic"] / self.e0, e["potential"] / self.e0
        self.rows_t.append(m.time)
        self.rows_e.append((ke, pe, e["volume"]))
        self.rows_eta.append(eta)
        x0 = float(m.mesh.nodes[:, 0].min())
        sv = surface_volume(m.particles, x0, c.domain.length, 2.0 * c.particles.spacing,
                            bed=self.bed)
        self.rows_sv.append(sv)
        self.energy_csv.append([m.time, ke, pe, ke + pe, e["kinetic"], e["potential"],
                                e["volume"], e["n_water"], m.particles.count(AIR),
                                m.last.n_empty, m.max_courant(dt), dt, sv])
        self.gauges_csv.append([m.time, *eta])
        return e["kinetic"] + e["potential"]

    def profile(self, out: Path) -> tuple[np.ndarray, np.ndarray]:
        """η(x) between the paddle (or x = 0) and the far wall, written to profile_t<t>.csv."""
        m, c = self.model, self.case
        x0 = float(m.mesh.nodes[:, 0].min())
        dx = c.output.profile_spacing or 2.0 * c.particles.spacing
        x, eta = surface_profile(m.particles, x0, c.domain.length, dx, self.gauge_half_width,
                                 self.still_depth, bed=self.bed, fraction=self.gauge_fraction)
        t = round(m.time, 9)
        with CsvSeries(out / f"profile_t{t:g}.csv", ["x", "eta"],
                       header={"t": f"{m.time:.6g}", "eta": "m above still water"}) as f:
            for row in zip(x, eta):
                f.append(row)
        self.profiles[t] = (x, eta)
        return x, eta

    def close(self) -> None:
        self.energy_csv.close()
        self.gauges_csv.close()

    def breaking_summary(self) -> dict:
        """Breaking time, position and depth, S0 and the breaker types (cases with a bed;
        ``diagnostics.breaking``); {} without a bed."""
        if self.breaking is None:
            return {}
        from .diagnostics.breaking import breaking_metrics

        c = self.case
        wm = c.wavemaker
        H = wm.height if wm is not None and wm.motion == "solitary" else 0.0
        d = c.initial.depth             # the still-water level the case sets
        return breaking_metrics(self.breaking.array(), self.bed, d, H,
                                d - float(self.bed(0.0)))

    def arrays(self):
        t = np.array(self.rows_t)
        e = np.array(self.rows_e).reshape(-1, 3)
        eta = np.array(self.rows_eta).reshape(len(t), -1)
        return t, e, eta

    def state(self) -> tuple[dict[str, np.ndarray], dict]:
        t, e, eta = self.arrays()
        arrays = {"diag_t": t, "diag_e": e, "diag_eta": eta, "diag_sv": np.array(self.rows_sv)}
        if self.breaking is not None:
            arrays["diag_breaking"] = self.breaking.array()
        times = sorted(self.profiles)
        for i, tp in enumerate(times):
            arrays[f"profile{i}_x"], arrays[f"profile{i}_eta"] = self.profiles[tp]
        meta = {"volume0": self.volume0, "energy0": self.energy0, "e0": self.e0,
                "profile_times": times}
        return arrays, meta

    @staticmethod
    def resume_state(arrays: dict, meta: dict, until: float) -> dict:
        return {"volume0": meta["volume0"], "energy0": meta["energy0"], "e0": meta["e0"],
                "until": until, "t": arrays["diag_t"].tolist(), "e": arrays["diag_e"],
                "eta": arrays["diag_eta"], "sv": arrays["diag_sv"],
                "breaking": arrays.get("diag_breaking"),
                "profiles": {float(tp): (arrays[f"profile{i}_x"], arrays[f"profile{i}_eta"])
                             for i, tp in enumerate(meta["profile_times"])}}


# what a restart may change: how long to run, what to write, when to check, and the machine
RESTART_MAY_CHANGE = ("time.end", "output", "guard", "checkpoint", "run")


def _case_differences(a: dict, b: dict, prefix: str = "") -> list[str]:
    keys = sorted(set(a) | set(b))
    diffs = []
    for k in keys:
        path = f"{prefix}{k}"
        if any(path == m or path.startswith(m + ".") for m in RESTART_MAY_CHANGE):
            continue
        va, vb = a.get(k), b.get(k)
        if isinstance(va, dict) and isinstance(vb, dict):
            diffs += _case_differences(va, vb, path + ".")
        elif va != vb:
            diffs.append(f"{path} ({va!r} in the checkpoint, {vb!r} now)")
    return diffs


class Simulation:
    """Runs a model to ``case.time.end``: fixed or adaptive Δt, outputs, guard, checkpoints.

    ``restart``: a run's output folder, its ``checkpoints/`` folder or one checkpoint file; the
    run continues from the newest checkpoint there (bit for bit the run that never stopped, on
    the same thread count)."""

    def __init__(self, case: Case, out_dir: str | Path | None = None,
                 model: Model | None = None, progress: bool | None = None,
                 restart: str | Path | None = None, overwrite: bool = False,
                 take_over_lock: bool = False, folder: RunFolder | None = None):
        self.case = case
        self.out = Path(out_dir if out_dir is not None else Path("runs") / case.run.name)
        self.model = model if model is not None else build_model(case)
        tm = case.time
        self.fixed = tm.step == "fixed"
        h_min = float(np.sqrt(2.0 * self.model.mesh.areas.min()))
        self.h_min = h_min
        self.gravity_cfl = default_gravity_cfl(case)
        self.dt = tm.dt if tm.dt is not None else first_dt(
            h_min, case.fluid.gravity, gravity_cfl=self.gravity_cfl, dt_max=tm.dt_max)
        self.tol = 0.5 * self.dt if self.fixed else 1e-9 * max(1.0, abs(tm.end))
        self.n_total = int(round((tm.end - tm.start) / self.dt)) if self.fixed else None
        self.progress = case.output.progress if progress is None else progress
        self.callbacks: list[tuple[Every, Callable[[Model], None]]] = []
        self.restart_from = None
        self._ckpt = None
        if restart is not None:
            self.restart_from = latest_checkpoint(restart)
            self._ckpt = read_checkpoint(self.restart_from)
            old = tomllib.loads(self._ckpt[1]["case"])
            diffs = _case_differences(old, case.model_dump(mode="json", exclude_none=True))
            if diffs:
                raise CheckpointError(
                    f"checkpoint '{self.restart_from}' was written by a different case: "
                    + "; ".join(diffs) + f". A restart may only change {', '.join(RESTART_MAY_CHANGE)}")
            if self._ckpt[1]["time"] >= tm.end - self.tol:
                raise CheckpointError(
                    f"checkpoint '{self.restart_from}' is at t = {self._ckpt[1]['time']:.6g} s, "
                    f"not before time.end = {tm.end:g} s: nothing to run (extend it with "
                    f"--set time.end=...)")
        self._stop_signal: int | None = None
        # ---- #31: the run's id (a restart continues its checkpoint's) and its folder claim
        self.run_id = ((self._ckpt[1].get("run_id") if self._ckpt is not None else None)
                       or (folder.run_id if folder is not None else None) or new_run_id())
        self._folder, self._overwrite, self._take_over = folder, overwrite, take_over_lock

    def add_callback(self, schedule: Every, fn: Callable[[Model], None]) -> None:
        self.callbacks.append((schedule, fn))

    @property
    def steps_planned(self) -> str:
        if self.fixed:
            return f"{self.n_total} steps of {self.dt:g} s"
        return f"adaptive steps (first {self.dt:.3g} s, cfl {self.case.time.cfl:g})"

    # ---- the run ----------------------------------------------------------------------
    def run(self) -> dict:
        """Claim the output folder (``output.run_folder``: a lock, no other run's files),
        run, release it. A restart into another folder starts it with the run's history."""
        claimed = self._folder is None
        if claimed:
            self._folder = RunFolder.claim(self.out, self.run_id,
                                           restart=self._ckpt is not None
                                           and self._restart_dir() == self.out.resolve(),
                                           overwrite=self._overwrite, take_over=self._take_over)
        try:
            if self._ckpt is not None and self._restart_dir() != self.out.resolve():
                copy_history(self._restart_dir(), self.out, self.restart_from)
            return self._run()
        finally:
            if claimed:
                self._folder.release()

    def _restart_dir(self) -> Path:
        """The folder of the run a restart continues."""
        ck = Path(self.restart_from).resolve()
        return ck.parent.parent if ck.parent.name == "checkpoints" else ck.parent

    def _run(self) -> dict:
        case, model, out = self.case, self.model, self.out
        tm = case.time
        atomic_write_text(out / "case.toml", case_to_toml(case))
        if self._ckpt is None and hasattr(model.wavemaker, "signal"):
            _write_paddle_signal(model.wavemaker, out, self.dt)
        ckpt_dir = out / "checkpoints"
        clock = EventClock(tm.start, tm.end, self.tol)
        clock.every("sample", case.output.interval)
        clock.every("fields", case.output.fields_interval)
        clock.every("particles", case.output.particles_interval)
        clock.at("profile", case.output.profile_times)
        ck_interval = case.checkpoint.interval
        if ck_interval is None:
            ck_interval = (tm.end - tm.start) / 10.0
        clock.every("checkpoint", ck_interval)
        fields = PvdSeries(out, "fields") if case.output.fields_interval else None
        parts = PvdSeries(out, "particles") if case.output.particles_interval else None
        written: set[tuple[str, float]] = set()
        sim_state = {"dt_prev": self.dt, "rate": 0.0, "wall": 0.0,
                     "dt_min": math.inf, "dt_max": 0.0, "steps_run": 0}

        if self._ckpt is not None:
            arrays, meta = self._ckpt
            model.restore(arrays, meta["model"] | {"time": meta["time"]})
            sim_state = dict(meta["sim"])
            until = model.time + 0.25 * sim_state["dt_prev"]
            diag = Diagnostics(case, model, out, resume=Diagnostics.resume_state(
                arrays, meta["diag"], until))
            clock.restore(meta["clock"])
            clock.every("checkpoint", ck_interval)          # the new case's interval
            clock.skip_to(model.time)
            for series, key in ((fields, "fields"), (parts, "particles")):
                if series is not None:
                    series.resume(meta["pvd"].get(key, []), until)
            written = {(k, float(t)) for k, t in meta["written"]}
            n_water0 = int(meta["n_water0"])
        else:
            diag = Diagnostics(case, model, out)
            n_water0 = model.particles.count(WATER)
            diag.sample(self.dt)
        guard = Guard(case, model, diag.energy0)
        probes, probes_csv = None, None
        if case.probes.points or case.probes.wall_force or case.probes.runup:
            runup = None
            if case.probes.runup:
                from .diagnostics.runup import RunupGauge
                from .build import bed_profile

                sp = case.particles.spacing
                runup = RunupGauge(bed_profile(case), case.initial.depth,
                                   layer=case.probes.runup_layer or 2.0 * sp,
                                   bin_width=2.0 * sp, length=case.domain.length)
            probes = Probes(model.mesh, case.probes.points,
                            wall="right" if case.probes.wall_force else None, runup=runup)
            if self._ckpt is not None and (out / "probes.csv").exists():
                probes_csv = CsvSeries.resume(out / "probes.csv", ["t"] + probes.columns(),
                                              model.time + 0.25 * sim_state["dt_prev"])
            else:
                probes_csv = CsvSeries(out / "probes.csv", ["t"] + probes.columns(), header={
                    "points_m": " ".join(f"{x:g},{y:g}" for x, y in case.probes.points),
                    "p": "Pa, P1 pressure at the point (relative to the open top or the "
                         "closed tank's reference node)", "u v": "m/s, the cell's P0 velocity",
                    "force_far_wall_N_per_m": "integral of p dy over the far wall",
                    "runup": "shoreline x (m) and its bed height above still water (m): the "
                             "landward edge of the water within "
                             f"{case.probes.runup_layer or 2.0 * case.particles.spacing:g} m "
                             "of the bed (probes.runup_layer)"})

        def snapshot(kind: str) -> None:
            key = (kind, round(model.time, 9))
            if key in written:
                return
            if kind == "f" and fields and model.last.pressure is not None:
                written.add(key)   # fields need a solved step (no pressure exists at t = 0)
                write_mesh_snapshot(fields, model.time, model.mesh.nodes, model.mesh.triangles,
                                    model.last.pressure, model.last.cell_u, model.last.cell_rho)
            elif kind == "p" and parts:
                written.add(key)
                p = model.particles
                write_particle_snapshot(parts, model.time, p.pos, p.vel, p.phase,
                                        stride=case.output.particle_stride)

        def checkpoint() -> Path:
            arrays, mmeta = model.state()
            darr, dmeta = diag.state()
            arrays.update(darr)
            st = dict(sim_state, wall=sim_state["wall"] + (_time.perf_counter() - wall0))
            meta = {"case": case_to_toml(case), "run_id": self.run_id,
                    "time": model.time, "model": mmeta,
                    "sim": st, "diag": dmeta, "clock": clock.state(), "n_water0": n_water0,
                    "pvd": {"fields": fields.entries if fields else [],
                            "particles": parts.entries if parts else []},
                    "written": [list(k) for k in written]}
            return write_checkpoint(ckpt_dir, model.n_steps, arrays, meta, case.checkpoint.keep)

        if self._ckpt is None:
            if clock.due("profile", model.time):
                diag.profile(out)
            snapshot("p")
        status, reason, last_ckpt, io_error = "completed", None, None, None
        self._steps_before = sim_state["steps_run"]      # steps of the earlier legs
        wall0 = _time.perf_counter()
        wall_ckpt = wall0
        bar = _progress_bar(case, self.progress, model.time)
        moving = model.stretch is not None
        inv_h = 1.0 / np.sqrt(2.0 * model.mesh.areas)
        old = self._install_signal_handlers()
        try:
            while model.time < tm.end - self.tol:
                t = model.time
                if self.fixed:
                    dt, exact = self.dt, False
                else:
                    dt_rule = new_dt(sim_state["dt_prev"], sim_state["rate"], self.h_min,
                                     case.fluid.gravity, cfl=tm.cfl, gravity_cfl=self.gravity_cfl,
                                     dt_max=tm.dt_max, max_growth=tm.max_growth)
                    t_next = clock.next_after(t)
                    dt, exact = land(t, dt_rule, t_next)
                    if dt < tm.dt_min and not exact:
                        raise BlowUpError(
                            f"the adaptive time step fell to {dt:.3g} s < time.dt_min = "
                            f"{tm.dt_min:g} s after step {model.n_steps}, t = {t:.6g} s (Courant "
                            f"rate {sim_state['rate']:.3g} /s): the flow is blowing up")
                model.step(dt)
                if self.fixed:
                    model.time = tm.start + model.n_steps * dt    # no round-off drift
                elif exact:
                    model.time = t_next
                sim_state["steps_run"] += 1
                if not self.fixed:
                    # the rule grows from its own last value: a step shortened to land on an
                    # output time (or split in two before one) must not restart the growth, or
                    # Δt never exceeds what max_growth reaches between two outputs
                    sim_state["dt_prev"] = dt_rule
                sim_state["dt_min"] = min(sim_state["dt_min"], dt)
                sim_state["dt_max"] = max(sim_state["dt_max"], dt)
                if moving:
                    inv_h = 1.0 / np.sqrt(2.0 * model.mesh.areas)
                if model.n_steps % guard.check_every == 0:
                    sim_state["rate"] = guard.check(dt, inv_h)
                elif not self.fixed:
                    sim_state["rate"] = max_courant_rate(model.particles.vel,
                                                         model.particles.cell, inv_h)[0]
                if clock.due("sample", model.time):
                    guard.check_energy(diag.sample(dt))
                    if probes is not None:
                        probes_csv.append([model.time] + probes.sample(
                            model.last.pressure, model.last.cell_u, model.particles,
                            mesh=model.mesh))
                if clock.due("profile", model.time):
                    diag.profile(out)
                if clock.due("fields", model.time):
                    snapshot("f")
                if clock.due("particles", model.time):
                    snapshot("p")
                for sched, fn in self.callbacks:
                    if sched(model.n_steps):
                        fn(model)
                now = _time.perf_counter()
                wall_due = (case.checkpoint.wall_interval > 0
                            and now - wall_ckpt > case.checkpoint.wall_interval)
                if clock.due("checkpoint", model.time) or wall_due or self._stop_signal:
                    guard.check(dt, inv_h)          # never checkpoint a broken state
                    last_ckpt = checkpoint()
                    wall_ckpt = _time.perf_counter()
                if self._stop_signal:
                    status = "interrupted"
                    reason = (f"stopped by signal {self._stop_signal} at t = {model.time:.6g} s; "
                              f"continue with --restart {out}")
                    break
                if bar is not None:
                    bar.set_description_str(f"{case.run.name}  t = {model.time:.3f}/{tm.end:g} s"
                                            + ("" if self.fixed else f"  dt = {dt:.2e}"),
                                            refresh=False)
                    bar.update(model.time - t)
            if status == "completed":
                if not diag.rows_t or abs(diag.rows_t[-1] - model.time) > self.tol:
                    diag.sample(sim_state["dt_prev"])  # the time series always reach the end
                snapshot("f")
                snapshot("p")
                last_ckpt = checkpoint()               # so a finished run can be extended
        except BlowUpError as err:
            status, reason = "failed", str(err)
        except KeyboardInterrupt:
            status, reason = "interrupted", f"interrupted by the user at t = {model.time:.6g} s"
        except OSError as err:                 # #31: a full disk, a folder gone: name the file
            status, reason = "failed", describe_os_error(err) + f" at t = {model.time:.6g} s"
            io_error = err
        finally:
            self._restore_signal_handlers(old)
            if bar is not None:
                bar.close()
            try:                               # a full disk may fail the last flush too
                diag.close()
                if probes_csv is not None:
                    probes_csv.close()
            except OSError as err:
                if io_error is None:
                    status, io_error = "failed", err
                    reason = describe_os_error(err) + f" at t = {model.time:.6g} s"
        wall = _time.perf_counter() - wall0
        sim_state["wall"] += wall
        summary = self._summary(diag, status, reason, wall, n_water0, sim_state)
        summary["run_id"] = self.run_id
        kept = list_checkpoints(ckpt_dir, self.run_id)
        summary["checkpoint"] = str(kept[-1]) if kept else None
        try:
            atomic_write_json(out / "summary.json", summary)
            summary_note = f"summary.json has \"status\": \"{status}\""
        except OSError as err:
            summary_note = f"summary.json could not be written ({describe_os_error(err)})"
            if io_error is None:
                io_error, status = err, "failed"
                reason = describe_os_error(err)
        if case.output.plots and len(diag.rows_t) > 2 and io_error is None:
            try:
                self._plots(diag, summary)
            except OSError as err:
                io_error, status, reason = err, "failed", describe_os_error(err)
        if io_error is not None:
            where = (f"the last good checkpoint is '{kept[-1]}'; continue with: wavetank run "
                     f"--restart {out}" if kept else "no checkpoint was kept")
            raise OutputError(f"{reason}\n(outputs so far are in '{out}'; {summary_note}; "
                              f"{where})", summary)
        if status == "failed":
            where = (f"; the last good checkpoint is '{kept[-1]}'" if kept else "")
            raise BlowUpError(f"{reason}\n(outputs so far are in '{out}', summary.json has "
                              f"\"status\": \"failed\"{where})")
        return summary

    # ---- signals: SIGINT/SIGTERM finish the step, checkpoint and close the outputs ---------
    def _install_signal_handlers(self):
        import signal
        import threading

        if threading.current_thread() is not threading.main_thread():
            return None

        def handler(signum, frame):
            if self._stop_signal is not None:       # a second signal: stop at once
                raise KeyboardInterrupt
            self._stop_signal = signum

        old = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            old[sig] = signal.signal(sig, handler)
        return old

    @staticmethod
    def _restore_signal_handlers(old) -> None:
        import signal

        for sig, h in (old or {}).items():
            signal.signal(sig, h)

    # ---- after the run ----------------------------------------------------------------
    def _summary(self, diag: Diagnostics, status, reason, wall, n_water0, st) -> dict:
        case, model = self.case, self.model
        t, e, eta = diag.arrays()
        vol = e[:, 2]
        sv = np.array(diag.rows_sv)
        s = {
            "status": status, "reason": reason,
            "case": case.run.name,
            "particles": int(model.particles.n),
            "particles_water": int(model.particles.count(WATER)),
            "particles_water_initial": int(n_water0),
            "cells": int(model.mesh.n_cells), "nodes": int(model.mesh.n_nodes),
            "steps": int(model.n_steps), "time_step": case.time.step,
            "gravity_cfl": None if self.fixed else self.gravity_cfl,
            "dt": self.dt if self.fixed else None,
            "dt_smallest": st["dt_min"] if st["steps_run"] else None,
            "dt_largest": st["dt_max"] if st["steps_run"] else None,
            "t_end": float(model.time),
            "wall_seconds": wall, "wall_seconds_all_legs": st["wall"],
            "restarted_from": str(self.restart_from) if self.restart_from else None,
            "steps_this_leg": st["steps_run"] - getattr(self, "_steps_before", 0),
            "seconds_per_step": wall / max(st["steps_run"] - getattr(self, "_steps_before", 0),
                                           1),
            "phase_seconds": {k: round(v, 3) for k, v in model.timer.seconds.items()},
            "threads": _threads(),
            "volume_drift": float((vol[-1] - vol[0]) / vol[0]) if len(vol) else None,
            "max_abs_volume_drift": float(np.max(np.abs(vol - vol[0])) / vol[0]) if len(vol) else None,
            # the area under the particles' free surface: falls if the water's particles crowd
            "surface_volume_drift": float(sv[-1] / sv[0] - 1.0) if len(sv) else None,
            "max_abs_surface_volume_drift": float(np.max(np.abs(sv / sv[0] - 1.0))) if len(sv) else None,
        }
        names = {WATER: "water", AIR: "air"}
        s["particles_created"] = {names[k]: v for k, v in model.created.items()}
        s["particles_removed"] = {names[k]: v for k, v in model.removed.items()}
        if model.wavemaker is not None:
            s["wavemaker"] = model.wavemaker.report()
        s.update(diag.breaking_summary())        # cases with a [bed]; {} otherwise
        if case.probes.runup:                    # #31: the maximum from the 3-sample median
            from .diagnostics.runup import runup_metrics_from_csv
            s.update(runup_metrics_from_csv(self.out / "probes.csv"))
        if case.wavemaker is not None and case.wavemaker.motion == "solitary":
            s.update(solitary_metrics(case, model, diag))
        if case.wavemaker is not None and case.wavemaker.motion in ("regular", "irregular"):
            s.update(wave_train_metrics(case, model, diag))
        if case.initial.surface == "cosine":
            s.update(standing_wave_metrics(case, t, e, eta[:, list(diag.gauge_x).index(
                next(x for x in diag.gauge_x if abs(x - 0.5 * case.domain.length) < 1e-9))],
                diag.still_depth, status=status))
        return s

    def _plots(self, diag: Diagnostics, summary: dict) -> None:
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
        wm = case.wavemaker
        if wm is not None and wm.motion in ("regular", "irregular"):
            self._wave_train_plots(diag, summary)

    def _wave_train_plots(self, diag: Diagnostics, m: dict) -> None:
        from .diagnostics import wave_analysis as wa
        from .output.plots import plot_height_along_flume, plot_spectra
        from .waves.linear import jonswap

        case, wm = self.case, self.case.wavemaker
        if m["height_at_gauges"]:
            xs = [float(k[1:]) for k in m["height_at_gauges"]]
            settled = None
            if m.get("height_at_gauges_settled"):
                w = m["settled_window"]
                settled = ([float(k[1:]) for k in m["height_at_gauges_settled"]],
                           list(m["height_at_gauges_settled"].values()),
                           f"settled window {w[0]:.1f}–{w[1]:.1f} s")
            plot_height_along_flume(xs, list(m["height_at_gauges"].values()),
                                    self.out / "height_along_flume.png", m["wavelength"],
                                    title=f"{case.run.name}: wave height along the flume",
                                    settled=settled)
        if wm.motion == "irregular":
            t, _, eta = diag.arrays()
            T = wm.tp
            j = int(np.argmin(np.abs(diag.gauge_x - (case.gauges.array or case.gauges.x)[0])))
            t_a = wm.ramp + diag.gauge_x[j] / m["group_velocity"] + 2 * T
            sel = t >= t_a
            if sel.sum() > 64:
                f, S = wa.spectrum(t[sel], eta[sel, j], segments=4)
                plot_spectra(f, S, jonswap(f, wm.hs, wm.tp, wm.gamma), self.out / "spectrum.png",
                             title=f"{case.run.name}: spectrum at x = {diag.gauge_x[j]:g} m")


def energy_scale(potential0: float, case: Case) -> float:
    """The energy (J/m) energy.csv's normalised columns divide by: the initial potential
    energy, but at least a wave of 1% of the depth's, 0.25 ρ g (0.01 d)² L (the guard's floor),
    so a surface that starts flat (E_p0 of particle noise, ~1e-7 J/m) does not read 1e8."""
    f = case.fluid
    floor = 0.25 * f.rho_water * f.gravity * (0.01 * case.initial.depth) ** 2 * case.domain.length
    return max(float(potential0), floor) if floor > 0 else (float(potential0) or 1.0)


def standing_wave_metrics(case: Case, t, e, eta_mid, depth, status: str = "completed") -> dict:
    """Period (fit over the whole record), energy loss and 4th-crest amplitude after 4 periods.

    A figure the record cannot give is None with its reason in ``<figure>_reason``: a run that
    failed (its record ends in a blow-up) measures nothing; the amplitude ratio and the energy
    loss after 4 periods need a record of 4 periods."""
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
    measured = ("period_measured", "fundamental_amplitude", "fundamental_decay_rate",
                "energy_loss_after_4_periods", "amplitude_ratio_after_4_periods")
    if status == "failed":
        for k in measured:
            out[f"{k}_reason"] = "the run failed: its record ends in the blow-up"
        return out
    if len(t) < 10 or t[-1] - t[0] < T:
        for k in measured:
            out[f"{k}_reason"] = (f"the record ({t[-1] - t[0] if len(t) else 0:.3g} s) is "
                                  f"shorter than a period ({T:.4g} s)")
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
    else:
        for k in ("energy_loss_after_4_periods", "amplitude_ratio_after_4_periods"):
            out[f"{k}_reason"] = (f"the record ends at t = {t[-1]:.4g} s, before 4 periods "
                                  f"(4 T = {4 * T:.4g} s)")
        return out
    # at x = L/2 the surface starts in a trough (cos(kL/2) = -1 for k = 2π/L); crests at
    # T/2, 3T/2, ...: the 4th crest is near 3.5 T
    tc, ec = analysis.crests(t, eta_mid)
    keep = ec > 0.2 * case.initial.amplitude      # real crests, not ripples in a trough
    tc, ec = tc[keep], ec[keep]
    if len(tc) >= 4:
        out["amplitude_ratio_after_4_periods"] = float(ec[3] / case.initial.amplitude)
        out["fourth_crest_time"] = float(tc[3])
    else:
        out["amplitude_ratio_after_4_periods_reason"] = (
            f"{len(tc)} crests above 0.2 a at x = L/2 in 4 periods (the ratio takes the 4th)")
    return out


def solitary_metrics(case: Case, model: Model, diag: Diagnostics, t_profile: float = 8.0) -> dict:
    """Crest height and position from the profile at ``t_profile``, celerity from the gauges.

    Each crest is a least-squares fit of A sech²((x − x0)/w) to the upper half of the pulse
    (``analysis.fit_pulse``): the particles' η is noisy (about ±1.5% of H sample to sample),
    and the largest sample is biased upwards by that noise. The largest samples (refined by a
    parabola) are kept as ``*_peak_sample``."""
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
        fit = analysis.fit_pulse(*prof)
        _, ep, _ = analysis.highest_peak(*prof)
        out["crest_height_t8"] = fit["height"]
        out["crest_height_t8_over_target"] = fit["height"] / H
        out["crest_height_t8_peak_sample_over_target"] = float(ep / H)
        out["crest_fit_rms_residual_t8_over_target"] = fit["rms_residual"] / H
        out["crest_position_t8"] = fit["x0"]
        if t0 is not None:
            out["crest_position_theory_t8"] = float(wave1.c * (t_profile - t0))
            out["crest_position_theory_exact_celerity_t8"] = float(
                out["celerity_theory"] * (t_profile - t0))
    t, _, eta = diag.arrays()
    peaks = []
    for j, xg in enumerate(diag.gauge_x):
        if xg <= 0.0 or xg >= case.domain.length:
            continue
        tp, hp, interior = analysis.highest_peak(t, eta[:, j])
        if interior and hp > 0.5 * H:
            fit = analysis.fit_pulse(t, eta[:, j])
            peaks.append((float(xg), fit["x0"], fit["height"], hp))
    peaks.sort()
    out["height_at_gauges"] = {f"x{xg:g}": h / H for xg, _, h, _ in peaks}
    out["height_at_gauges_peak_sample"] = {f"x{xg:g}": hp / H for xg, _, _, hp in peaks}
    out["crest_time_at_gauges"] = {f"x{xg:g}": tc for xg, tc, _, _ in peaks}
    if len(peaks) >= 2:
        (xa, ta, _, _), (xb, tb, _, _) = peaks[0], peaks[-1]
        out["celerity_measured"] = (xb - xa) / (tb - ta)
        out["celerity_gauges"] = [xa, xb]
    return out


def wave_train_metrics(case: Case, model: Model, diag: Diagnostics) -> dict:
    """The wave-train figures of a run (:func:`wave_train_figures` on its gauge records)."""
    from .diagnostics.wave_trains import wave_train_figures

    t, _, eta = diag.arrays()
    return wave_train_figures(case, t, eta, diag.gauge_x)


def _write_paddle_signal(law, out: Path, dt: float) -> None:
    """An irregular paddle's signal (paddle.csv: t, X, U over one repeat) and its components
    (paddle_components.csv: f, wave amplitude, stroke amplitude, phase; the discretised target
    spectrum is S(f) = a² / (2 Δf))."""
    t, X, U = law.signal(max(min(dt, law.tp / 40.0), law.tp / 2000.0))
    with CsvSeries(out / "paddle.csv", ["t", "X", "U"],
                   header={"paddle": f"{law.name} Hs = {law.hs:g} m Tp = {law.tp:g} s "
                           f"gamma = {law.gamma:g} seed = {law.seed}"}) as f:
        for row in zip(t, X, U):
            f.append(row)
    with CsvSeries(out / "paddle_components.csv", ["f", "wave_amplitude", "stroke_amplitude",
                                                   "phase"],
                   header={"df_Hz": f"{1.0 / law.duration:g}"}) as f:
        for row in zip(law.f, law.a, law.s, law.phase):
            f.append(row)


def _threads() -> int:
    from .jit import get_threads
    return get_threads()


def _progress_bar(case: Case, enabled: bool, t0: float):
    """Progress in simulated seconds (steps may vary in length)."""
    if not enabled:
        return None
    import sys

    from tqdm import tqdm

    tty = sys.stderr.isatty()
    return tqdm(total=case.time.end - case.time.start, initial=t0 - case.time.start,
                desc=case.run.name, dynamic_ncols=True,
                mininterval=0.5 if tty else 30.0, file=sys.stderr,
                bar_format="{desc} {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")
