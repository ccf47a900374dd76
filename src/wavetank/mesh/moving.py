"""The paddle's moving mesh (piston or flap): node x stretched between the paddle X(t) and a
fixed line, y unchanged, connectivity fixed, so no cell empties.

* Whole flume (the default): x = X + x_ref (L − X) / L. Every cell is an affine image of its
  reference shape and every area scales by the same factor (L − X)/L.
* A zone of length Lz in front of the piston (``zone_length``): x = X + x_ref (Lz − X) / Lz for
  x_ref < Lz, nodes beyond stay put (a bar or slope further on does not move). Cells inside the
  zone scale by (Lz − X)/Lz, cells beyond by 1; a cell that straddles x = Lz (none on a gmsh
  mesh, which has a mesh line there) is distorted. The zone's bed must be flat
  (:meth:`PaddleMeshMotion.check_bed_flat`), else the bed itself would move.

* A flap (``hinge_y``, ``still_level``): the paddle's excursion varies with height,
  X(y) = X f(y), f = max(0, (y − y_h) / (y_s − y_h)) (1 at the still-water level y_s, 0 at and
  below the hinge y_h), and each row of nodes stretches with its own X(y). The wall above the
  hinge stays a straight line through it (a flat flap turned by atan(X / (y_s − y_h)); its
  length grows by a factor 1/cos of that angle, a second-order effect), the wall below it
  does not move. Cell areas change row by row, so the operators are rebuilt at every move,
  and the wall's normals turn (``rotates``).

``check_range`` refuses, before a run, a stroke that would fold or crush the mesh."""
from __future__ import annotations

import numpy as np

from .triangle_mesh import MeshError, TriangleMesh


# the case keys that set a paddle's stroke (named in the messages)
STROKE_KEYS = ("wavemaker.amplitude, wavemaker.height or wavemaker.hs, or the period "
               "wavemaker.period / tp, or the wavemaker.file record")


