"""Particle state as a struct of arrays. Every particle knows its cell."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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

    def append(self, *, pos, vel, rho, phase, cell) -> None:
        self.pos = np.ascontiguousarray(np.concatenate([self.pos, pos]))
        self.vel = np.ascontiguousarray(np.concatenate([self.vel, vel]))
        self.rho = np.concatenate([self.rho, rho])
        self.phase = np.concatenate([self.phase, phase.astype(np.int8)])
        self.cell = np.concatenate([self.cell, cell.astype(np.int64)])

    def keep(self, mask: np.ndarray) -> None:
        """Drop the particles where ``mask`` is False (all arrays together)."""
        for name in ("pos", "vel", "rho", "phase", "cell"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[mask]))
