"""The run-up gauge on a beach, and beaches that rise above the still water."""
from __future__ import annotations

import numpy as np
import pytest

from wavetank import load_case
from wavetank.case import CaseError
from wavetank.diagnostics.runup import RunupGauge
from wavetank.mesh.bed import BedProfile
from wavetank.particles import Particles
from wavetank.particles.state import AIR, WATER

BEACH = BedProfile(np.array([0.0, 8.0, 10.5]), np.array([0.0, 0.0, 0.5]))   # 1:5 from x = 8


def _water_up_to(x_edge: float, level: float, dx: float = 0.004, extra=()):
    """Water particles filling the still water and a thin tongue on the bed up to x_edge,
    air above; ``extra`` adds lone water particles."""
    xs = np.arange(0.5 * dx, 10.5, dx)
    level = min(level, float(BEACH(np.array([x_edge]))[0]))    # run-down: the sea is lower
    pts, ph = [], []
    for x in xs:
        zb = float(BEACH(np.array([x]))[0])
        top = max(level, zb + 1.5 * dx) if x <= x_edge else level
        for y in np.arange(zb + 0.5 * dx, 0.7, dx):
            pts.append((x, y))
            ph.append(WATER if y < top else AIR)
    for p in extra:
        pts.append(p)
        ph.append(WATER)
    pos = np.array(pts)
    n = len(pos)
    return Particles(pos, np.zeros((n, 2)), np.where(np.array(ph) == WATER, 1000.0, 1.0),
                     np.array(ph, dtype=np.int8), np.zeros(n, dtype=np.int64), area=dx * dx)


@pytest.mark.parametrize("x_edge", [9.3, 9.5, 9.9, 10.2])
def test_runup_gauge_reads_the_waters_edge_on_the_bed(x_edge):
    g = RunupGauge(BEACH, 0.3, layer=0.008, bin_width=0.008)
    # a drop stranded high on the beach and a splash in the air do not count
    p = _water_up_to(x_edge, 0.3, extra=[(10.4, 0.481), (x_edge + 0.05, 0.6)])
    xs, R = g.sample(p)
    assert xs == pytest.approx(x_edge, abs=0.008)
    assert R == pytest.approx(0.2 * (x_edge - 8.0) - 0.3, abs=0.2 * 0.008 + 1e-12)


def test_runup_needs_a_beach_and_a_dry_beach_is_accepted():
    with pytest.raises(CaseError, match="probes.runup"):
        load_case("cases/solitary_flat_h020.toml", ["probes.runup=true"])
    case = load_case("cases/runup_beach.toml")
    assert case.probes.runup and max(z for _, z in case.bed.points) > case.initial.depth
    with pytest.raises(CaseError, match="bed at the paddle"):
        load_case("cases/runup_beach.toml", ["bed.points=[[0, 0.35], [10.5, 0.5]]"])
    with pytest.raises(ValueError, match="beach"):
        RunupGauge(BedProfile(np.array([0.0, 5.0]), np.array([0.0, 0.1])), 0.3, 0.01, 0.01)


def test_reduced_solitary_runup_follows_synolakis(tmp_path):
    """H/d = 0.1 on a 1:5 beach (non-breaking below 0.137), a short flume (3.5 m of flat bed)
    and a coarse mesh (0.04 m cells at the surface, 0.75 per wave height; 0.01 m particles).
    Synolakis (1987): R/d = 2.831 √(cot β)(H/d)^(5/4) with H measured at the toe = 0.387.
    The case shifts tangentially at the surface. Measured: R/d = 0.377 at t = 6.77 s, 0.975 of
    the law from the still line; the tank at rest already reads R = +0.018 m (the still
    shoreline creeps up the dry slope, see cases/runup_beach.toml), and above that reading (a
    lab gauge is zeroed so) 0.82 of the law. (With the free shift: 1.24 and 1.05.) Tolerance
    25%: the resolution (0.75 cells per wave height), and the law's own scatter against
    experiments (±10%)."""
    from wavetank import Simulation
    from wavetank.diagnostics.runup import runup_metrics

    case = load_case("cases/runup_beach.toml", [
        "domain.length=6.0", "bed.points=[[0, 0], [3.5, 0], [6.0, 0.5]]",
        "wavemaker.zone_length=3.5", "mesh.size=0.08", "mesh.size_surface=0.04",
        "particles.spacing=0.01", "time.end=7.5", "gauges.x=[1.5, 3.0]",
        "output.profile_times=[]", "output.fields_interval=0", "output.particles_interval=0",
        "output.plots=false", "output.progress=false", "checkpoint.interval=0"])
    s = Simulation(case, tmp_path / "r").run()
    assert s["status"] == "completed"
    m, (t, R, xs) = runup_metrics(tmp_path / "r", case)
    assert m["runup_over_synolakis_toe"] == pytest.approx(1.0, abs=0.25)
    assert m["runup_above_rest_over_synolakis_toe"] == pytest.approx(1.0, abs=0.25)
    assert m["runup_max"] > 3 * abs(m["runup_at_rest"])
    assert R.min() < 0.0 < R.max()             # run-up, then run-down below the still line
    # the summary's maximum (the Runup analysis: the 3-sample running median of the same
    # record) drops single-sample flickers only, so on this non-breaking swash it stays near
    # the raw maximum
    assert s["runup_max_raw"] == pytest.approx(float(np.nanmax(R)))
    assert 0.9 * s["runup_max_raw"] <= s["runup_max"] <= s["runup_max_raw"]