class PaddleMeshMotion:
    """The nodes of one triangulation following the paddle (``move_to(X)``), as above."""

    def __init__(self, mesh: TriangleMesh, far_wall_x: float | None = None,
                 zone_length: float | None = None, hinge_y: float | None = None,
                 still_level: float | None = None):
        self.mesh = mesh
        self.ref = mesh.nodes.copy()
        self.x0 = float(self.ref[:, 0].min())
        self.L = float(far_wall_x if far_wall_x is not None else self.ref[:, 0].max())
        self.X = 0.0
        span = self.L - self.x0
        self.zone: float | None = None
        if zone_length is not None and float(zone_length) < span * (1.0 - 1e-12):
            self.zone = float(zone_length)
            self._moving = np.flatnonzero(self.ref[:, 0] - self.x0 < self.zone)
        self.profile: np.ndarray | None = None      # f(y) per node; None: a piston (f = 1)
        if hinge_y is not None:
            if still_level is None or not still_level > hinge_y:
                raise MeshError(f"the flap's hinge (y = {hinge_y:g} m) must lie below the "
                                f"still-water level (y = {still_level}); use a smaller "
                                "wavemaker.hinge_depth")
            self.profile = np.maximum(0.0, (self.ref[:, 1] - hinge_y) / (still_level - hinge_y))
            self.hinge_y = float(hinge_y)

    @property
    def uniform(self) -> bool:
        """True when the whole flume stretches (every area scales by one factor)."""
        return self.zone is None and self.profile is None

    @property
    def rotates(self) -> bool:
        """True for a flap: the paddle wall turns, its normals change with X."""
        return self.profile is not None

    def _excursion(self, X: float, idx=slice(None)):
        return X if self.profile is None else X * self.profile[idx]

    @property
    def span(self) -> float:
        """Length of the stretched part: the zone, or the whole flume."""
        return self.zone if self.zone is not None else self.L - self.x0

    def nodes_at(self, X: float) -> np.ndarray:
        out = self.ref.copy()
        if self.zone is None:
            xr = self.ref[:, 0] - self.x0
            span = self.L - self.x0
            Xn = self._excursion(X)
            out[:, 0] = self.x0 + Xn + xr * (span - Xn) / span
            return out
        idx = self._moving
        xr = self.ref[idx, 0] - self.x0
        Xn = self._excursion(X, idx)
        out[idx, 0] = self.x0 + Xn + xr * (self.zone - Xn) / self.zone
        return out

    def wall_velocity(self, U: float) -> np.ndarray:
        """Per-node velocity (nv, 2) of the paddle wall moving at U at the still-water line
        (a flap: U f(y)); only the wall's nodes are read."""
        out = np.zeros_like(self.ref)
        out[:, 0] = U if self.profile is None else U * self.profile
        return out

    def move_to(self, X: float) -> float | None:
        """Move the mesh to the paddle position X. Whole flume: returns the factor by which
        every cell's area changed. Zone: returns None (the zone's cells scaled, the others did
        not: geometry-dependent operators must be rebuilt when X changed)."""
        if self.uniform:
            span = self.L - self.x0
            before = span - (float(self.mesh.nodes[:, 0].min()) - self.x0)
            self.mesh.moved(self.nodes_at(X))
            self.X = float(X)
            return (span - X) / before
        if X != self.X:
            self.mesh.moved(self.nodes_at(X))
            self.X = float(X)
        return None

    def check_bed_flat(self, bed_tag: int | None, tol: float | None = None) -> None:
        """Raise MeshError if bed-tagged boundary nodes in the moving part are not all at one
        height (moving them in x would move the bed)."""
        if bed_tag is None:
            return
        m = self.mesh
        nodes = np.unique(m.boundary_edges[m.boundary_edge_tags == bed_tag])
        if self.zone is not None:
            nodes = nodes[self.ref[nodes, 0] - self.x0 < self.zone]
        if nodes.size == 0:
            return
        y = self.ref[nodes, 1]
        tol = tol if tol is not None else 1e-9 * max(self.L - self.x0, 1.0)
        if float(y.max() - y.min()) > tol:
            i = int(nodes[np.argmax(np.abs(y - y[np.argmin(self.ref[nodes, 0])]))])
            where = ("the whole flume stretches with the piston"
                     if self.zone is None else f"the zone x < {self.zone:g} m moves with it")
            raise MeshError(f"the bed is not flat where the mesh moves with the piston ({where}): "
                            f"bed node {i} at {self.ref[i].round(6).tolist()}, bed heights "
                            f"{y.min():.4g} to {y.max():.4g} m; set wavemaker.zone_length to "
                            "end before the bed rises")

    def check_range(self, X_min: float, X_max: float) -> None:
        """Raise MeshError if the paddle positions X_min..X_max would fold or crush the mesh."""
        span = self.span
        top = 1.0 if self.profile is None else float(self.profile.max())
        if self.profile is not None:
            X_min, X_max = X_min * top, X_max * top          # the flap's top moves the most
        if X_max >= 0.95 * span:
            what = (f"the moving zone (wavemaker.zone_length = {span:g} m)" if self.zone
                    is not None else f"the far wall (flume length {span:g} m)")
            fix = ("a longer wavemaker.zone_length" if self.zone is not None
                   else "a longer flume (domain.length)")
            raise MeshError(f"the piston reaches X = {X_max:.4g} m, within 5% of the end of "
                            f"{what}: cells would be crushed; use {fix} or a shorter stroke "
                            f"([wavemaker] motion: {STROKE_KEYS})")
        for X in (X_min, X_max):
            nodes = self.nodes_at(X / top)
            p = nodes[self.mesh.triangles]
            a = 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                       - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
            if np.any(a <= 0):
                c = int(np.flatnonzero(a <= 0)[0])
                raise MeshError(f"the paddle at X = {X:.4g} m would turn cell {c} inside out; "
                                f"use a shorter stroke ([wavemaker] motion: {STROKE_KEYS})")
