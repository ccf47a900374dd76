"""The paper's regular mesh: nx × ny rectangles on [0, L] × [0, H], each split into two triangles
(or, ``diagonal = "crossed"``, four about a node at its centre).

``graded_rows`` gives the rows' heights for a structured mesh refined about the still-water
line: rows of height ``size_surface`` within ``surface_band`` of it (the line itself on a row of
nodes), rows of about H / ny elsewhere."""
from __future__ import annotations

import math

import numpy as np

from .triangle_mesh import MeshError, TriangleMesh

BOUNDARY_NAMES = ("bed", "right", "top", "left")


def graded_rows(height: float, ny: int, level: float, size_surface: float,
                band: float) -> np.ndarray:
    """The y of every row of nodes, 0 … ``height``: ceil(band / size_surface) rows of height
    ``size_surface`` on each side of y = ``level`` (so the band is rounded up to whole rows),
    and below and above it rows of equal height, as close to ``height / ny`` as a whole number
    of them allows (at least one). Raises MeshError when the band reaches the bed or the top."""
    n_band = max(1, int(math.ceil(band / size_surface - 1e-9)))
    lo, hi = level - n_band * size_surface, level + n_band * size_surface
    if lo <= 1e-9 * height or hi >= height * (1.0 - 1e-9):
        raise MeshError(f"the surface band of the structured mesh, {n_band} rows of "
                        f"mesh.size_surface = {size_surface:g} m on each side of the still-water "
                        f"line ({lo:g} to {hi:g} m), reaches the bed or the domain's top (0 to "
                        f"{height:g} m); use a smaller mesh.surface_band")
    coarse = height / ny
    n_lo = max(1, int(round(lo / coarse)))
    n_hi = max(1, int(round((height - hi) / coarse)))
    return np.concatenate([np.linspace(0.0, lo, n_lo + 1)[:-1],
                           np.linspace(lo, hi, 2 * n_band + 1)[:-1],
                           np.linspace(hi, height, n_hi + 1)])


def rectangle_mesh(length: float, height: float, nx: int, ny: int,
                   diagonal: str = "right", ys: np.ndarray | None = None) -> TriangleMesh:
    """Tags: ``bed`` (y = 0), ``right`` (x = L), ``top`` (y = H), ``left`` (x = 0). ``ys``: the
    rows of nodes (increasing, 0 … H; ``graded_rows``) instead of ny equal rows."""
    xs = np.linspace(0.0, length, nx + 1)
    if ys is None:
        ys = np.linspace(0.0, height, ny + 1)
    else:
        ys = np.asarray(ys, dtype=float)
        if ys.ndim != 1 or ys.size < 2 or np.any(np.diff(ys) <= 0.0):
            raise MeshError("the rows of a structured mesh must increase from the bed to the top")
        ny = ys.size - 1
    X, Y = np.meshgrid(xs, ys, indexing="xy")          # node id = j * (nx+1) + i
    nodes = np.stack([X.ravel(), Y.ravel()], axis=1)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    i, j = i.ravel(), j.ravel()
    n00 = j * (nx + 1) + i
    n10, n01, n11 = n00 + 1, n00 + nx + 1, n00 + nx + 2
    if diagonal == "crossed":
        # a node at each rectangle's centre and four triangles about it: the mesh is its own
        # mirror image in x (and y), so no direction of travel is favoured
        nc = nodes.shape[0] + j * nx + i
        nodes = np.concatenate([nodes, 0.5 * (nodes[n00] + nodes[n11])])
        tris = np.stack([np.stack([n00, n10, nc], 1), np.stack([n10, n11, nc], 1),
                         np.stack([n11, n01, nc], 1), np.stack([n01, n00, nc], 1)],
                        1).reshape(-1, 3)
    else:
        # "right": diagonal from (i,j) to (i+1,j+1); "left": from (i+1,j) to (i,j+1)
        flip = {"right": np.zeros(i.size, dtype=bool), "left": np.ones(i.size, dtype=bool)
                }.get(diagonal, (i + j) % 2 == 1)
        t1 = np.where(flip[:, None], np.stack([n00, n10, n01], 1),
                      np.stack([n00, n10, n11], 1))
        t2 = np.where(flip[:, None], np.stack([n10, n11, n01], 1),
                      np.stack([n00, n11, n01], 1))
        tris = np.empty((2 * i.size, 3), dtype=np.int64)
        tris[0::2], tris[1::2] = t1, t2
    b = np.arange(nx)
    l = np.arange(ny)
    edges = np.concatenate([
        np.stack([b, b + 1], 1),                                      # bed
        np.stack([l * (nx + 1) + nx, (l + 1) * (nx + 1) + nx], 1),    # right
        np.stack([ny * (nx + 1) + b, ny * (nx + 1) + b + 1], 1),      # top
        np.stack([l * (nx + 1), (l + 1) * (nx + 1)], 1),              # left
    ])
    tags = np.concatenate([np.full(nx, 0), np.full(ny, 1), np.full(nx, 2), np.full(ny, 3)])
    return TriangleMesh(nodes, tris, edges, tags, BOUNDARY_NAMES)
