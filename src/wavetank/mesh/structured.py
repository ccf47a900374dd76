"""The paper's regular mesh: nx × ny rectangles on [0, L] × [0, H], each split into two triangles."""
from __future__ import annotations

import numpy as np

from .triangle_mesh import TriangleMesh

BOUNDARY_NAMES = ("bed", "right", "top", "left")


def rectangle_mesh(length: float, height: float, nx: int, ny: int,
                   diagonal: str = "right") -> TriangleMesh:
    """Tags: ``bed`` (y = 0), ``right`` (x = L), ``top`` (y = H), ``left`` (x = 0)."""
    xs = np.linspace(0.0, length, nx + 1)
    ys = np.linspace(0.0, height, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="xy")          # node id = j * (nx+1) + i
    nodes = np.stack([X.ravel(), Y.ravel()], axis=1)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    i, j = i.ravel(), j.ravel()
    n00 = j * (nx + 1) + i
    n10, n01, n11 = n00 + 1, n00 + nx + 1, n00 + nx + 2
    if diagonal == "right":
        flip = np.zeros(i.size, dtype=bool)
    elif diagonal == "left":
        flip = np.ones(i.size, dtype=bool)
    else:
        flip = (i + j) % 2 == 1
    # "right": diagonal from (i,j) to (i+1,j+1); "left": from (i+1,j) to (i,j+1)
    t1 = np.where(flip[:, None], np.stack([n00, n10, n01], 1), np.stack([n00, n10, n11], 1))
    t2 = np.where(flip[:, None], np.stack([n10, n11, n01], 1), np.stack([n00, n11, n01], 1))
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
