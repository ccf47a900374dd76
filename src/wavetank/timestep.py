"""Time-step control: a pure new-Δt rule, landing on output times, and the Courant kernel.

The rule (``new_dt``), for cells of size h_c = √(2 A_c) (the edge of a right-triangle cell):

1. **Particle Courant number.** No particle may cross more than ``cfl`` of its cell per step:
   Δt ≤ cfl / max_p(|v_p| / h_c(p)). The RK3 walk follows a particle across any number of cells,
   so this is an accuracy bound (the interpolant is frozen over the step), not a stability one.
2. **Free-surface gravity waves.** The surface moves with the particles (explicitly) while the
   pressure that restores it is implicit in the velocity only; a surface mode of wavenumber k
   then behaves like a harmonic oscillator of frequency ω integrated by a symplectic-Euler-like
   splitting, stable for ωΔt < 2. The shortest mode the mesh carries has wavelength 2h, so
   k = π/h and, in deep water, ω² = g k (ρ_w − ρ_a)/(ρ_w + ρ_a) ≤ g π / h. The density jump only
   lowers ω (by (ρ_w − ρ_a)/(ρ_w + ρ_a) = 0.998 at 1000:1), so the bound is
   Δt ≤ 2 √(h/(π g)) = 1.13 √(h/g) for stability; ``gravity_cfl`` multiplies √(h_min/g).
   Accuracy needs a smaller step than stability: 0.025 without particle shifting (where the
   step stops costing energy) and 0.063 with the free shift, which undoes the crowding that
   larger steps cause (``default_gravity_cfl``; measurements: docs/development/time-step.md).
3. **Smoothness.** Δt grows at most by ``max_growth`` per step (it may fall at once) and never
   exceeds ``dt_max``. The growth is from the rule's own last value: a step that ``land``
   shortened does not restart it, or Δt would never exceed what ``max_growth`` reaches between
   two outputs.

``land`` then shortens the step so it ends exactly on the next output time, splitting the last
stretch in two equal steps rather than leaving a sliver.

**The PIC fraction α keeps its per-step meaning** when Δt changes: each transfer blends α of PIC
into the FLIP update, so the PIC damping rate is α/Δt. The FLIP noise is generated per
transfer, not per second, so α is held per step (docs/development/time-step.md).
"""
from __future__ import annotations

import math

import numpy as np

from .jit import jit_parallel, prange


@jit_parallel
def max_courant_rate(vel, cell, inv_h):
    """max_p |v_p| / h_{cell(p)} (1/s), and the particle where it is reached."""
    n = vel.shape[0]
    nt = 64
    best = np.zeros(nt)
    where = np.zeros(nt, dtype=np.int64)
    chunk = (n + nt - 1) // nt
    for k in prange(nt):
        b = 0.0
        w = -1
        for p in range(k * chunk, min(n, (k + 1) * chunk)):
            r = (vel[p, 0] * vel[p, 0] + vel[p, 1] * vel[p, 1]) * inv_h[cell[p]] * inv_h[cell[p]]
            if r > b or not (r == r):     # NaN wins: the guard reports it
                b = r
                w = p
                if not (r == r):
                    break
        best[k] = b
        where[k] = w
    b = 0.0
    w = -1
    for k in range(nt):
        if best[k] > b or not (best[k] == best[k]):
            b = best[k]
            w = where[k]
            if not (b == b):
                break
    return math.sqrt(b), w


GRAVITY_CFL_SHIFTED = 0.063
GRAVITY_CFL_UNSHIFTED = 0.025


def default_gravity_cfl(case) -> float:
    """``time.gravity_cfl`` if the case sets it, else 0.063 with the free particle shift
    (``particles.shift_time > 0``, ``shift_surface = "free"``: the defaults, or its
    water-weighted form ``"water"``) and 0.025 with no shift or the tangential one.

    Why two values: without shifting the loss at larger steps is particle crowding (item 2 of
    the module docstring), and 0.025 is where it stops. With shifting the crowding is undone and
    a larger step loses *less*: each step's transfer and projection smooth the particles' velocity
    a little, so fewer steps smooth it less. The tangential shift goes the other way: the
    crowding it leaves in the surface band grows with the step, so it keeps 0.025
    (measurements: docs/development/time-step.md)."""
    tm = case.time
    if tm.gravity_cfl is not None:
        return float(tm.gravity_cfl)
    p = case.particles
    free = p.shift_time > 0 and p.shift_surface in ("free", "water")
    return GRAVITY_CFL_SHIFTED if free else GRAVITY_CFL_UNSHIFTED


