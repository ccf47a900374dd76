"""Physical invariants and a reduced standing wave, checked against theory.

Tolerances are from the measured behaviour of the scheme (numbers in each test's comment), with
margin, and are tight enough that a broken step (sign error, wrong projection, lost particles)
fails them.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from wavetank import Simulation, build_model
from wavetank.case import case_from_dict, load_case
from wavetank.diagnostics.analysis import standing_wave_period
from wavetank.output.timeseries import read_csv_series
from wavetank.particles import WATER

G = 9.81


# the paper's scheme (P0 cell means, Eq. 12 as printed, no shifting)
PAPER_SCHEME = {"transfer": {"scheme": "pic_flip"}, "particles": {"shift_time": 0.0},
                "solver": {"projection_weighting": "volume"}}


def rest_tank(depth: float, project: bool, scheme: dict | None = None):
    scheme = PAPER_SCHEME if scheme is None else scheme
    return build_model(case_from_dict({
        "domain": {"length": 2.0, "height": 2.0},
        "mesh": {"nx": 10, "ny": 10, "diagonal": "right"},
        "initial": {"depth": depth, "surface": "flat"},
        "particles": {"spacing": 0.02, **scheme.get("particles", {})},
        "transfer": scheme.get("transfer", {}),
        "solver": {"project_gradient": project, **scheme.get("solver", {})},
        "time": {"dt": 0.005, "end": 1.0},
    }))


@pytest.mark.parametrize("project", [True, False])
def test_tank_at_rest_with_interface_on_cell_edges_stays_exactly_at_rest(project):
    # Interface at y = 1.0 = a mesh line: every cell is pure water or pure air, the P0 density
    # is constant along rows, and p = hydrostatic P1 balances ρg exactly. Measured: 1e-15 m/s.
    m = rest_tank(1.0, project)
    for _ in range(50):
        m.step(0.005)
    assert np.abs(m.particles.vel).max() < 1e-10
    assert np.abs(m.last.cell_u).max() < 1e-10


def test_tank_at_rest_with_the_default_adjoint_transfer_has_bounded_spurious_currents():
    """A known limit of the adjoint transfers (the default): their cell density Gᵀm / Gᵀ1
    reaches into the neighbouring cells through the vertex weights, so even with the interface
    on a mesh line the two triangles of a rectangle get different densities, which no P1
    pressure balances. The tank at rest then stirs. Measured after 20 steps (0.1 s), maxima
    over the particles: water 0.084, air 0.215 m/s (the paper's scheme: 1e-15, as above; its
    P0 cell-mean density made xpic blow up on the standing wave). This pins the size, so a
    change that makes it worse shows."""
    m = rest_tank(1.0, True, scheme={})
    water = m.particles.phase == WATER
    for _ in range(20):
        m.step(0.005)
    speed = np.linalg.norm(m.particles.vel, axis=1)
    assert 0.0 < speed[water].max() < 0.12
    assert speed[~water].max() < 0.3


def test_tank_at_rest_interface_cutting_cells_eq12_suppresses_spurious_velocity():
    # Interface at y = 1.09 cuts the row [1.0, 1.2]: the two triangles of each rectangle hold
    # different water fractions, which no P1 pressure can balance (Section 3.5.2). After one
    # step the spurious velocity is u ≈ Δt (g − r). Measured (max over water particles):
    # 0.145 Δt g with Eq. 12, 0.59 Δt g without; after 20 steps 0.07 vs 0.47 m/s.
    dt = 0.005
    first, later = {}, {}
    for project in (True, False):
        m = rest_tank(1.09, project)
        water = m.particles.phase == WATER
        m.step(dt)
        first[project] = np.linalg.norm(m.particles.vel[water], axis=1).max() / (dt * G)
        for _ in range(19):
            m.step(dt)
        later[project] = np.linalg.norm(m.particles.vel[m.particles.phase == WATER], axis=1).max()
    assert first[True] < 0.25
    assert first[False] > 0.4
    assert first[True] < 0.5 * first[False]
    assert later[True] < 0.5 * later[False]
    assert later[True] < 0.15


def reduced_standing_wave(weighting: str, end: float):
    """The built-in case with the paper's transfer (``pic_flip``) and the given P0 fit."""
    case = load_case(None, ["transfer.scheme=pic_flip", "particles.shift_time=0",
                            "solver.projection_weighting=volume",
                            f"transfer.weighting={weighting}", f"time.end={end}",
                            "output.fields_interval=1000", "output.particles_interval=1000",
                            "output.plots=false", "output.progress=false"])
    return case


