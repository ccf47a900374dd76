"""Output: atomic files, CSV time series, ParaView (.vtu/.pvd) snapshots and PNG plots."""
from .files import atomic_write_bytes, atomic_write_json, atomic_write_text
from .plots import plot_energy, plot_gauges
from .timeseries import CsvSeries, read_csv_header, read_csv_series
from .vtk import PvdSeries, write_mesh_snapshot, write_particle_snapshot

__all__ = [
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_write_json",
    "CsvSeries",
    "read_csv_series",
    "read_csv_header",
    "PvdSeries",
    "write_mesh_snapshot",
    "write_particle_snapshot",
    "plot_gauges",
    "plot_energy",
]
