"""Point probes on the mesh fields and the force on the far wall.

Pressure at a point is the P1 pressure interpolated in its cell; velocity is the cell's P0
velocity (the paper's velocity space). The force on the far wall (per metre of flume width) is
∫ p dy over the wall's edges with the P1 pressure (exact for the linear pressure on each edge),
relative to the pressure at the open top (p = 0) or at the closed tank's reference node.
A run-up gauge (:mod:`.runup`) adds the shoreline's x and height on a beach.
"""
from __future__ import annotations

import numpy as np

from ..particles.seeding import initial_cells


class Probes:
    def __init__(self, mesh, points, wall: str | None = "right", runup=None):
        self.runup = runup               # a RunupGauge, or None
        self.points = np.asarray(points, dtype=float).reshape(-1, 2)
        self.mesh = mesh
        self.wall = mesh.tag(wall) if wall is not None else None
        self._cells = initial_cells(mesh, self.points) if len(self.points) else np.zeros(0, int)

    def columns(self) -> list[str]:
        cols = []
        for x, y in self.points:
            cols += [f"p_x{x:g}_y{y:g}", f"u_x{x:g}_y{y:g}", f"v_x{x:g}_y{y:g}"]
        if self.wall is not None:
            cols.append("force_far_wall_N_per_m")
        if self.runup is not None:
            cols += self.runup.columns()
        return cols

    def sample(self, pressure, cell_u, particles=None, mesh=None) -> list[float]:
        """``mesh``: the triangulation ``pressure`` and ``cell_u`` belong to, if not the one
        the probes were built on (mesh.diagonal = "switching": the model's active one). The
        probes walk to their cells in it (same nodes, so each stays in its rectangle)."""
        m = self.mesh = mesh if mesh is not None else self.mesh
        row = []
        if len(self.points):
            # the mesh may have moved (piston): walk each probe to its cell again
            from ..meshquery.locate import locate_all
            st = np.empty(len(self.points), dtype=np.int64)
            tag = np.empty(len(self.points), dtype=np.int64)
            locate_all(self.points, self._cells, m.inverse_maps, m.neighbours, 10_000, st, tag)
            imap = m.inverse_maps[self._cells]
            d = self.points - imap[:, 0:2]
            l1 = imap[:, 2] * d[:, 0] + imap[:, 3] * d[:, 1]
            l2 = imap[:, 4] * d[:, 0] + imap[:, 5] * d[:, 1]
            lam = np.stack([1.0 - l1 - l2, l1, l2], axis=1)
            p = np.sum(lam * pressure[m.triangles[self._cells]], axis=1)
            u = cell_u[self._cells]
            for i in range(len(self.points)):
                row += [p[i], u[i, 0], u[i, 1]]
        if self.wall is not None:
            e = m.boundary_edges[m.boundary_edge_tags == self.wall]
            a, b = m.nodes[e[:, 0]], m.nodes[e[:, 1]]
            length = np.linalg.norm(b - a, axis=1)
            row.append(float(np.sum(0.5 * (pressure[e[:, 0]] + pressure[e[:, 1]]) * length)))
        if self.runup is not None:
            row += self.runup.sample(particles)
        return row
