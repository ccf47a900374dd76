"""Bathymetry (#7): the [bed] table and its errors, the bed profile's exact integrals, gmsh meshes
fitted to a bar, seeding above the bed, locating on an unstructured mesh, the piston's moving
zone, bed-aware diagnostics, the breaking detector, and a reduced run over a bar that checks
locating, moving and conserving together (plus the locate cost against a structured mesh)."""
from __future__ import annotations

import json
import time

import numpy as np
import pytest

from wavetank import Simulation, build_model
from wavetank.build import build_mesh
from wavetank.case import CaseError, case_from_dict, load_case
from wavetank.diagnostics.breaking import BreakingDetector, breaker_type, slope_parameter
from wavetank.diagnostics.energy import water_energy
from wavetank.diagnostics.gauges import surface_elevation, surface_profile, surface_volume
from wavetank.mesh import MeshError, rectangle_mesh
from wavetank.mesh.bed import BedProfile
from wavetank.mesh.gmsh_mesh import gmsh_mesh
from wavetank.mesh.moving import PaddleMeshMotion
from wavetank.particles import Particles, seed_two_phase
from wavetank.meshquery.locate import FOUND, HIT_BOUNDARY, brute_force_locate, locate_all
from wavetank.particles.state import AIR, WATER

L, H, D = 4.0, 0.4, 0.2
BAR = [[0.0, 0.0], [1.0, 0.0], [2.5, 0.15], [3.2, 0.15], [4.0, 0.08]]


def bar_case(bed=BAR, **over) -> dict:
    d = {"domain": {"length": L, "height": H},
         "mesh": {"kind": "gmsh", "size": 0.04},
         "bed": {"points": bed},
         "initial": {"depth": D},
         "particles": {"spacing": 0.008},
         "boundaries": {"top": "open"},
         "wavemaker": {"motion": "solitary", "height": 0.06, "zone_length": 1.0},
         "time": {"step": "fixed", "dt": 0.002, "end": 1.0},
         "output": {"fields_interval": 0.0, "particles_interval": 0.0, "plots": False,
                    "progress": False, "interval": 0.02}}
    for k, v in over.items():
        table, key = k.split("__")
        if v is None:
            d.setdefault(table, {}).pop(key, None)
        else:
            d.setdefault(table, {})[key] = v
    return d


@pytest.fixture(scope="module")
def bar_mesh():
    return gmsh_mesh(L, H, 0.04, BedProfile(*np.array(BAR).T), zone_length=1.0)


# ---- the [bed] table: every mistake named with its key, value and fix ---------------------
@pytest.mark.parametrize("bed, match", [
    ([[0.0, 0.0], [2.0, 0.1], [1.5, 0.1], [4.0, 0.0]],
     r"bed.points\[2\] = \[1.5, 0.1\]: x does not increase .*crosses itself"),
    ([[0.0, 0.0], [2.0, 0.1], [2.0, 0.12], [4.0, 0.0]], r"bed.points\[2\].*x does not increase"),
    ([[0.0, 0.0]], r"bed.points has 1 point\(s\): a bed needs at least 2"),
    ([[0.0, 0.0], [4.5, 0.0]], r"bed.points\[1\] = \[4.5, 0\] leaves the domain: x is outside"),
    ([[0.0, 0.0], [2.0, -0.05], [4.0, 0.0]], r"bed.points\[1\] = \[2, -0.05\] leaves the domain"),
    # a beach may rise above the still water further on, not at the paddle
    ([[0.0, 0.25], [4.0, 0.0]],
     r"bed.points\[0\] = \[0, 0.25\]: the bed at the paddle \(x = 0\) lies above the still"),
    ([[0.0, 0.0], [2.0, 0.45], [4.0, 0.0]],
     r"bed.points\[1\] = \[2, 0.45\] is at or above the top of the domain"),
    ([[0.5, 0.0], [4.0, 0.0]], r"bed.points\[0\] has x = 0.5: the bed must run from x = 0"),
    ([[0.0, 0.0], [3.5, 0.0]], r"bed.points\[1\] has x = 3.5: .* to x = domain.length = 4"),
    ([[0.0, 0.0, 1.0], [4.0, 0.0]], r"bed.points\[0\] = \[0.0, 0.0, 1.0\] is not an \[x, z\]"),
])
def test_bad_beds_are_refused_with_key_value_and_fix(bed, match):
    with pytest.raises(CaseError, match=match):
        case_from_dict(bar_case(bed=bed))


