"""ParaView series (mesh fields, particles) and the paddle's signal."""
from __future__ import annotations

from ..output.timeseries import CsvSeries
from ..output.vtk import PvdSeries, write_mesh_snapshot, write_particle_snapshot
from ..schedules import TimeInterval
from .base import Writer


class _Snapshots(Writer):
    """A PVD series written at most once per time (the schedule and the end may coincide)."""

    def __init__(self, interval: float):
        self.schedule = TimeInterval(interval)
        self.written: set[float] = set()

    def open(self, sim, resume) -> None:
        self.series = PvdSeries(sim.out, self.name)
        self.case = sim.case
        if resume is not None:
            _, meta = resume
            self.series.resume(meta["entries"], sim.resume_until)
            self.written = {float(t) for t in meta["written"]}

    def write(self, model, clock) -> None:
        t = round(model.time, 9)
        if t not in self.written and self._snapshot(model):
            self.written.add(t)

    def finish(self, model, clock) -> None:
        self.write(model, clock)

    def state(self):
        return {}, {"entries": self.series.entries, "written": sorted(self.written)}


class FieldWriter(_Snapshots):
    """fields.pvd: the mesh's pressure, velocity and density. The t = 0 snapshot has the
    particles' cell means and no pressure (NaN: none is solved before the first step), so
    fields.pvd and particles.pvd share one time axis."""

    name = "fields"

    def start(self, model, clock) -> None:
        self.write(model, clock)

    def _snapshot(self, model) -> bool:
        p, u, rho = model.last.pressure, model.last.cell_u, model.last.cell_rho
        if p is None:
            f0 = model.transfer.to_mesh(model.particles, model.mesh)
            u, rho = f0.u, f0.rho
        write_mesh_snapshot(self.series, model.time, model.mesh.nodes, model.mesh.triangles,
                            p, u, rho)
        return True


class ParticleWriter(_Snapshots):
    """particles.pvd: positions, velocities and phases (every ``output.particle_stride``-th)."""

    name = "particles"

    def start(self, model, clock) -> None:
        self.write(model, clock)

    def _snapshot(self, model) -> bool:
        p = model.particles
        write_particle_snapshot(self.series, model.time, p.pos, p.vel, p.phase,
                                stride=self.case.output.particle_stride)
        return True


class PaddleSignalWriter(Writer):
    """An irregular paddle's signal (paddle.csv: t, X, U over one repeat) and its components
    (paddle_components.csv: f, wave amplitude, stroke amplitude, phase; the discretised target
    spectrum is S(f) = a² / (2 Δf)), written once at the start of a fresh run."""

    name = "paddle"

    def open(self, sim, resume) -> None:
        self.out, self.dt = sim.out, sim.dt

    def start(self, model, clock) -> None:
        law = model.wavemaker
        # the run's Δt, but at least Tp/2000: a tiny Δt would not make the file a record
        # of millions of rows
        t, X, U = law.signal(max(min(self.dt, law.tp / 40.0), law.tp / 2000.0))
        with CsvSeries(self.out / "paddle.csv", ["t", "X", "U"],
                       header={"paddle": f"{law.name} Hs = {law.hs:g} m Tp = {law.tp:g} s "
                               f"gamma = {law.gamma:g} seed = {law.seed}"}) as f:
            for row in zip(t, X, U):
                f.append(row)
        with CsvSeries(self.out / "paddle_components.csv",
                       ["f", "wave_amplitude", "stroke_amplitude", "phase"],
                       header={"df_Hz": f"{1.0 / law.duration:g}"}) as f:
            for row in zip(law.f, law.a, law.s, law.phase):
                f.append(row)
