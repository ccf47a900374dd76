"""checkpoints/: the model, the clock and every writer's state, so a restart continues bit
for bit. Written every ``checkpoint.interval`` of simulated time, every
``checkpoint.wall_interval`` wall seconds, when a stop is requested (a signal), and at the end
of a completed run; the guard checks the state first, so a checkpoint is never of a broken one.
"""
from __future__ import annotations

import time as _time
from pathlib import Path

from ..case import case_to_toml
from ..output.checkpoint import write_checkpoint
from ..schedules import TimeInterval
from .base import Writer


class CheckpointWriter(Writer):
    name = "checkpoint"

    def __init__(self, interval: float, wall_interval: float, keep: int):
        self.schedule = TimeInterval(interval)
        self.wall_interval, self.keep = float(wall_interval), int(keep)
        self.last: Path | None = None

    def open(self, sim, resume) -> None:
        self.sim = sim
        self.folder = sim.out / "checkpoints"
        self.wall_last = _time.perf_counter()

    def due(self, clock, model) -> bool:
        now = _time.perf_counter()
        wall_due = self.wall_interval > 0 and now - self.wall_last > self.wall_interval
        return (self.schedule.due(clock, self.name, model) or wall_due
                or self.sim.stop_signal is not None)

    def write(self, model, clock) -> None:
        self.sim.guard.check(clock.dt, clock.inv_h)      # never checkpoint a broken state
        self._write(model, clock)
        self.wall_last = _time.perf_counter()

    def finish(self, model, clock) -> None:
        self._write(model, clock)                        # so a finished run can be extended

    def _write(self, model, clock) -> None:
        sim = self.sim
        arrays, mmeta = model.state()
        writers = {}
        for w in sim.writers:
            warr, wmeta = w.state()
            arrays.update({w.checkpoint_prefix + k: v for k, v in warr.items()})
            writers[w.name] = wmeta
        stats = dict(clock.stats(), wall=clock.wall + (_time.perf_counter() - sim.wall0))
        meta = {"case": case_to_toml(sim.case), "run_id": sim.run_id,
                "time": model.time, "model": mmeta,
                "sim": stats, "clock": clock.events.state(), "n_water0": sim.n_water0,
                "reference": sim.reference.saved(), "writers": writers}
        self.last = write_checkpoint(self.folder, model.n_steps, arrays, meta, self.keep)


def writer_resume(arrays: dict, meta: dict, writer) -> tuple[dict, dict] | None:
    """A writer's ``(arrays, meta)`` from a checkpoint, or None if it had none."""
    if writer.name not in meta["writers"]:
        return None
    pre = writer.checkpoint_prefix
    return ({k[len(pre):]: v for k, v in arrays.items() if k.startswith(pre)},
            meta["writers"][writer.name])