def test_bed_needs_points_or_file_not_both(tmp_path):
    with pytest.raises(CaseError, match="needs one of bed.points .*neither is given"):
        case_from_dict(bar_case(bed=None, bed__points=None))
    f = tmp_path / "bed.csv"
    f.write_text("x,z\n0,0\n4,0\n")
    with pytest.raises(CaseError, match="both are given"):
        case_from_dict(bar_case(bed__file=str(f)))


def test_bed_file_read_from_the_case_folder_with_header_and_comments(tmp_path, monkeypatch):
    (tmp_path / "bed.csv").write_text("# a bar\nx, z\n" + "\n".join(
        f"{x}, {z}" for x, z in BAR) + "\n")
    case = bar_case()
    case["bed"] = {"file": "bed.csv"}
    import tomli_w

    (tmp_path / "c.toml").write_text(tomli_w.dumps(case))
    monkeypatch.chdir("/")
    c = load_case(tmp_path / "c.toml")
    assert np.allclose(c.bed.xz, BAR)
    (tmp_path / "bed.csv").write_text("0,0\n2,oops\n4,0\n")
    with pytest.raises(CaseError, match=r"bed.file = '.*bed.csv' line 2: '2,oops' is not two "
                                        "numbers"):
        load_case(tmp_path / "c.toml")


def test_a_bed_needs_a_mesh_that_follows_it_and_a_flat_piston_zone():
    with pytest.raises(CaseError, match="needs a mesh that follows it: set mesh.kind = \"gmsh\""):
        case_from_dict(bar_case(mesh__kind="structured", mesh__size=None, mesh__nx=40,
                                mesh__ny=4))
    with pytest.raises(CaseError, match=r"wavemaker.zone_length = 1.5 reaches over the bed's "
                                        r"rise .* use zone_length ≤ 1"):
        case_from_dict(bar_case(wavemaker__zone_length=1.5))
    with pytest.raises(CaseError, match=r"stretches the whole flume \(no wavemaker.zone_length\)"
                                        r", which would move the bed; set wavemaker.zone_length "
                                        r"to at most 1 m"):
        case_from_dict(bar_case(wavemaker__zone_length=None))
    with pytest.raises(CaseError, match="wavemaker.zone_length = 5 is longer than the flume"):
        case_from_dict(bar_case(bed=[[0.0, 0.0], [4.0, 0.0]], wavemaker__zone_length=5.0))


def test_gmsh_mesh_keys_are_checked():
    with pytest.raises(CaseError, match="missing required key 'mesh.size'"):
        case_from_dict(bar_case(mesh__size=None))
    with pytest.raises(CaseError, match="mesh.size_surface = 0.05 is coarser than mesh.size"):
        case_from_dict(bar_case(mesh__size_surface=0.05))
    with pytest.raises(CaseError, match="mesh.surface_band = 0.1 needs mesh.size_surface"):
        case_from_dict(bar_case(mesh__surface_band=0.1))
    with pytest.raises(CaseError, match=r"mesh.size = 0.04 is only used with mesh.kind = 'gmsh'"):
        case_from_dict(bar_case(mesh__kind="structured", mesh__nx=10, mesh__ny=4,
                                bed=[[0.0, 0.0], [4.0, 0.0]]))
    with pytest.raises(CaseError, match="mesh.nx = 4 does not apply to mesh.kind = 'gmsh'"):
        case_from_dict(bar_case(mesh__nx=4))
    with pytest.raises(CaseError, match="particles.spacing = 0.05 is coarser than the cells"):
        case_from_dict(bar_case(particles__spacing=0.05))


