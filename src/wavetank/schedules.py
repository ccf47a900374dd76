"""When writers and callbacks act, and the run's clock they read.

A schedule answers ``due(clock, name, model)`` after every step. Time schedules put their
times on the run's :class:`~wavetank.timestep.EventClock` (``register``), so an adaptive step
lands exactly on them; each writer registers under its own name, so two writers on the same
interval both fire. Step schedules (:class:`Every`) count steps and never shorten one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .timestep import EventClock


class Schedule(Protocol):
    def register(self, events: EventClock, name: str) -> None: ...

    def due(self, clock: "RunClock", name: str, model) -> bool: ...


@dataclass(frozen=True)
class Every:
    """Fires every ``n`` steps."""
    n: int

    def __call__(self, step: int) -> bool:
        return step % self.n == 0

    def register(self, events: EventClock, name: str) -> None:
        return None

    def due(self, clock: "RunClock", name: str, model) -> bool:
        return model.n_steps % self.n == 0


@dataclass(frozen=True)
class TimeInterval:
    """Fires every ``seconds`` of simulated time, counted from time.start; 0 or None: never."""
    seconds: float | None

    def register(self, events: EventClock, name: str) -> None:
        events.every(name, self.seconds)

    def due(self, clock: "RunClock", name: str, model) -> bool:
        return clock.events.due(name, model.time)


@dataclass(frozen=True)
class SpecifiedTimes:
    """Fires at each of ``times`` (s) inside the run."""
    times: tuple[float, ...]

    def register(self, events: EventClock, name: str) -> None:
        events.at(name, self.times)

    def due(self, clock: "RunClock", name: str, model) -> bool:
        return clock.events.due(name, model.time)


@dataclass(frozen=True)
class Never:
    """For writers that act only at the start or the end of a run."""

    def register(self, events: EventClock, name: str) -> None:
        return None

    def due(self, clock: "RunClock", name: str, model) -> bool:
        return False


@dataclass
class RunClock:
    """The loop's state besides the model: the event times, the last step, the Courant rate
    the next adaptive step is chosen from, and running statistics (kept in checkpoints)."""
    events: EventClock
    dt: float                       # the last step's Δt (before the first: the planned one)
    dt_prev: float                  # the adaptive rule's own last value
    inv_h: np.ndarray               # 1/h per cell, h = √(2A) (refreshed as the mesh moves)
    rate: float = 0.0               # max |v|/h (1/s) after the last step
    steps_run: int = 0
    dt_min: float = math.inf
    dt_max: float = 0.0
    wall: float = 0.0               # wall seconds of the earlier legs (restarts)

    @property
    def tol(self) -> float:
        return self.events.tol

    def stats(self) -> dict:
        return {"dt_prev": self.dt_prev, "rate": self.rate, "wall": self.wall,
                "dt_min": self.dt_min, "dt_max": self.dt_max, "steps_run": self.steps_run}

    def restore_stats(self, st: dict) -> None:
        self.dt_prev, self.rate, self.wall = st["dt_prev"], st["rate"], st["wall"]
        self.dt_min, self.dt_max, self.steps_run = st["dt_min"], st["dt_max"], st["steps_run"]
