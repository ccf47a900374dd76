"""Callbacks: things the run does after a step that write no output of their own.

A callback has a ``name``, a ``schedule`` and ``__call__(sim)``; ``open(sim)`` and
``close(sim)`` run before the first step and when the run stops. The defaults
(``Simulation`` adds them) are the blow-up guard, the energy-growth check, the signal handler
and the progress bar; ``Simulation.add_callback(schedule, fn)`` adds a ``fn(model)``.
"""
from __future__ import annotations

import sys
from typing import Callable

import numpy as np

from .schedules import Every, Schedule, TimeInterval
from .timestep import max_courant_rate


class Callback:
    name = "callback"
    schedule: Schedule = Every(1)

    def open(self, sim) -> None:
        return None

    def due(self, clock, model) -> bool:
        return self.schedule.due(clock, self.name, model)

    def __call__(self, sim) -> None:
        raise NotImplementedError

    def close(self, sim) -> None:
        return None


class FunctionCallback(Callback):
    """``fn(model)`` on a schedule (``Simulation.add_callback``)."""

    def __init__(self, schedule: Schedule, fn: Callable, name: str = "user"):
        self.schedule, self.fn, self.name = schedule, fn, name

    def __call__(self, sim) -> None:
        self.fn(sim.model)


class GuardCallback(Callback):
    """The blow-up guard (``guard.Guard``) after every ``guard.check_every``-th step; on the
    steps between, an adaptive run still measures the Courant rate its next Δt needs."""

    name = "guard"

    def open(self, sim) -> None:
        self.guard, self.adaptive = sim.guard, not sim.fixed

    def __call__(self, sim) -> None:
        model, clock = sim.model, sim.clock
        if model.stretch is not None:
            clock.inv_h = 1.0 / np.sqrt(2.0 * model.mesh.areas)
        if model.n_steps % self.guard.check_every == 0:
            clock.rate = self.guard.check(clock.dt, clock.inv_h)
        elif self.adaptive:
            clock.rate = max_courant_rate(model.particles.vel, model.particles.cell,
                                          clock.inv_h)[0]


class EnergyGrowthCheck(Callback):
    """The guard's energy check in a closed tank, on the energy writer's schedule."""

    name = "energy_check"

    def __init__(self, interval: float, energy_writer):
        self.schedule, self.energy = TimeInterval(interval), energy_writer

    def __call__(self, sim) -> None:
        sim.guard.check_energy(self.energy.last_energy)


class StopOnSignal(Callback):
    """SIGINT/SIGTERM finish the step, checkpoint (the checkpoint writer sees
    ``sim.stop_signal``) and end the run as "interrupted"; a second signal stops at once."""

    name = "signals"

    def open(self, sim) -> None:
        import signal
        import threading

        self.old = {}
        if threading.current_thread() is not threading.main_thread():
            return

        def handler(signum, frame):
            if sim.stop_signal is not None:       # a second signal: stop at once
                raise KeyboardInterrupt
            sim.stop_signal = signum

        for sig in (signal.SIGINT, signal.SIGTERM):
            self.old[sig] = signal.signal(sig, handler)

    def __call__(self, sim) -> None:
        if sim.stop_signal is not None:
            sim.stop("interrupted", f"stopped by signal {sim.stop_signal} at t = "
                     f"{sim.model.time:.6g} s; continue with --restart {sim.out}")

    def close(self, sim) -> None:
        import signal

        for sig, h in self.old.items():
            signal.signal(sig, h)


class ProgressBar(Callback):
    """Progress in simulated seconds (steps may vary in length), on stderr."""

    name = "progress"

    def open(self, sim) -> None:
        from tqdm import tqdm

        case, tty = sim.case, sys.stderr.isatty()
        self.t = sim.model.time
        self.bar = tqdm(total=case.time.end - case.time.start,
                        initial=self.t - case.time.start, desc=case.run.name,
                        dynamic_ncols=True, mininterval=0.5 if tty else 30.0, file=sys.stderr,
                        bar_format="{desc} {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")

    def __call__(self, sim) -> None:
        m, tm = sim.model, sim.case.time
        self.bar.set_description_str(f"{sim.case.run.name}  t = {m.time:.3f}/{tm.end:g} s"
                                     + ("" if sim.fixed else f"  dt = {sim.clock.dt:.2e}"),
                                     refresh=False)
        self.bar.update(m.time - self.t)
        self.t = m.time

    def close(self, sim) -> None:
        self.bar.close()