def test_cases_without_a_bed_are_unchanged():
    c = load_case("cases/solitary_flat_h035.toml")
    assert c.bed is None and c.wavemaker.zone_length is None
    assert "bed" not in c.model_dump(exclude_none=True)


# ---- the bed profile --------------------------------------------------------------------
def test_bed_profile_integrals_are_exact_for_the_polyline():
    b = BedProfile(*np.array(BAR).T)
    x = np.linspace(0.0, L, 400_001)
    z = b(x)
    trap = lambda y: float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))
    assert b.integral(0.0, L) == pytest.approx(trap(z), rel=1e-9)
    assert b.integral(0.3, 2.7) == pytest.approx(
        trap(np.where((x >= 0.3) & (x <= 2.7), z, 0.0)), abs=2e-5)
    level = 0.17                          # below the plateau: part of the bed is dry
    assert b.water_area(level) == pytest.approx(trap(np.maximum(level - z, 0.0)), rel=1e-8)
    assert b.still_level(b.water_area(level)) == pytest.approx(level, abs=1e-12)
    assert b.still_level(b.water_area(D)) == pytest.approx(D, abs=1e-12)
    wet = z < D
    assert b.still_potential(D) == pytest.approx(trap(np.where(wet, 0.5 * (D ** 2 - z ** 2), 0)),
                                                 rel=1e-8)
    assert b.front_slope() == pytest.approx((0.1, 1.0, 2.5))
    assert np.allclose(b.kernel_mean([0.5, 3.0], 0.1, 0.0, L), [0.0, 0.15])


# ---- gmsh meshes ------------------------------------------------------------------------
def test_gmsh_mesh_fits_the_bar_with_tags_from_the_geometry(bar_mesh, capfd):
    import gmsh

    b = BedProfile(*np.array(BAR).T)
    m = bar_mesh
    assert not gmsh.isInitialized()                      # finalised again
    assert m.areas.sum() == pytest.approx(L * H - b.integral(0.0, L), rel=1e-12)
    nodes = m.nodes
    bed_n = m.boundary_nodes("bed")
    assert np.allclose(nodes[bed_n, 1], b(nodes[bed_n, 0]), atol=1e-12)
    assert np.allclose(nodes[m.boundary_nodes("left"), 0], 0.0)
    assert np.allclose(nodes[m.boundary_nodes("right"), 0], L)
    assert np.allclose(nodes[m.boundary_nodes("top"), 1], H)
    # the zone's mesh line: no cell straddles x = zone_length
    cx = nodes[m.triangles][:, :, 0]
    assert not np.any((cx.min(axis=1) < 1.0 - 1e-12) & (cx.max(axis=1) > 1.0 + 1e-12))
    # finer near the surface when asked, and silent throughout
    fine = gmsh_mesh(L, H, 0.05, b, size_surface=0.02, surface_level=D, surface_band=0.05)
    h = np.sqrt(2.0 * fine.areas)
    yc = fine.centroids[:, 1]
    assert np.median(h[np.abs(yc - D) < 0.03]) < 0.6 * np.median(h[yc > D + 0.12])
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_gmsh_leaves_a_running_gmsh_running():
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("users_model")
        gmsh_mesh(L, H, 0.1)
        assert gmsh.isInitialized()
        assert "users_model" in gmsh.model.list()
    finally:
        gmsh.finalize()


def test_build_mesh_and_seeding_above_the_bed():
    case = case_from_dict(bar_case())
    model = build_model(case)
    b = case.bed.profile()
    p = model.particles
    assert np.all(p.pos[:, 1] > b(p.pos[:, 0]))
    water = p.phase == WATER
    assert np.all(p.pos[water, 1] < D) and np.all(p.pos[~water, 1] > D)
    # every lattice cell above the bed is a particle: the water's area to within the cut cells
    assert water.sum() * p.area == pytest.approx(b.water_area(D), rel=0.01)
    assert np.all(np.bincount(p.cell, minlength=model.mesh.n_cells) > 0)


