"""What an analysis reads: a run's time series and profiles, in memory at the end of a run
or read back from its output folder (``RunRecord.from_files``)."""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..case import Case, load_case
from ..output.timeseries import read_csv_header, read_csv_series


@dataclass
class RunRecord:
    """``t``: sample times; ``energy``: (kinetic, potential, water area) per sample, the
    energies normalised as in energy.csv; ``eta``: η per sample and gauge; ``profiles``:
    {t: (x, η)}; ``breaking``: the breaking detector's rows (cases with a bed; None when read
    from files); ``paddle_t0``: the solitary paddle's start time (None without one);
    ``status``: how the run ended ("completed", "failed", ...; from files, summary.json's, None
    without one)."""
    case: Case
    t: np.ndarray
    energy: np.ndarray
    eta: np.ndarray
    gauge_x: np.ndarray
    still_depth: float
    surface_volume: np.ndarray | None = None
    profiles: dict = field(default_factory=dict)
    breaking: np.ndarray | None = None
    paddle_t0: float | None = None
    out: Path | None = None
    status: str | None = None

    def gauge(self, x: float) -> np.ndarray:
        """η(t) at the gauge at x (which must be one of the run's)."""
        j = next(j for j, xg in enumerate(self.gauge_x) if abs(xg - x) < 1e-9)
        return self.eta[:, j]

    @classmethod
    def from_files(cls, run_dir: str | Path) -> "RunRecord":
        """A run's record from its output folder: case.toml (through the loader), gauges.csv,
        and energy.csv and profile_t*.csv where they exist."""
        d = Path(run_dir)
        case = load_case(d / "case.toml")
        cols, g = read_csv_series(d / "gauges.csv")
        xs = np.array([float(x) for x in read_csv_header(d / "gauges.csv")["gauge_x_m"].split()])
        if len(xs) != len(cols) - 1:
            raise ValueError(f"{d / 'gauges.csv'}: {len(xs)} gauge positions in the header "
                             f"for {len(cols) - 1} columns")
        t, eta = g[:, 0], g[:, 1:]
        energy = np.full((len(t), 3), np.nan)
        sv = None
        L = case.domain.length
        bed = case.bed.profile() if case.bed is not None else None
        still = case.initial.depth
        if (d / "energy.csv").is_file():
            ecols, e = read_csv_series(d / "energy.csv")
            energy = e[:, [ecols.index("kinetic"), ecols.index("potential"),
                           ecols.index("water_volume_m2")]]
            sv = e[:, ecols.index("surface_volume_m2")]
            vol0 = float(energy[0, 2])
            still = vol0 / L if bed is None else bed.still_level(vol0, 0.0, L)
        profiles = {}
        for p in d.glob("profile_t*.csv"):
            m = re.fullmatch(r"profile_t(.+)\.csv", p.name)
            _, xy = read_csv_series(p)
            profiles[round(float(m.group(1)), 9)] = (xy[:, 0], xy[:, 1])
        t0 = None
        if case.wavemaker is not None and case.wavemaker.motion == "solitary":
            from ..waves.paddle_law import motion_from_case

            t0 = motion_from_case(case).t0
        status = None
        try:
            status = json.loads((d / "summary.json").read_text(encoding="utf-8")).get("status")
        except (OSError, ValueError, AttributeError):
            pass
        return cls(case, t, energy, eta, xs, still, sv, profiles, None, t0, d, status)
