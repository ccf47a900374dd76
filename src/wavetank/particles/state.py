"""Particle state as a struct of arrays. Every particle knows its cell."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernels.sort import cell_order, gather_rows

WATER, AIR = 0, 1
PHASE_NAMES = ("water", "air")


@dataclass(eq=False)
class Particles:
    pos: np.ndarray     # (n, 2) float64
    vel: np.ndarray     # (n, 2) float64
    rho: np.ndarray     # (n,) float64
    phase: np.ndarray   # (n,) int8: WATER or AIR
    cell: np.ndarray    # (n,) int64
    area: float         # area (m² per m width) each particle represents at seeding

    @property
    def n(self) -> int:
        return self.pos.shape[0]

    def count(self, phase: int) -> int:
        return int(np.count_nonzero(self.phase == phase))

    ARRAYS = ("pos", "vel", "rho", "phase", "cell")   # the per-particle arrays, in this order
    _DTYPES = (np.float64, np.float64, np.float64, np.int8, np.int64)

    def _stores(self) -> dict[str, np.ndarray] | None:
        """The arrays' backing buffers when every array is a leading view of its own (spare
        capacity after it); None when an array was replaced from outside (restore, tests)."""
        st = getattr(self, "_store", None)
        if st is None:
            return None
        for name in self.ARRAYS:
            a = getattr(self, name)
            if a.base is not st[name] or a.shape[0] != self.n:
                return None
        return st

    def _reslice(self, st: dict[str, np.ndarray], n: int) -> None:
        self._store = st
        for name in self.ARRAYS:
            setattr(self, name, st[name][:n])

    def append(self, *, pos, vel, rho, phase, cell) -> None:
        """Add particles at the end. The arrays keep spare capacity (grown by a quarter when
        full), so adding a few particles a step does not copy all of them."""
        n, k = self.n, len(rho)
        new = {"pos": pos, "vel": vel, "rho": rho, "phase": phase, "cell": cell}
        st = self._stores()
        if st is None or st["rho"].shape[0] < n + k:
            cap = int(1.25 * (n + k)) + 1024
            fresh = {}
            for name, dt in zip(self.ARRAYS, self._DTYPES):
                a = getattr(self, name)
                buf = np.empty((cap,) + a.shape[1:], dtype=dt)
                buf[:n] = a
                fresh[name] = buf
            st = fresh
        for name, dt in zip(self.ARRAYS, self._DTYPES):
            st[name][n:n + k] = np.asarray(new[name]).astype(dt, copy=False)
        self._reslice(st, n + k)

    def keep(self, mask: np.ndarray) -> None:
        """Drop the particles where ``mask`` is False (all arrays together), in place: the
        last kept particles move into the holes, so the work is proportional to the number
        dropped (deterministic: the same mask gives the same order)."""
        mask = np.asarray(mask, dtype=bool)
        n = self.n
        n_new = int(np.count_nonzero(mask))
        if n_new == n:
            return
        holes = np.flatnonzero(~mask[:n_new])
        movers = n_new + np.flatnonzero(mask[n_new:])
        st = self._stores()
        if st is None:
            st = {name: np.ascontiguousarray(getattr(self, name)) for name in self.ARRAYS}
            st = {name: (a if a.base is None else a.copy()) for name, a in st.items()}
        for name in self.ARRAYS:
            a = st[name]
            a[holes] = a[movers]
        self._reslice(st, n_new)

    def sort_by_cell(self) -> None:
        """Reorder the particles by cell (stable), so that kernels walking the particles read
        the mesh arrays in order (measured: advection of Table 2's 360 000 particles 9.3 → 5.6
        ms)."""
        cell = np.ascontiguousarray(self.cell, dtype=np.int64)
        order = cell_order(cell, int(cell.max()) + 1 if cell.size else 0)
        st = self._stores()
        # one array at a time, so the peak is the state plus one array's copy (sorting them
        # all at once held a second copy of the whole state: 145 B per particle at 2e6)
        for name in self.ARRAYS:
            a = np.ascontiguousarray(getattr(self, name))
            b = np.empty_like(a)
            gather_rows(a, order, b)
            if st is not None:
                a[...] = b                        # in place: the spare capacity is kept
            else:
                setattr(self, name, b)
        if st is None:
            self._store = None