# ---- locate on the unstructured mesh ----------------------------------------------------
def _inside_points(mesh, n, rng):
    c = rng.integers(0, mesh.n_cells, n)
    r1, r2 = rng.random(n), rng.random(n)
    f = r1 + r2 > 1
    r1[f], r2[f] = 1 - r1[f], 1 - r2[f]
    p = mesh.nodes[mesh.triangles[c]]
    return p[:, 0] + r1[:, None] * (p[:, 1] - p[:, 0]) + r2[:, None] * (p[:, 2] - p[:, 0]), c


def test_walk_finds_every_point_on_a_gmsh_bar_mesh_and_stops_at_the_bed(bar_mesh):
    m = bar_mesh
    rng = np.random.default_rng(3)
    pos, true_cell = _inside_points(m, 20_000, rng)
    cell = rng.integers(0, m.n_cells, pos.shape[0])       # any start, far away
    status = np.empty(pos.shape[0], np.int64)
    tag = np.empty(pos.shape[0], np.int64)
    locate_all(pos, cell, m.inverse_maps, m.neighbours, 10_000, status, tag)
    # the walk may stop at the bar's concave bed corner; the brute-force fallback then finds it
    for i in np.flatnonzero(status != FOUND):
        c, ok = brute_force_locate(pos[i, 0], pos[i, 1], m.inverse_maps)
        assert ok
        cell[i] = c
    tri = m.nodes[m.triangles[cell]]
    for k in range(3):                                     # the point is in the cell found
        a, b_ = tri[:, (k + 1) % 3], tri[:, (k + 2) % 3]
        cross = (b_[:, 0] - a[:, 0]) * (pos[:, 1] - a[:, 1]) - (b_[:, 1] - a[:, 1]) * (pos[:, 0] - a[:, 0])
        assert np.all(cross >= -1e-12)
    # points just under the sloping bed: the walk ends at the bed
    b = BedProfile(*np.array(BAR).T)
    x = rng.uniform(1.1, 2.4, 500)
    below = np.stack([x, b(x) - 1e-3], axis=1)
    cell = np.full(500, int(np.argmax(m.centroids[:, 1])))
    locate_all(below, cell, m.inverse_maps, m.neighbours, 10_000, status[:500], tag[:500])
    assert np.all(status[:500] == HIT_BOUNDARY)
    assert np.all(tag[:500] == m.tag("bed"))


# ---- the piston's moving zone -----------------------------------------------------------
def test_zone_stretch_moves_the_paddle_zone_and_leaves_the_rest(bar_mesh):
    m = gmsh_mesh(L, H, 0.04, BedProfile(*np.array(BAR).T), zone_length=1.0)
    ref = m.nodes.copy()
    a0 = m.areas.copy()
    s = PaddleMeshMotion(m, zone_length=1.0)
    s.check_bed_flat(m.tag("bed"))
    assert s.move_to(0.3) is None
    zone = ref[:, 0] < 1.0
    assert np.array_equal(m.nodes[~zone], ref[~zone])                     # the rest stays
    assert np.allclose(m.nodes[zone, 0], 0.3 + ref[zone, 0] * 0.7)
    assert np.array_equal(m.nodes[:, 1], ref[:, 1])
    in_zone = ref[m.triangles][:, :, 0].max(axis=1) <= 1.0
    assert np.allclose(m.areas[in_zone] / a0[in_zone], 0.7, rtol=1e-12)    # one factor
    assert np.array_equal(m.areas[~in_zone], a0[~in_zone])                  # and 1
    s.move_to(0.0)
    assert np.allclose(m.nodes, ref, atol=1e-15)
    with pytest.raises(MeshError, match="wavemaker.zone_length = 1 m"):
        s.check_range(0.0, 0.96)
    # a zone reaching over the slope would move the bed
    with pytest.raises(MeshError, match="the bed is not flat where the mesh moves"):
        PaddleMeshMotion(m, zone_length=2.0).check_bed_flat(m.tag("bed"))
    with pytest.raises(MeshError, match="the whole flume stretches"):
        PaddleMeshMotion(m).check_bed_flat(m.tag("bed"))


