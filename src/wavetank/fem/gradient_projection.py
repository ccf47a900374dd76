"""Eq. 12: L2 projection of the P0 field (1/ρ)∇p onto continuous P1 vectors,

    ∫ r · s = ∫ (1/ρ) ∇p · s    for all s in P1²,

with the consistent P1 mass matrix (factorised once per mesh geometry). In gravitational
equilibrium (1/ρ)∇p = g is continuous across the interface although ρ and ∇p jump; projecting
it removes the spurious interface velocities that the P0 (1/ρ)∇p drives (Section 3.5.2)."""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from .assembly import Pattern, load_p0_test_p1, mass_elements


def cell_gradient(p: np.ndarray, triangles: np.ndarray, grads: np.ndarray) -> np.ndarray:
    """∇p on each cell, shape (nc, 2)."""
    return np.einsum("ei,eik->ek", p[triangles], grads)


class GradientProjector:
    def __init__(self, mesh, pattern: Pattern | None = None):
        self.mesh = mesh
        self.pattern = pattern or Pattern(mesh.triangles, mesh.n_nodes)
        self.refresh_geometry()

    def refresh_geometry(self, area_scale: float | None = None) -> None:
        """After the nodes move. ``area_scale``: every cell's area is ``area_scale`` times its
        area at the last factorisation (a uniform stretch), so M scales by it too and the
        factorisation is kept."""
        if area_scale is not None and hasattr(self, "_lu"):
            self._scale *= area_scale
            return
        M = self.pattern.assemble(mass_elements(self.mesh.areas))
        self._lu = spla.splu(M.tocsc(), permc_spec="MMD_AT_PLUS_A")
        self._scale = 1.0

    def project(self, vec_p0: np.ndarray) -> np.ndarray:
        m = self.mesh
        rhs = load_p0_test_p1(m.areas, vec_p0, m.triangles, m.n_nodes)
        return self._lu.solve(rhs) / self._scale
