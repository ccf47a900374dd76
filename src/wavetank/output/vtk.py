"""ParaView output: numbered ``.vtu`` files via meshio plus a ``.pvd`` collection listing their times.

Each ``.vtu`` also carries its time as field data ``TimeValue`` (what ParaView reads from a
single file), and the mesh and particle series share one time axis from t = 0.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from .files import atomic_write_text, named, public_mode


def _pad3(a: np.ndarray, what: str) -> np.ndarray:
    """Pad an (n, 2) array to (n, 3) with zeros; leave other shapes alone."""
    a = np.asarray(a)
    if a.ndim == 2 and a.shape[1] == 2:
        return np.concatenate([a, np.zeros((a.shape[0], 1), dtype=a.dtype)], axis=1)
    if a.ndim == 2 and a.shape[1] not in (1, 3):
        raise ValueError(f"{what} has shape {a.shape}; expected (n,), (n, 2) or (n, 3)")
    return a


def pvd_text(entries: list[tuple[float, str]]) -> str:
    """Return the VTK Collection XML for ``(time, relative file name)`` entries."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    for t, fname in entries:
        lines.append(f'    <DataSet timestep="{float(t)!r}" group="" part="0" file={quoteattr(fname)}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    return "\n".join(lines)


def _add_time_value(path: str | os.PathLike, t: float) -> None:
    """Add ``<FieldData>`` with the snapshot's ``TimeValue`` to a ``.vtu`` written by meshio
    (whose writer leaves field data out), so ParaView shows the time of a file opened alone."""
    text = Path(path).read_text(encoding="utf-8")
    tag = "<UnstructuredGrid>"
    if tag not in text:
        raise ValueError(f"{path}: no {tag} element to add the TimeValue to")
    block = (f'{tag}\n<FieldData>\n<DataArray type="Float64" Name="TimeValue" '
             f'NumberOfTuples="1" format="ascii">{float(t)!r}</DataArray>\n</FieldData>')
    Path(path).write_text(text.replace(tag, block, 1), encoding="utf-8")


class PvdSeries:
    """A time series of ``folder/name_{k:05d}.vtu`` files indexed by ``folder/name.pvd``."""

    def __init__(self, folder: str | os.PathLike, name: str):
        """Create ``folder`` if needed; nothing is written until the first :meth:`write`."""
        if not name or os.sep in name or "/" in name:
            raise ValueError(f"PvdSeries name {name!r} must be a plain file stem")
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.name = name
        self.entries: list[tuple[float, str]] = []

    def resume(self, entries: list[tuple[float, str]], until: float) -> None:
        """Continue a series after a restart: keep the snapshots up to time ``until``."""
        self.entries = [(float(t), str(f)) for t, f in entries if float(t) <= until]
        atomic_write_text(self.pvd_path, pvd_text(self.entries))

    @property
    def pvd_path(self) -> Path:
        """Path of the ``.pvd`` collection file."""
        return self.folder / f"{self.name}.pvd"

    def write(self, t: float, points, cells, point_data: dict | None = None,
              cell_data: dict | None = None) -> Path:
        """Write one snapshot at time ``t`` and rewrite the ``.pvd``; return the ``.vtu`` path.

        ``points`` is (n, 2) or (n, 3); ``cells`` a list of ``(celltype, connectivity)``;
        ``point_data``/``cell_data`` map names to arrays (cell data: one array for a single cell
        block, or a list of arrays, one per block). 2-vectors are padded to 3 components.
        """
        t = float(t)
        if not np.isfinite(t):
            raise ValueError(f"PvdSeries.write: time {t} is not finite")
        if self.entries and t < self.entries[-1][0]:
            raise ValueError(f"PvdSeries.write: time {t} is before the previous snapshot "
                             f"({self.entries[-1][0]})")
        pts = np.asarray(points)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3):
            raise ValueError(f"PvdSeries.write: points have shape {pts.shape}; expected (n, 2) or (n, 3)")
        pts = _pad3(pts, "points")
        blocks = [(str(ct), np.asarray(conn)) for ct, conn in cells]
        pdata = {}
        for key, arr in (point_data or {}).items():
            arr = _pad3(arr, f"point_data[{key!r}]")
            if arr.shape[0] != pts.shape[0]:
                raise ValueError(f"point_data[{key!r}] has {arr.shape[0]} rows for {pts.shape[0]} points")
            pdata[key] = arr
        cdata = {}
        for key, arr in (cell_data or {}).items():
            per_block = list(arr) if isinstance(arr, (list, tuple)) else [arr]
            if len(per_block) != len(blocks):
                raise ValueError(f"cell_data[{key!r}] gives {len(per_block)} arrays for {len(blocks)} cell blocks")
            per_block = [_pad3(a, f"cell_data[{key!r}]") for a in per_block]
            for a, (ct, conn) in zip(per_block, blocks):
                if a.shape[0] != conn.shape[0]:
                    raise ValueError(f"cell_data[{key!r}] has {a.shape[0]} rows for {conn.shape[0]} {ct} cells")
            cdata[key] = per_block
        fname = f"{self.name}_{len(self.entries):05d}.vtu"
        target = self.folder / fname
        mesh = meshio.Mesh(pts, blocks, point_data=pdata, cell_data=cdata)
        with named(target):
            fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=f".{fname}.", suffix=".tmp")
            os.close(fd)
        try:
            with named(target):
                meshio.write(tmp, mesh, file_format="vtu", binary=True)
                _add_time_value(tmp, t)
                public_mode(tmp)
                os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        self.entries.append((t, fname))
        atomic_write_text(self.pvd_path, pvd_text(self.entries))
        return target


def write_mesh_snapshot(series: PvdSeries, t: float, mesh_nodes, triangles, pressure,
                        cell_velocity, cell_density) -> Path:
    """Write the mesh with nodal ``pressure`` and per-cell ``velocity`` and ``density``.

    ``pressure`` None (the initial state, before any pressure has been solved) is written as
    NaN, so the snapshot at t = 0 still shows the density and velocity."""
    nodes = np.asarray(mesh_nodes, dtype=float)
    p = np.full(nodes.shape[0], np.nan) if pressure is None else np.asarray(pressure, dtype=float)
    return series.write(
        t, nodes, [("triangle", np.asarray(triangles))],
        point_data={"pressure": p},
        cell_data={"velocity": np.asarray(cell_velocity, dtype=float),
                   "density": np.asarray(cell_density, dtype=float)})


def write_particle_snapshot(series: PvdSeries, t: float, pos, vel, phase, stride: int = 1) -> Path:
    """Write every ``stride``-th particle as a vertex cell with ``velocity`` and ``phase``.

    Positions and velocities are stored as float32; an integer phase as int32, else float32.
    """
    if int(stride) < 1:
        raise ValueError(f"write_particle_snapshot: stride must be >= 1, got {stride}")
    sl = slice(None, None, int(stride))
    p = np.asarray(pos)[sl].astype(np.float32)
    v = np.asarray(vel)[sl].astype(np.float32)
    ph = np.asarray(phase)[sl]
    ph = ph.astype(np.int32) if np.issubdtype(ph.dtype, np.integer) or ph.dtype == bool else ph.astype(np.float32)
    n = p.shape[0]
    return series.write(t, p, [("vertex", np.arange(n, dtype=np.int64)[:, None])],
                        point_data={"velocity": v, "phase": ph})
