"""mesh.diagonal = "switching": the structured mesh's two diagonals take turns (Model).

What it must keep: the particles are located in the active triangulation's cells after each
switch, the inactive triangulation follows the paddle when it takes over, the step count
decides which one is active (so a restart picks the same), and a case that cannot switch is
refused. The physics (a wave packet's direction bias cancels) is in test_direction_bias.py,
the restart bit for bit in test_trust.py."""
from __future__ import annotations

import numpy as np
import pytest

from wavetank.build import build_model
from wavetank.case.load import case_from_dict, load_case

SOLITARY = "cases/solitary_flat_h020.toml"
SMALL = ["mesh.nx=100", "mesh.ny=6", "particles.spacing=0.02", "time.dt=0.002",
         "time.end=0.2", "output.progress=false", "output.profile_times=[]", "mesh.diagonal=switching",
         "mesh.switch_steps=7"]


def barycentric_inside(mesh, pos, cell, tol=1e-9):
    imap = mesh.inverse_maps[cell]
    d = pos - imap[:, 0:2]
    l1 = imap[:, 2] * d[:, 0] + imap[:, 3] * d[:, 1]
    l2 = imap[:, 4] * d[:, 0] + imap[:, 5] * d[:, 1]
    return (l1 >= -tol) & (l2 >= -tol) & (1.0 - l1 - l2 >= -tol)


def test_the_triangulations_take_turns_and_the_particles_follow():
    case = load_case(SOLITARY, SMALL)
    model = build_model(case)
    assert len(model.operators) == 2
    right, left = (ops.mesh for ops in model.operators)
    assert np.array_equal(right.nodes, left.nodes)
    assert not np.array_equal(right.triangles, left.triangles)
    seen, switches = [], 0
    for n in range(30):
        X_before, k_before = model.stretch.X, model.active_mesh
        model.step(0.002)
        seen.append(model.active_mesh)
        p = model.particles
        # every particle inside its cell of the active triangulation
        assert barycentric_inside(model.mesh, p.pos, p.cell).all(), n
        # the active mesh is where the paddle is
        assert model.mesh.nodes[:, 0].min() == pytest.approx(model.stretch.X, abs=1e-12)
        if model.active_mesh != k_before:
            # it took over where the other one was at the switch, then moved one step on
            switches += 1
            assert model.operators[k_before].stretch.X == X_before
            assert model.stretch.X != X_before
    # steps 1–7 on the first, 8–14 on the second, ...: the step count decides
    assert seen == [(n // 7) % 2 for n in range(30)]
    assert switches == 4 and model.stretch.X > 0.0


def test_switching_needs_the_structured_mesh():
    with pytest.raises(ValueError, match="switching.*structured"):
        case_from_dict({"domain": {"length": 2.0, "height": 1.0},
                        "mesh": {"kind": "gmsh", "size": 0.1, "diagonal": "switching"},
                        "initial": {"depth": 0.5}, "particles": {"spacing": 0.05},
                        "time": {"end": 1.0}})
    with pytest.raises(ValueError, match="switch_steps"):
        load_case(None, ["mesh.diagonal=switching", "mesh.switch_steps=0"])


def test_a_turn_longer_than_an_eighth_of_the_wave_period_is_refused():
    # regular_intermediate: T = 1.625 s; 50 steps of 0.005 s is T/6.5
    with pytest.raises(ValueError, match=r"switch_steps ≤ 40"):
        load_case("cases/regular_intermediate.toml",
                  ["mesh.diagonal=switching", "time.step=fixed", "time.dt=0.005"])
    case = load_case("cases/regular_intermediate.toml",
                     ["mesh.diagonal=switching", "time.step=fixed", "time.dt=0.005",
                      "mesh.switch_steps=40"])
    assert case.mesh.switch_steps == 40
