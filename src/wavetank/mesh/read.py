"""A triangle mesh from a file (gmsh ``.msh`` or anything else meshio reads).

* Triangles only: a file with quadrilaterals (or any other 2-D cell) or with no triangles is
  refused. Line and vertex cells are read for their boundary groups and otherwise ignored.
* Triangles are turned counter-clockwise; nodes that no triangle uses are dropped.
* Boundary edges (edges of exactly one triangle) are tagged from physical line groups named
  ``bed``, ``left``, ``right`` or ``top`` where the file has them (gmsh's ``$PhysicalNames``,
  i.e. meshio's ``field_data`` with ``gmsh:physical`` cell data, or meshio's ``cell_sets``).
  Edges no group covers are classified by geometry: on x = min → ``left``, x = max → ``right``,
  y = min → ``bed``, y = max → ``top``, anything else (a sloping or stepped bed) → ``bed``.

Every failure is a :class:`MeshError` naming the file and what to change.
"""
from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from .structured import BOUNDARY_NAMES
from .triangle_mesh import MeshError, TriangleMesh

_LINE_TYPES = ("line", "line3")
_TWO_D_TYPES = ("triangle", "triangle6", "triangle7", "quad", "quad8", "quad9", "polygon")


def _line_groups(m, path: Path) -> dict[tuple[int, int], str]:
    """(lo, hi) node pair → group name, for line cells in a group named bed/left/right/top."""
    named: dict[str, list[np.ndarray]] = {}        # name → per-block index arrays (or None)
    blocks = m.cells
    # gmsh: $PhysicalNames (field_data: name → [tag, dim]) + the gmsh:physical cell data
    phys = m.cell_data.get("gmsh:physical")
    if phys is not None and m.field_data:
        for name, val in m.field_data.items():
            val = np.asarray(val).ravel()
            if val.size < 2 or int(val[1]) != 1:
                continue                            # not a line group
            named[name] = [np.flatnonzero(np.asarray(p) == int(val[0])) if p is not None
                           else None for p in phys]
    # meshio's own cell sets (gmsh 4.1 and other formats)
    for name, sets in (m.cell_sets or {}).items():
        if name.startswith("gmsh:") or name in named:
            continue
        named[name] = list(sets)
    groups: dict[tuple[int, int], str] = {}
    for name, sets in named.items():
        for block, idx in zip(blocks, sets):
            if idx is None or block.type not in _LINE_TYPES or len(idx) == 0:
                continue
            if name not in BOUNDARY_NAMES:
                raise MeshError(f"mesh file '{path}': physical line group '{name}' is not a "
                                f"boundary wavetank knows; name line groups "
                                f"{', '.join(BOUNDARY_NAMES)} (or leave them out to classify "
                                "the boundary by geometry)")
            data = np.asarray(block.data)[np.asarray(idx, dtype=np.int64)][:, :2]
            for a, b in data.tolist():
                groups[(min(a, b), max(a, b))] = name
    return groups