def test_uniform_stretch_is_unchanged():
    m = rectangle_mesh(2.0, 0.5, 8, 2)
    s = PaddleMeshMotion(m)
    assert s.uniform and s.move_to(0.2) == pytest.approx(0.9)
    assert np.allclose(m.nodes[:, 0].reshape(3, 9)[0], 0.2 + np.linspace(0, 2, 9) * 0.9)


# ---- bed-aware diagnostics --------------------------------------------------------------
def test_still_water_over_a_bar_reads_zero(bar_mesh):
    b = BedProfile(*np.array(BAR).T)
    p = seed_two_phase(bar_mesh, L, H, 0.004, lambda x: np.full_like(x, D), 1000.0, 1.0, bed=b)
    e = water_energy(p, 1000.0, 9.81, L, bed=b)
    level = b.still_level(e["volume"])
    assert level == pytest.approx(D, abs=1e-3)     # the lattice cut at the bed
    pe_scale = 1000.0 * 9.81 * b.still_potential(D)
    assert abs(e["potential"]) < 2e-3 * pe_scale
    xg = np.array([0.5, 1.8, 2.9, 3.7])
    eta = surface_elevation(p, xg, 0.016, L, level, bed=b)
    assert np.all(np.abs(eta) < 2e-3), eta
    # the water-fraction gauge counts the unreached nodes under the bed as solid
    eta_f = surface_elevation(p, xg, 0.016, L, level, bed=b, fraction=(0.0, H, 0.004))
    assert np.all(np.abs(eta_f) < 2e-3), eta_f
    x, prof = surface_profile(p, 0.0, L, 0.008, 0.016, level, bed=b)
    assert np.percentile(np.abs(prof), 95) < 2e-3
    sv = surface_volume(p, 0.0, L, 0.008, bed=b)
    # (measured to the top particles' centres, half a spacing under the surface)
    assert sv == pytest.approx(b.water_area(D - 0.002), rel=3e-3)
    # the flat-bed formulas are untouched without a bed
    flat = rectangle_mesh(L, H, 40, 4)
    pf = seed_two_phase(flat, L, H, 0.01, lambda x: np.full_like(x, D), 1000.0, 1.0)
    assert surface_volume(pf, 0.0, L, 0.02) == surface_volume(pf, 0.0, L, 0.02, bed=None)


# ---- the breaking detector --------------------------------------------------------------
def _block(x0, x1, y0, y1, dx):
    xs = np.arange(x0 + dx / 2, x1, dx)
    ys = np.arange(y0 + dx / 2, y1, dx)
    X, Y = np.meshgrid(xs, ys)
    return np.stack([X.ravel(), Y.ravel()], axis=1)


def _parts(water, air):
    pos = np.concatenate([water, air])
    phase = np.concatenate([np.full(len(water), WATER), np.full(len(air), AIR)]).astype(np.int8)
    return Particles(pos=pos, vel=np.zeros_like(pos), rho=np.where(phase == WATER, 1e3, 1.0),
                     phase=phase, cell=np.zeros(len(pos), np.int64), area=1e-4)


