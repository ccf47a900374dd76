"""The pressure Poisson problem of Eq. 8 on P1, with the P0 density:

    Δt ∫ (1/ρ) ∇p · ∇q = ∫ u* · ∇q − ∮ h·n q      for all q in P1,

and p = 0 on Dirichlet nodes (the open top, or one reference node in a closed basin, which
fixes the pressure level of the otherwise pure-Neumann problem). The matrix is assembled into a
fixed pattern each step and factorised directly (SuperLU); at the sizes of the paper's meshes
(≤ 1e4 nodes) that is a few milliseconds.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from .assembly import Pattern, load_grad_test, stiffness_elements


class PressureSolver:
    def __init__(self, mesh, dirichlet_nodes: np.ndarray):
        self.mesh = mesh
        self.pattern = Pattern(mesh.triangles, mesh.n_nodes)
        self.dirichlet = np.asarray(dirichlet_nodes, dtype=np.int64)
        if self.dirichlet.size == 0:
            raise ValueError("the pressure problem needs at least one Dirichlet node")
        self._zero, self._diag = self.pattern.dirichlet_mask(self.dirichlet)
        self.refresh_geometry()

    def refresh_geometry(self) -> None:
        """Call after the mesh nodes move."""
        self._stiff = stiffness_elements(self.mesh.areas, self.mesh.shape_gradients)

    def solve(self, rho_cell: np.ndarray, ustar_cell: np.ndarray, dt: float,
              boundary_flux: np.ndarray | None = None) -> np.ndarray:
        """boundary_flux: ∮ h·n φ_i per node (n_nodes,), or None for fixed walls."""
        m = self.mesh
        K = self.pattern.assemble((dt / rho_cell)[:, None, None] * self._stiff)
        K.data[self._zero] = 0.0
        K.data[self._diag] = 1.0
        b = load_grad_test(m.areas, m.shape_gradients, ustar_cell, m.triangles, m.n_nodes)
        if boundary_flux is not None:
            b -= boundary_flux
        b[self.dirichlet] = 0.0
        lu = spla.splu(K.tocsc(), permc_spec="MMD_AT_PLUS_A")
        return lu.solve(b)