def read_mesh(path: str | Path) -> TriangleMesh:
    """Read a triangle mesh file; boundary names ``('bed', 'right', 'top', 'left')``."""
    import meshio

    path = Path(path)
    if not path.is_file():
        raise MeshError(f"mesh file '{path}' does not exist; check mesh.file (a relative path "
                        "is read from the case file's folder, else the working directory)")
    # meshio prints what each reader it tried said and then calls sys.exit(1) when none could
    # read the file: keep its chatter and turn the exit into a MeshError
    said = io.StringIO()
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            m = meshio.read(path)
    except (Exception, SystemExit) as err:       # ReadError, ValueError, ..., SystemExit
        detail = "" if isinstance(err, SystemExit) else str(err)
        detail = " ".join((detail or said.getvalue()).split())[:300] or type(err).__name__
        raise MeshError(f"mesh file '{path}' cannot be read as a mesh ({detail}); write it "
                        "as gmsh .msh (e.g. gmsh -2 -format msh22) or another format meshio "
                        "reads") from None
    kinds = sorted({b.type for b in m.cells})
    other = sorted({b.type for b in m.cells if b.type in _TWO_D_TYPES and b.type != "triangle"}
                   | {b.type for b in m.cells if b.type.startswith(("tetra", "hexahedron",
                                                                    "wedge", "pyramid"))})
    if other:
        raise MeshError(f"mesh file '{path}' has {', '.join(other)} cells: wavetank needs "
                        "linear triangles only; mesh with triangles (gmsh: no Recombine, "
                        "Mesh.ElementOrder = 1)")
    tris = [np.asarray(b.data) for b in m.cells if b.type == "triangle"]
    if not tris or sum(len(t) for t in tris) == 0:
        raise MeshError(f"mesh file '{path}' has no triangles (cells: "
                        f"{', '.join(kinds) or 'none'}); mesh the surface with triangles "
                        "(gmsh -2)")
    tri = np.concatenate(tris).astype(np.int64)
    pts = np.asarray(m.points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise MeshError(f"mesh file '{path}': points have shape {pts.shape}, expected (n, 2) "
                        "or (n, 3)")
    if pts.shape[1] > 2:
        z = pts[:, 2:]
        extent = max(float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1])), 1e-300)
        if float(np.abs(z).max()) > 1e-9 * extent:
            raise MeshError(f"mesh file '{path}' is not flat (z up to {float(np.abs(z).max()):g}); "
                            "wavetank needs a 2-D mesh in the x-y plane (z = 0)")
    if tri.min() < 0 or tri.max() >= pts.shape[0]:
        raise MeshError(f"mesh file '{path}': a triangle refers to a node that does not exist")
    groups = _line_groups(m, path)

    # drop unused nodes (gmsh keeps geometry points), renumber
    used = np.unique(tri)
    new_id = np.full(pts.shape[0], -1, dtype=np.int64)
    new_id[used] = np.arange(used.size)
    nodes = np.ascontiguousarray(pts[used, :2])
    tri = new_id[tri]
    groups = {(int(min(new_id[a], new_id[b])), int(max(new_id[a], new_id[b]))): n
              for (a, b), n in groups.items() if new_id[a] >= 0 and new_id[b] >= 0}

    # counter-clockwise
    p = nodes[tri]
    area2 = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
             - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    flat = np.flatnonzero(area2 == 0.0)
    if flat.size:
        c = int(flat[0])
        raise MeshError(f"mesh file '{path}' has {flat.size} degenerate (zero-area) "
                        f"triangle(s); first: triangle {c} at {nodes[tri[c]].tolist()}; "
                        "remesh it")
    cw = area2 < 0.0
    tri[cw] = tri[cw][:, [0, 2, 1]]

    # boundary edges: edges of exactly one triangle, kept in the triangle's (CCW) direction
    e = np.concatenate([tri[:, [1, 2]], tri[:, [2, 0]], tri[:, [0, 1]]])
    lo, hi = e.min(axis=1), e.max(axis=1)
    key = lo * nodes.shape[0] + hi
    uniq, inv, counts = np.unique(key, return_inverse=True, return_counts=True)
    if np.any(counts > 2):
        raise MeshError(f"mesh file '{path}' is not a manifold: an edge is shared by more than "
                        "two triangles (overlapping or duplicated cells); remesh it")
    once = counts[inv] == 1
    bedges = e[once]
    order = np.argsort(key[once], kind="stable")
    bedges = bedges[order]

    x, y = nodes[:, 0], nodes[:, 1]
    xmin, xmax, ymin, ymax = x.min(), x.max(), y.min(), y.max()
    tol = 1e-9 * max(xmax - xmin, ymax - ymin)
    a, b = bedges[:, 0], bedges[:, 1]

    def on(coord, value):
        return (np.abs(coord[a] - value) <= tol) & (np.abs(coord[b] - value) <= tol)

    tags = np.full(bedges.shape[0], BOUNDARY_NAMES.index("bed"), dtype=np.int64)
    for name, mask in (("top", on(y, ymax)), ("bed", on(y, ymin)), ("right", on(x, xmax)),
                       ("left", on(x, xmin))):
        tags[mask] = BOUNDARY_NAMES.index(name)
    if groups:
        for k, (ea, eb) in enumerate(bedges.tolist()):
            name = groups.get((min(ea, eb), max(ea, eb)))
            if name is not None:
                tags[k] = BOUNDARY_NAMES.index(name)
    try:
        return TriangleMesh(nodes, tri, bedges, tags, BOUNDARY_NAMES)
    except MeshError as err:
        raise MeshError(f"mesh file '{path}': {err}") from None