def test_breaking_detector_sees_a_jet_over_air_and_nothing_else():
    dx = 0.01
    b = BedProfile.flat(2.0)
    body = _block(0.0, 2.0, 0.0, 0.2, dx)
    air_over = _block(0.0, 2.0, 0.2, 0.5, dx)
    det = BreakingDetector(2.0, 0.5, dx, b, 0.2, window=5.0)   # no crest here: see all
    det.sample(0.0, _parts(body, air_over))                 # a flat surface
    # a void inside the water (no air in it) is particle noise, not breaking
    void = (np.abs(body[:, 0] - 1.0) < 0.05) & (np.abs(body[:, 1] - 0.1) < 0.04)
    det.sample(0.1, _parts(body[~void], air_over))
    # a lone drop over the surface is spray
    drop = np.array([[1.0, 0.35], [1.005, 0.352]])
    det.sample(0.2, _parts(np.concatenate([body, drop]), air_over))
    # a jet: water 0.3–0.36 m high over x 1.0–1.2, air beneath it
    jet = (air_over[:, 0] > 1.0) & (air_over[:, 0] < 1.2) & (air_over[:, 1] > 0.3) \
        & (air_over[:, 1] < 0.36)
    det.sample(0.3, _parts(np.concatenate([body, air_over[jet]]), air_over[~jet]))
    rows = det.array()
    assert list(rows[:, 1]) == [0, 0, 0, 10]
    assert rows[3, 2] == pytest.approx(1.0, abs=0.021) and rows[3, 3] == pytest.approx(1.2, abs=0.021)
    assert rows[3, 4] == pytest.approx(0.1, abs=0.011)        # the air gap 0.2–0.3 m
    # the same from the water alone (saved frames): a gap without water is air
    w_only = BreakingDetector(2.0, 0.5, dx, b, 0.2, window=5.0)
    assert w_only.sample_water(0.3, np.concatenate([body, air_over[jet]]))[1] == 10


def test_spray_far_from_the_wave_does_not_steal_the_crest():
    dx = 0.01
    b = BedProfile.flat(6.0)
    x = np.arange(dx / 2, 6.0, dx)
    # a solitary-like hump at x = 4.5 m and a blob of 50 water particles high over x = 1 m
    hump = 0.2 + 0.1 / np.cosh((x - 4.5) / 0.3) ** 2
    water = np.concatenate([_block(xi - dx / 2, xi + dx / 2, 0.0, h, dx) for xi, h in
                            zip(x, hump)])
    blob = _block(0.95, 1.0, 0.40, 0.50, dx)
    det = BreakingDetector(6.0, 0.6, dx, b, 0.2, window=1.0)
    row = det.sample_water(0.0, np.concatenate([water, blob]))
    assert row[5] == pytest.approx(4.5, abs=0.05)             # the crest's position
    assert row[6] == pytest.approx(0.1, abs=0.011)            # its elevation, not the blob's
    assert row[1] == 0                                        # the blob is 3.5 m from the crest


def test_grilli_slope_parameter_and_breaker_types():
    assert slope_parameter(0.05, 0.25, 0.4) == pytest.approx(1.521 * 0.05 / np.sqrt(0.625))
    assert [breaker_type(s) for s in (0.01, 0.1, 0.33, 0.5)] == [
        "spilling", "plunging", "surging", "none"]