def new_dt(dt_prev: float, rate: float, h_min: float, g: float, *, cfl: float,
           gravity_cfl: float, dt_max: float | None, max_growth: float) -> float:
    """The next Δt from the last one and the Courant rate max |v|/h (1/s). Pure."""
    dt = max_growth * dt_prev
    if rate > 0.0:
        dt = min(dt, cfl / rate)
    if g > 0.0:
        dt = min(dt, gravity_cfl * math.sqrt(h_min / g))
    if dt_max is not None:
        dt = min(dt, dt_max)
    return dt


def first_dt(h_min: float, g: float, *, gravity_cfl: float, dt_max: float | None) -> float:
    """A safe first step when the case gives none: a tenth of the gravity bound."""
    dt = 0.1 * gravity_cfl * math.sqrt(h_min / g) if g > 0 else 1e-3
    return min(dt, dt_max) if dt_max is not None else dt


def land(t: float, dt: float, t_next: float) -> tuple[float, bool]:
    """Shorten ``dt`` so the clock lands on ``t_next``; returns (Δt, lands exactly)."""
    left = t_next - t
    if left <= dt * (1.0 + 1e-9):
        return left, True
    if left < 2.0 * dt:
        return 0.5 * left, False
    return dt, False


class EventClock:
    """The times at which something must happen (outputs, profiles, checkpoints, the end).

    ``next_after(t)`` is the earliest event strictly after t; ``due(name, t)`` says whether the
    event ``name`` falls due at t (within ``tol``) and moves it on to its next occurrence after
    t. A periodic event jumps there in one step (k = ⌊(t − start)/interval⌋ + 1), so an interval
    far below the step costs nothing and a loop over its occurrences never hides a signal.
    """

    def __init__(self, start: float, end: float, tol: float):
        self.start, self.end, self.tol = float(start), float(end), float(tol)
        self.intervals: dict[str, float] = {}
        self.fixed: dict[str, list[float]] = {}
        self.next: dict[str, float] = {}

    def every(self, name: str, interval: float, first: float | None = None) -> None:
        if interval and interval > 0:
            self.intervals[name] = float(interval)
            self.next[name] = self.start + interval if first is None else first

    def at(self, name: str, times) -> None:
        ts = sorted(float(t) for t in times if self.start - self.tol <= t <= self.end + self.tol)
        if ts:
            self.fixed[name] = ts
            self.next[name] = ts[0]

    def skip_to(self, t: float) -> None:
        """After a restart at t: every event moves to its first occurrence after t."""
        for name in list(self.next):
            self._pass(name, t)

    def next_after(self, t: float) -> float:
        cand = [v for v in self.next.values() if v > t + self.tol]
        return min([self.end] + cand)

    def due(self, name: str, t: float) -> bool:
        v = self.next.get(name)
        if v is None or t < v - self.tol:
            return False
        self._pass(name, t)
        return True

    def _pass(self, name: str, t: float) -> None:
        """Move ``name`` to its first occurrence after t + tol (the occurrence the walk one
        interval at a time would reach, found without the walk)."""
        if name not in self.next or self.next[name] > t + self.tol:
            return
        if name in self.intervals:
            iv = self.intervals[name]
            k_now = round((self.next[name] - self.start) / iv)
            k = max(k_now + 1, math.floor((t + self.tol - self.start) / iv) + 1)
            while self.start + k * iv <= t + self.tol:          # round-off: at most a step
                k += 1
            while k - 1 > k_now and self.start + (k - 1) * iv > t + self.tol:
                k -= 1
            self.next[name] = self.start + k * iv
            return
        ts = self.fixed[name]
        while ts and ts[0] <= t + self.tol:
            ts.pop(0)
        if ts:
            self.next[name] = ts[0]
        else:
            del self.next[name]

    def _advance(self, name: str) -> None:
        if name in self.intervals:
            # count from the start so that rounding never accumulates
            k = round((self.next[name] - self.start) / self.intervals[name]) + 1
            self.next[name] = self.start + k * self.intervals[name]
        else:
            ts = self.fixed[name]
            ts.pop(0)
            if ts:
                self.next[name] = ts[0]
            else:
                del self.next[name]

    def state(self) -> dict:
        return {"next": dict(self.next), "fixed": {k: list(v) for k, v in self.fixed.items()}}

    def restore(self, state: dict) -> None:
        self.next = {k: float(v) for k, v in state["next"].items()}
        self.fixed = {k: [float(x) for x in v] for k, v in state["fixed"].items()}
