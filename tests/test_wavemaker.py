"""The piston wavemaker: moving mesh, boundary flux, open top, and a reduced solitary wave."""
from __future__ import annotations

import numpy as np
import pytest

from wavetank import Simulation, build_model, load_case
from wavetank.case import CaseError
from wavetank.mesh import MeshError, rectangle_mesh
from wavetank.mesh.moving import PaddleMeshMotion
from wavetank.particles import WATER
from wavetank.waves import exact_celerity

SOLITARY = "cases/solitary_flat_h020.toml"
REDUCED = ["mesh.nx=250", "mesh.ny=10", "particles.spacing=0.01", "time.dt=0.002",
           "transfer.weighting=mass", "output.fields_interval=0", "output.particles_interval=0",
           "output.plots=false", "output.progress=false", "output.profile_times=[]"]


def test_stretch_follows_the_paddle_and_keeps_cells_positive():
    m = rectangle_mesh(15.0, 0.6, 50, 4)
    s = PaddleMeshMotion(m)
    s.move_to(0.4)
    left = m.boundary_nodes("left")
    right = m.boundary_nodes("right")
    assert np.allclose(m.nodes[left, 0], 0.4)
    assert np.allclose(m.nodes[right, 0], 15.0)
    assert np.all(m.areas > 0)
    # uniform stretch: every area scales by (L - X) / L
    assert np.allclose(m.areas, m.areas[0])
    assert m.areas.sum() == pytest.approx(0.6 * (15.0 - 0.4))


def test_stroke_that_would_crush_the_mesh_is_refused():
    m = rectangle_mesh(1.0, 0.6, 10, 4)
    with pytest.raises(MeshError, match="far wall"):
        PaddleMeshMotion(m).check_range(0.0, 0.97)


def test_piston_case_without_open_top_is_a_case_error():
    with pytest.raises(CaseError, match="boundaries.top"):
        load_case(SOLITARY, ["boundaries.top=wall"])


def test_paddle_that_does_not_start_at_zero_is_refused(tmp_path):
    csv = tmp_path / "paddle.csv"
    csv.write_text("t,X\n0,0.1\n1,0.2\n")
    with pytest.raises(ValueError, match="paddle starts at X = 0.1"):
        build_model(load_case(SOLITARY, REDUCED + [
            "wavemaker.motion=csv", f"wavemaker.file={csv.as_posix()!r}".replace("'", '"')]))


def test_piston_flux_is_the_paddle_velocity_times_the_wall_height():
    m = build_model(load_case(SOLITARY, REDUCED))
    U = float(m.wavemaker.velocity(m.wavemaker.t0))
    m.set_wall_velocity(m.wavemaker.t0)
    flux = m.piston_flux()
    # outward normal -x: h·n = -U over the whole left wall of height 0.6 m
    assert flux.sum() == pytest.approx(-U * 0.6, rel=1e-12)
    assert np.count_nonzero(flux) == 11          # the 11 nodes of the left wall


def test_reduced_solitary_wave_travels_at_the_solitary_celerity(tmp_path):
    # Table 2 at half the mesh resolution in each direction, twice the particle spacing and
    # twice the time step, 5.4 s. Measured (mass weighting): height at x = 3 m 0.947 H, at 6 m
    # 0.874 H; crest speed 3 → 6 m 1.89 m/s against the exact 1.877 m/s; water count exact.
    case = load_case(SOLITARY, REDUCED + ["time.end=5.4", "gauges.x=[3.0, 5.5]"])
    s = Simulation(case, tmp_path).run()
    H = case.wavemaker.height
    assert s["status"] == "completed"
    assert s["particles_created"]["water"] == 0 and s["particles_removed"]["water"] == 0
    assert s["particles_water"] == s["particles_water_initial"]
    assert s["height_at_gauges"]["x3"] > 0.85
    assert s["height_at_gauges"]["x5.5"] > 0.75
    c = exact_celerity(H, 0.3)
    assert s["celerity_measured"] == pytest.approx(c, rel=0.05)


def test_no_water_particle_crosses_the_paddle():
    case = load_case(SOLITARY, REDUCED + ["time.end=2.5"])
    m = build_model(case)
    dt = case.time.dt
    worst = 0.0
    for _ in range(int(round(2.5 / dt))):
        m.step(dt)
        X = float(m.wavemaker.position(m.time))
        water = m.particles.phase == WATER
        worst = min(worst, float(m.particles.pos[water, 0].min() - X))
    assert worst > -1e-9
    assert float(m.wavemaker.position(m.time)) > 0.25       # the paddle really moved


def test_rescaled_mass_factorisation_matches_a_fresh_one_after_moves():
    from wavetank.fem import GradientProjector

    m = rectangle_mesh(3.0, 0.6, 30, 6)
    s = PaddleMeshMotion(m)
    gp = GradientProjector(m)
    v = np.random.default_rng(1).normal(size=(m.n_cells, 2))
    for X in (0.1, 0.3, 0.2):
        gp.refresh_geometry(area_scale=s.move_to(X))
    assert np.abs(gp.project(v) - GradientProjector(m).project(v)).max() < 1e-12