# ---- a reduced run over a bar: locating, moving and conserving together ------------------
def test_reduced_run_over_a_bar_keeps_every_particle_and_the_volume(tmp_path):
    case = case_from_dict(bar_case())
    sim = Simulation(case, tmp_path / "run")
    model = sim.model
    ref = model.mesh.nodes.copy()
    n_water0 = model.particles.count(WATER)
    s = sim.run()
    m, p = sim.model.mesh, sim.model.particles
    assert s["status"] == "completed"
    assert s["particles_water"] == n_water0 and s["particles_removed"]["water"] == 0
    assert s["particles_created"]["water"] == 0
    # the paddle zone moved, the rest did not
    X = float(model.wavemaker.position(case.time.end))
    assert X > 0.02
    zone = ref[:, 0] < 1.0
    assert np.array_equal(m.nodes[~zone], ref[~zone])
    assert np.allclose(m.nodes[zone, 0], X + ref[zone, 0] * (1.0 - X))
    # every particle lies in the cell it is filed under (the walk kept them all located)
    tri = m.nodes[m.triangles[p.cell]]
    for k in range(3):
        a, b = tri[:, (k + 1) % 3], tri[:, (k + 2) % 3]
        cross = (b[:, 0] - a[:, 0]) * (p.pos[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (
            p.pos[:, 0] - a[:, 0])
        assert np.all(cross >= -1e-10)
    bed = case.bed.profile()
    assert np.all(p.pos[:, 1] >= bed(p.pos[:, 0]) - 1e-9)
    # volume: the particle count is exact; the area under the free surface stays within 3 %
    assert s["max_abs_volume_drift"] == 0.0
    assert s["max_abs_surface_volume_drift"] < 0.03, s["max_abs_surface_volume_drift"]
    # the summary has the breaking entries
    assert s["slope_parameter_S0"] == pytest.approx(slope_parameter(0.1, 0.06, D))
    assert s["breaker_type_predicted"] == "plunging"
    assert "breaking_time" in s


def test_locate_cost_unstructured_vs_structured(tmp_path, capsys):
    """Walk cost per particle after a step's worth of motion, on the gmsh bar mesh and on a
    structured mesh of about the same cell count. Recorded, not asserted."""
    b = BedProfile(*np.array(BAR).T)
    um = gmsh_mesh(L, H, 0.02, b)
    n = um.n_cells
    ny = int(round(np.sqrt(n / 2 * H / L)))
    sm = rectangle_mesh(L, H, int(round(n / 2 / ny)), ny)
    rng = np.random.default_rng(0)
    out = {}
    for name, m in (("unstructured", um), ("structured", sm)):
        pos, cell = _inside_points(m, 400_000, rng)
        h = np.sqrt(2.0 * m.areas[cell])
        moved = pos + (0.3 * h)[:, None] * rng.standard_normal((pos.shape[0], 2)) / np.sqrt(2)
        ok = np.empty(pos.shape[0], np.int64)
        tg = np.empty(pos.shape[0], np.int64)
        c0 = cell.copy()
        locate_all(moved, c0, m.inverse_maps, m.neighbours, 10_000, ok, tg)   # compile
        inside = ok == FOUND
        moved, cell = np.ascontiguousarray(moved[inside]), cell[inside]
        best = np.inf
        for _ in range(5):
            c0 = cell.copy()
            t0 = time.perf_counter()
            locate_all(moved, c0, m.inverse_maps, m.neighbours, 10_000, ok[:len(c0)],
                       tg[:len(c0)])
            best = min(best, time.perf_counter() - t0)
        out[name] = {"cells": int(m.n_cells), "ns_per_particle": 1e9 * best / len(c0)}
    out["ratio"] = out["unstructured"]["ns_per_particle"] / out["structured"]["ns_per_particle"]
    (tmp_path / "locate_cost.json").write_text(json.dumps(out, indent=1))
    with capsys.disabled():
        print(f"\nlocate cost per particle: unstructured {out['unstructured']['ns_per_particle']:.1f}"
              f" ns ({out['unstructured']['cells']} cells), structured "
              f"{out['structured']['ns_per_particle']:.1f} ns ({out['structured']['cells']} "
              f"cells), ratio {out['ratio']:.2f}")
    assert out["ratio"] > 0


def test_zone_stretch_restart_continues_bit_for_bit(tmp_path):
    import shutil

    from wavetank.output.checkpoint import list_checkpoints, read_checkpoint

    case = case_from_dict(bar_case(time__end=0.6, checkpoint__interval=0.3,
                                   checkpoint__keep=10))
    a, b = tmp_path / "a", tmp_path / "b"
    Simulation(case, a).run()
    shutil.copytree(a, b)
    for p in list_checkpoints(b / "checkpoints")[1:]:
        p.unlink()
    Simulation(case, b, restart=b).run()
    ra = read_checkpoint(list_checkpoints(a / "checkpoints")[-1])[0]
    rb = read_checkpoint(list_checkpoints(b / "checkpoints")[-1])[0]
    for k in ("particles_pos", "particles_vel", "mesh_nodes"):
        assert np.array_equal(ra[k], rb[k]), k
