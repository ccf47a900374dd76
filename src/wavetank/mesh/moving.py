"""The piston's moving mesh: node x stretched linearly between the paddle X(t) and the far wall,

    x = X + x_ref (L − X) / L,      y unchanged,

so connectivity is fixed, no cell empties, and every cell is an affine image of its reference
shape (areas scale by (L − X)/L). ``check_range`` refuses, before a run, a stroke that would
fold the mesh."""
from __future__ import annotations

import numpy as np

from .triangle_mesh import MeshError, TriangleMesh


class PistonStretch:
    def __init__(self, mesh: TriangleMesh, far_wall_x: float | None = None):
        self.mesh = mesh
        self.ref = mesh.nodes.copy()
        self.x0 = float(self.ref[:, 0].min())
        self.L = float(far_wall_x if far_wall_x is not None else self.ref[:, 0].max())

    def nodes_at(self, X: float) -> np.ndarray:
        xr = self.ref[:, 0] - self.x0
        span = self.L - self.x0
        out = self.ref.copy()
        out[:, 0] = self.x0 + X + xr * (span - X) / span
        return out

    def move_to(self, X: float) -> float:
        """Move the mesh; returns the factor by which every cell's area changed."""
        span = self.L - self.x0
        before = span - (float(self.mesh.nodes[:, 0].min()) - self.x0)
        self.mesh.moved(self.nodes_at(X))
        return (span - X) / before

    def check_range(self, X_min: float, X_max: float) -> None:
        """Raise MeshError if the paddle positions X_min..X_max would fold or crush the mesh."""
        span = self.L - self.x0
        if X_max >= 0.95 * span:
            raise MeshError(f"the piston reaches X = {X_max:.4g} m, within 5% of the far wall "
                            f"(flume length {span:g} m): cells would be crushed; use a longer "
                            "flume (domain.length) or a shorter stroke ([wavemaker] motion)")
        for X in (X_min, X_max):
            nodes = self.nodes_at(X)
            p = nodes[self.mesh.triangles]
            a = 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                       - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
            if np.any(a <= 0):
                c = int(np.flatnonzero(a <= 0)[0])
                raise MeshError(f"the piston at X = {X:.4g} m would turn cell {c} inside out; "
                                "use a shorter stroke ([wavemaker] motion)")
