"""Read a run's output folder back into Python: ``wavetank.open_run(path)``.

    import wavetank
    run = wavetank.open_run("runs/default_standing_wave")
    run.summary["energy_loss_after_4_periods"]
    run.gauges.plot()                     # η (m) at each gauge, indexed by t (s)
    mesh = run.fields(5.0)                # meshio.Mesh of the snapshot nearest t = 5 s

Works on a finished, stopped or failed run: the CSVs are flushed at every output interval, so
whatever rows a run wrote are read. Nothing is loaded until it is asked for.
"""
from __future__ import annotations

import io
import json
import os
import xml.etree.ElementTree as ET
from functools import cached_property
from pathlib import Path

import numpy as np

from .output.timeseries import read_csv_header

__all__ = ["Run", "open_run"]


def _read_series_frame(path: Path):
    """A time-series CSV as a DataFrame indexed by ``t``; a partial last line is dropped."""
    import pandas as pd

    with open(path, encoding="utf-8") as f:
        text = f.read()
    if text and not text.endswith("\n"):          # a killed run's half-written row
        text = text[: text.rfind("\n") + 1]
    df = pd.read_csv(io.StringIO(text), comment="#")
    return df.set_index(df.columns[0])


def _read_pvd(path: Path) -> list[tuple[float, Path]]:
    """``(time, vtu path)`` entries of a ``.pvd`` collection, in file order."""
    root = ET.parse(path).getroot()
    return [(float(ds.get("timestep")), path.parent / ds.get("file"))
            for ds in root.iter("DataSet")]


class Run:
    """One run's output folder. Attributes are read lazily from the files.

    ``summary`` (dict, ``summary.json``), ``case`` (the resolved :class:`wavetank.Case` from
    ``case.toml``), ``gauges``, ``energy`` and ``probes`` (pandas DataFrames indexed by time
    ``t`` in s), ``gauge_x`` (the gauges' positions, m), ``field_times`` and
    ``particle_times`` (the snapshot times), ``fields(t)`` and ``particles(t)`` (meshio
    meshes of the snapshot nearest ``t``).
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        if not self.path.is_dir():
            raise FileNotFoundError(f"{self.path}: not a folder; open_run needs a run's output "
                                    "folder (the --out of wavetank run)")
        if not (self.path / "case.toml").is_file():
            raise FileNotFoundError(f"{self.path / 'case.toml'} not found: {self.path} is not "
                                    "a wavetank run's output folder")

    def __repr__(self) -> str:
        return f"Run({str(self.path)!r})"

    def _need(self, name: str) -> Path:
        p = self.path / name
        if not p.is_file():
            raise FileNotFoundError(f"{p} not found (this run did not write it)")
        return p

    @cached_property
    def summary(self) -> dict:
        """``summary.json`` as a dict (written at the end of a run, also a failed one)."""
        return json.loads(self._need("summary.json").read_text(encoding="utf-8"))

    @cached_property
    def case(self):
        """The resolved case the run used (every default filled in)."""
        from .case import load_case
        return load_case(self._need("case.toml"))

    @cached_property
    def gauges(self):
        """η (m above still water) at each gauge: one column ``eta_x<x>`` per gauge, index t."""
        return _read_series_frame(self._need("gauges.csv"))

    @cached_property
    def gauge_x(self) -> list[float]:
        """The gauges' x positions (m), in the order of the ``gauges`` columns."""
        return [float(v) for v in read_csv_header(self._need("gauges.csv"))["gauge_x_m"].split()]

    @cached_property
    def energy(self):
        """``energy.csv``: energies, volumes, particle counts, Courant number and Δt, index t."""
        return _read_series_frame(self._need("energy.csv"))

    @cached_property
    def probes(self):
        """``probes.csv`` (pressure/velocity at points, wall force, run-up), index t; None when
        the case had no ``[probes]``."""
        p = self.path / "probes.csv"
        return _read_series_frame(p) if p.is_file() else None

    def _series(self, name: str) -> list[tuple[float, Path]]:
        return _read_pvd(self._need(f"{name}.pvd"))

    @property
    def field_times(self) -> np.ndarray:
        """Times (s) of the mesh snapshots in ``fields.pvd``."""
        return np.array([t for t, _ in self._series("fields")])

    @property
    def particle_times(self) -> np.ndarray:
        """Times (s) of the particle snapshots in ``particles.pvd``."""
        return np.array([t for t, _ in self._series("particles")])

    def _nearest(self, name: str, t: float):
        import meshio

        entries = self._series(name)
        if not entries:
            raise ValueError(f"{self.path / (name + '.pvd')} lists no snapshots")
        times = np.array([e[0] for e in entries])
        i = int(np.argmin(np.abs(times - float(t))))
        mesh = meshio.read(entries[i][1])
        mesh.field_data.setdefault("TimeValue", np.array([times[i]]))
        return mesh

    def fields(self, t: float):
        """The mesh snapshot nearest ``t`` as a ``meshio.Mesh``: point data ``pressure`` (Pa),
        cell data ``velocity`` (m/s, 3 components, z = 0) and ``density`` (kg/m³); its time is
        ``mesh.field_data["TimeValue"][0]``."""
        return self._nearest("fields", t)

    def particles(self, t: float):
        """The particle snapshot nearest ``t`` as a ``meshio.Mesh`` of vertex cells: point
        data ``velocity`` and ``phase`` (0 water, 1 air)."""
        return self._nearest("particles", t)


def open_run(path: str | os.PathLike) -> Run:
    """Open a run's output folder (see :class:`Run`)."""
    return Run(path)