@pytest.mark.parametrize("weighting", ["mass", "unweighted"])
def test_reduced_standing_wave_period_energy_volume(tmp_path, weighting):
    # The built-in default: Table 1 at half the mesh resolution and 2.5x the particle spacing
    # (40 x 20, 80 000 particles, Δt = 0.005 s), run for two linear periods.
    T = standing_wave_period(2 * math.pi / 20.0, 5.0)
    case = reduced_standing_wave(weighting, end=round(2.05 * T, 3))
    s = Simulation(case, tmp_path / weighting).run()
    assert s["status"] == "completed"
    assert s["particles_water"] == s["particles_water_initial"]  # closed basin: none lost
    assert abs(s["volume_drift"]) < 1e-12                       # particle count × area
    cols, data = read_csv_series(tmp_path / weighting / "energy.csv")
    e = dict(zip(cols, data.T))
    total = e["total"]
    print(weighting, {k: s[k] for k in ("period_measured", "period_theory")},
          "E(2T) =", total[int(np.argmin(np.abs(e["t"] - 2 * T)))])
    assert total[0] == pytest.approx(1.0)
    i2 = int(np.argmin(np.abs(e["t"] - 2 * T)))
    if weighting == "mass":
        # Measured: period +0.8% with the water-fraction gauge (+3.0% with the count gauge,
        # coarse mesh), energy +2.9% after two periods.
        assert abs(s["period_measured"] / T - 1) < 0.05
        assert abs(total[i2] - 1.0) < 0.08
    else:
        # Eq. 5 as printed: strongly dissipative at the interface. Measured: 70% loss at 2T,
        # period +3.4%.
        # It must dissipate (not gain) and still oscillate at about the right period.
        assert abs(s["period_measured"] / T - 1) < 0.08
        assert 0.2 < total[i2] < 0.8
        assert np.all(np.diff(total[::20]) < 0.02)


def test_volume_correction_stops_the_water_crowding(tmp_path):
    """solver.volume_correction_time: the area under the water's free surface (which the particle
    count cannot see) shrinks as particles crowd; the correction holds it. Measured (reduced
    Table 1, Eq. 5 fit, 2 periods): −0.78% without, −0.06% with τ = 1 s."""
    drift = {}
    for tau in (0.0, 1.0):
        case = load_case("cases/standing_wave.toml", [
            "mesh.nx=40", "mesh.ny=20", "particles.spacing=0.05", "time.dt=0.005",
            "time.end=7.5", "output.fields_interval=0", "output.particles_interval=0",
            "output.plots=false", "output.progress=false", f"solver.volume_correction_time={tau}"])
        s = Simulation(case, tmp_path / f"tau{tau}").run()
        assert s["particles_water"] == s["particles_water_initial"]
        drift[tau] = s["surface_volume_drift"]
    assert drift[0.0] < -0.004                   # the crowding is real ...
    assert abs(drift[1.0]) < 0.25 * abs(drift[0.0])   # ... and the correction removes most of it


@pytest.mark.parametrize("scheme, extra", [
    ("pic_flip_adjoint", ["solver.projection_weighting=volume"]),
    ("xpic_adjoint", ["solver.projection_weighting=mass"]),
])
def test_reduced_standing_wave_adjoint_transfers_never_gain_energy(tmp_path, scheme, extra):
    """The adjoint transfers (with particle shifting, τ = 0.1 s) on the reduced Table 1 for two
    periods. Their particle → mesh step is the transpose of the interpolant, so the transfers
    alone cannot create energy: the water's energy must not rise above its start (1% for the
    sampling of a sloshing tank) and must keep most of it. Measured: E(2T) = 0.907 and 0.937,
    largest E 1.002 and 1.000, period +2.0% and +2.4% (coarse mesh)."""
    T = standing_wave_period(2 * math.pi / 20.0, 5.0)
    case = load_case(None, [f"transfer.scheme={scheme}", "particles.shift_time=0.1",
                            f"time.end={round(2.05 * T, 3)}", "output.fields_interval=1000",
                            "output.particles_interval=1000", "output.plots=false",
                            "output.progress=false", *extra])
    s = Simulation(case, tmp_path).run()
    assert s["status"] == "completed"
    assert s["particles_water"] == s["particles_water_initial"]
    cols, data = read_csv_series(tmp_path / "energy.csv")
    e = dict(zip(cols, data.T))
    i2 = int(np.argmin(np.abs(e["t"] - 2 * T)))
    assert np.max(e["total"]) < 1.01
    assert 0.85 < e["total"][i2] < 1.0
    assert abs(s["period_measured"] / T - 1) < 0.04


def test_tank_at_rest_moments_inside_stirs_no_more_than_area():
    """transfer.vertex_averaging = 'moments_inside' changes the weights only at vertices inside
    one fluid, so the tank at rest (previous test) must not stir more. Measured after 20 steps,
    water / air maxima (m/s): area 0.084 / 0.215, moments_inside the same to 1e-3."""
    out = {}
    for averaging in ("area", "moments_inside"):
        m = rest_tank(1.0, True, scheme={"transfer": {"vertex_averaging": averaging}})
        water = m.particles.phase == WATER
        for _ in range(20):
            m.step(0.005)
        speed = np.linalg.norm(m.particles.vel, axis=1)
        out[averaging] = (speed[water].max(), speed[~water].max())
    assert out["moments_inside"][0] < 1.1 * out["area"][0] + 1e-3
    assert out["moments_inside"][1] < 1.1 * out["area"][1] + 1e-3
