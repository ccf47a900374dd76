"""The ``numerics`` presets, the ``[resolution]`` rule and the derived defaults said aloud
(wavetank.case.derive): the values each gives, computed here by hand; explicit keys winning;
the reasons in case.toml and ``wavetank show``; refusals of unworkable resolutions."""
from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from wavetank.case import CaseError, case_from_dict, case_to_toml, load_case
from wavetank.cli import main

ROOT = Path(__file__).resolve().parents[1]
G = 9.81


def _standing(**top) -> dict:
    d = {"domain": {"length": 20.0, "height": 10.0},
         "mesh": {"kind": "structured", "nx": 40, "ny": 20},
         "initial": {"depth": 5.0, "surface": "cosine", "amplitude": 0.5, "wavelength": 20.0},
         "particles": {"spacing": 0.05},
         "time": {"end": 15.0}}
    d.update(top)
    return d


def _train(period: float, height: float, length: float = 40.84,
           dom_height: float = 0.8333333333333334, **top) -> dict:
    d = {"domain": {"length": length, "height": dom_height},
         "initial": {"depth": 0.5}, "boundaries": {"top": "open"},
         "wavemaker": {"motion": "regular", "height": height, "period": period},
         "time": {"end": 20.0}}
    d.update(top)
    return d


def _period_of_kd(kd: float, d: float = 0.5) -> float:
    k = kd / d
    return 2 * math.pi / math.sqrt(G * k * math.tanh(kd))


def test_paper_preset_is_the_printed_method():
    c = case_from_dict(_standing(numerics="paper"))
    assert (c.transfer.scheme, c.transfer.weighting, c.transfer.pic_fraction) == \
        ("pic_flip", "unweighted", 0.02)                       # Table 1's α
    assert c.solver.projection_weighting == "volume" and c.solver.project_gradient
    assert c.particles.shift_time == 0.0
    assert (c.time.step, c.time.dt) == ("fixed", 0.001)
    keys = {d.key for d in c.derived}
    assert {"transfer.scheme", "transfer.weighting", "transfer.pic_fraction",
            "solver.projection_weighting", "particles.shift_time", "time.step",
            "time.dt"} <= keys
    # with a paddle, Table 2's α
    sol = {"domain": {"length": 15.0, "height": 0.6},
           "mesh": {"kind": "structured", "nx": 100, "ny": 20},
           "initial": {"depth": 0.3}, "particles": {"spacing": 0.01},
           "boundaries": {"top": "open"}, "numerics": "paper",
           "wavemaker": {"motion": "solitary", "height": 0.06}, "time": {"end": 1.0}}
    assert case_from_dict(sol).transfer.pic_fraction == 0.03


def test_explicit_keys_win_over_the_preset():
    data = _standing(numerics="paper")
    data["transfer"] = {"pic_fraction": 0.05}
    data["time"] = {"end": 15.0, "step": "adaptive"}
    c = case_from_dict(data)
    assert c.transfer.pic_fraction == 0.05 and c.transfer.scheme == "pic_flip"
    assert c.time.step == "adaptive" and c.time.dt is None      # the paper's Δt not forced
    keys = {d.key for d in c.derived}
    assert "transfer.pic_fraction" not in keys and "time.step" not in keys
    # and for the resolution rule
    data = _train(_period_of_kd(1.0), 0.05, numerics="wavetank",
                  resolution={"level": "standard"}, mesh={"nx": 100, "ny": 30})
    c = case_from_dict(data)
    assert (c.mesh.nx, c.mesh.ny) == (100, 30)


def test_no_preset_no_resolution_leaves_the_case_as_it_was():
    data = _standing()
    c = case_from_dict(data)
    assert c.derived == [] and c.transfer.scheme == "xpic_adjoint" and c.time.step == "adaptive"


@pytest.mark.parametrize("kd, diagonal, shift, vc", [(0.5, "right", "free", 0.0),
                                                     (1.0, "right", "free", 0.0),
                                                     (2.0, "switching", "tangential", 1.0),
                                                     (3.0, "switching", "tangential", 1.0)])
def test_wavetank_derives_the_diagonal_and_shift_from_kd(kd, diagonal, shift, vc):
    T = _period_of_kd(kd)
    data = _train(T, 0.02, numerics="wavetank", mesh={"kind": "structured", "nx": 800,
                                                      "ny": 40},
                  particles={"spacing": 0.005})
    c = case_from_dict(data)
    assert c.mesh.diagonal == diagonal
    assert c.particles.shift_surface == shift
    assert c.solver.volume_correction_time == vc
    assert c.time.step == "fixed"
    # T / 200 rounded down to 2 digits with the free shift, T / 800 with the tangential one;
    # a switching mesh turns every T/16
    n = 800 if shift == "tangential" else 200
    assert T / n * 0.9 < c.time.dt <= T / n
    if diagonal == "switching":
        assert c.mesh.switch_steps == int(T / 16 / c.time.dt)
        assert c.mesh.switch_steps * c.time.dt <= T / 8           # the schema's limit
    lam = 2 * math.pi * 0.5 / kd
    assert c.absorption.length == pytest.approx(1.5 * lam, rel=1e-5)
    assert c.wavemaker.ramp == pytest.approx(2 * T, rel=1e-5)


def test_wavetank_solitary_and_beach():
    sol = {"domain": {"length": 15.0, "height": 0.6},
           "mesh": {"kind": "structured", "nx": 100, "ny": 20},
           "initial": {"depth": 0.3}, "particles": {"spacing": 0.01},
           "boundaries": {"top": "open"}, "numerics": "wavetank",
           "wavemaker": {"motion": "solitary", "height": 0.105}, "time": {"end": 1.0}}
    c = case_from_dict(sol)
    assert c.particles.shift_surface == "water"
    assert c.wavemaker.theory == "grimshaw"
    assert c.transfer.pic_fraction == 0.03
    assert c.time.step == "adaptive"
    assert c.time.gravity_cfl == 0.126                        # twice the shifted default
    assert c.absorption.length == 0.0                         # no zone for one wave
    sol["wavemaker"]["theory"] = "first_order"
    assert case_from_dict(sol).wavemaker.theory == "first_order"
    beach = load_case(ROOT / "cases" / "runup_beach.toml",
                      ["numerics=wavetank", "particles.shift_surface=free"])
    assert beach.particles.shift_surface == "free"            # the explicit key wins
    data = tomllib.loads((ROOT / "cases" / "runup_beach.toml").read_text())
    del data["particles"]["shift_surface"]
    data["numerics"] = "wavetank"
    on_beach = case_from_dict(data)
    assert on_beach.particles.shift_surface == "water"        # keeps the height to the toe
    assert on_beach.time.gravity_cfl is None     # the default bound, not the flat bed's twice


def test_resolution_rule_numbers_by_hand():
    """kd = 1 at d = 0.5 m: λ = π m; H = 5 cm; level 1.5: 60 cells per λ, 1.8 rows and 6
    particles per H (the shipped regular_intermediate's mesh), Δt = T/200 rounded down."""
    T = _period_of_kd(1.0)
    c = case_from_dict(_train(T, 0.05, numerics="wavetank",
                              resolution={"level": "standard"}))
    dx = math.pi / 60
    assert c.mesh.kind == "structured"
    assert c.mesh.nx == math.ceil(40.84 / dx * 0.999) == 780
    assert c.mesh.ny == 30                  # 0.8333 / (0.05 / 1.8) = 30 rows, 18 below d
    assert c.particles.spacing == pytest.approx(0.05 / 6, rel=1e-5)
    assert c.time.dt == 0.0081              # T / 200 = 0.00813, 2 digits
    # an absorbing paddle keeps the finer step, T / 800 (its feedback absorbs less at T/200)
    data = _train(T, 0.05, numerics="wavetank", resolution={"level": "standard"})
    data["wavemaker"]["active_absorption"] = True
    c = case_from_dict(data)
    assert c.time.dt == 0.002
    # level 1 ("draft"): 40 cells per λ, 1.2 rows and 4 particles per H
    c = case_from_dict(_train(T, 0.05, numerics="wavetank", resolution={"level": "draft"}))
    assert c.mesh.nx == math.ceil(40.84 / (math.pi / 40) * 0.999) == 520
    assert c.mesh.ny == math.ceil(0.8333333 / (0.05 / 1.2) * 0.999) == 20
    assert c.particles.spacing == pytest.approx(0.05 / 4, rel=1e-5)
    assert c.time.dt == 0.012               # T / 133 = 0.0122, 2 digits
    # the standing wave at level 1: λ = 20 m, H = 1 m → 0.5 m columns; rows the finer of
    # H / 1.2 and 16 / 1.5 over the depth (5 m = min(d, λ/2)): 0.469 m, 21.3 → 22 rows (the
    # still water at row 11); spacing the finer of H/4 and 4 per triangle
    c = case_from_dict({k: v for k, v in _standing(resolution={"level": 1.0}).items()
                        if k not in ("mesh", "particles")})
    assert (c.mesh.nx, c.mesh.ny) == (40, 22)
    assert c.particles.spacing == pytest.approx(math.sqrt(0.5 * (10 / 22) / 2 / 4), rel=1e-5)


def test_resolution_of_a_solitary_wave_on_a_flat_bed():
    """Table 2's flume (d = 0.3 m, H/d = 0.2): square cells, 12 f/1.5 rows over the depth
    (finer than 1.2 f rows per H) and 8.33 f particles per triangle: at the trains' 4 f per
    triangle the wave runs about 1% slow (docs/user-guide/presets-and-resolution.md)."""
    sol = {"domain": {"length": 15.0, "height": 0.6}, "initial": {"depth": 0.3},
           "boundaries": {"top": "open"}, "numerics": "wavetank",
           "wavemaker": {"motion": "solitary", "height": 0.06}, "time": {"end": 1.0}}
    c = case_from_dict({**sol, "resolution": {"level": "standard"}})
    # 0.3 m / 12 = 0.025 m rows (H / 1.8 = 0.033 m is coarser): 24 rows, the still water at
    # row 12; square cells 15 / 0.025 = 600 columns (the 60 per λ = 4.87 m would be 0.081 m)
    assert (c.mesh.kind, c.mesh.nx, c.mesh.ny) == ("structured", 600, 24)
    # 12.5 particles per triangle of 0.025² / 2: 0.005 m (finer than H / 6 = 0.01 m)
    assert c.particles.spacing == pytest.approx(0.005, rel=1e-5)
    # level 1: 0.3 / 8 = 0.0375 m → 16 rows (the still water at row 8); square: 15 / 0.0375
    # = 400 columns; 8.33 per triangle (finer than H / 4 = 0.015 m)
    c = case_from_dict({**sol, "resolution": {"level": "draft"}})
    assert (c.mesh.nx, c.mesh.ny) == (400, 16)
    dx = 0.6 / 16
    assert c.particles.spacing == pytest.approx(math.sqrt(dx * dx / 2 / (12.5 / 1.5)),
                                                rel=1e-5)
    # a set ny is kept and the columns follow it
    c = case_from_dict({**sol, "resolution": {"level": "standard"}, "mesh": {"ny": 20}})
    assert (c.mesh.nx, c.mesh.ny) == (500, 20)


def test_resolution_over_a_bed_resolves_the_shoaled_wave():
    """Over a bar the band's cells follow the shortest wave there, not the incident one."""
    data = tomllib.loads((ROOT / "cases" / "solitary_bar.toml").read_text())
    for k in ("mesh", "particles"):
        del data[k]
    data["resolution"] = {"level": "draft"}
    c = case_from_dict(data)
    assert c.mesh.kind == "gmsh"
    # the doubled step bound was measured over a flat bed only
    data["numerics"] = "wavetank"
    assert case_from_dict(data).time.gravity_cfl is None
    dm = 0.1                                  # the bar's crest: 0.4 − 0.3 m
    Hs = min(0.25 * (0.4 / dm) ** 0.25, 0.78 * dm)
    short = 2 * math.pi / math.sqrt(3 * Hs / (4 * dm ** 3))
    assert c.mesh.size_surface == pytest.approx(min(short / 40, 0.25 / 1.2 / 0.866), rel=1e-3)
    assert c.mesh.size > c.mesh.size_surface


def test_a_train_over_a_bar_steps_by_its_third_harmonic():
    """A regular train over solitary_bar.toml's bar: the cells follow the third harmonic at the
    crest, and so does the step, T/3 / 200 at level 1.5 (the same Courant number there)."""
    data = tomllib.loads((ROOT / "cases" / "solitary_bar.toml").read_text())
    for k in ("mesh", "particles", "time", "transfer", "solver"):
        data.pop(k, None)
    T = 2.02
    data["wavemaker"] = {"motion": "regular", "height": 0.02, "period": T,
                         "zone_length": data["wavemaker"].get("zone_length", 2.0)}
    data["time"] = {"end": 1.0}
    data.pop("output", None)
    data["numerics"] = "wavetank"
    data["resolution"] = {"level": "standard"}
    c = case_from_dict(data)
    assert c.time.step == "fixed"
    assert T / 3 / 200 * 0.9 < c.time.dt <= T / 3 / 200
    why = next(d.reason for d in c.derived if d.key == "time.dt")
    assert "T/3" in why


def test_a_shallow_steep_train_steps_by_the_gravity_bound():
    """kd = 0.5, H = 5 cm at d = 0.5 m: Ursell number H λ² / d³ = 15.8 > 8, so the step is
    0.063 √(h_min / g) on the rule's cells instead of T / 200; at H = 2 cm (U = 6.3) and at
    kd = 1 (U = 3.8) it stays T / 200. On a mesh the case gives, h_min is its cells'."""
    T = _period_of_kd(0.5)
    c = case_from_dict(_train(T, 0.05, length=40.0, numerics="wavetank",
                              resolution={"level": "standard"}))
    h = math.sqrt(40.0 / c.mesh.nx * c.domain.height / c.mesh.ny)
    cap = 0.063 * math.sqrt(h / G)
    assert cap < T / 200
    assert 0.9 * cap < c.time.dt <= cap
    why = next(d.reason for d in c.derived if d.key == "time.dt")
    assert "Ursell number" in why and "15.8" in why
    c = case_from_dict(_train(T, 0.02, length=40.0, numerics="wavetank",
                              resolution={"level": "standard"}))
    assert T / 200 * 0.9 < c.time.dt <= T / 200
    c = case_from_dict(_train(T, 0.05, length=40.0, numerics="wavetank",
                              mesh={"kind": "structured", "nx": 400, "ny": 20},
                              particles={"spacing": 0.01}))
    h = math.sqrt(40.0 / 400 * 0.8333333333333334 / 20)
    assert 0.9 * 0.063 * math.sqrt(h / G) < c.time.dt <= 0.063 * math.sqrt(h / G)


def test_derived_values_in_case_toml_and_show(capsys, tmp_path):
    T = _period_of_kd(2.5)
    p = tmp_path / "deep.toml"
    p.write_text(f"""numerics = "wavetank"
[resolution]
level = "draft"
[domain]
length = 16.34
height = 0.7
[initial]
depth = 0.5
[boundaries]
top = "open"
[wavemaker]
motion = "regular"
height = 0.03
period = {T!r}
[time]
end = 5.0
[gauges]
reflection_array = true
""")
    c = load_case(p)
    text = case_to_toml(c)
    assert 'diagonal = "switching"  # derived: kd = 2.5 ≥ 2' in text
    assert "# derived: level 1: 40 cells per wavelength" in text
    assert "# derived: 1.5 wavelengths" in text
    # every derived key carries a comment
    for d in c.derived:
        assert any(line.split(" = ")[0].strip() == d.key.split(".")[-1]
                   and "# derived:" in line for line in text.splitlines()), d.key
    # the written case reads back to the same concrete case
    again = case_from_dict(tomllib.loads(text))
    assert again.model_dump() == c.model_dump() and again.derived == []
    # reflection arrays: 1 λ from the paddle, 0.1 and 0.25 λ on
    lam = 2 * math.pi * 0.5 / 2.5
    assert c.gauges.near_array == pytest.approx([lam, 1.1 * lam, 1.25 * lam], rel=1e-5)
    assert c.gauges.array[0] > c.gauges.near_array[-1] + lam
    assert c.gauges.array[-1] < 16.34 - c.absorption.length
    assert main(["show", str(p)]) == 0
    assert capsys.readouterr().out == text


def test_too_few_particles_per_triangle_refused_with_a_fix():
    with pytest.raises(CaseError, match=r"0\.5 particles per triangle.*spacing ≤ 0\.1768"):
        load_case(None, ["particles.spacing=0.5"])
    # two per triangle runs, with a warning in the notes and in case.toml
    c = load_case(None, ["particles.spacing=0.25"])
    assert c.notes and "fewer than 4" in c.notes[0]
    assert case_to_toml(c).startswith("# warning: particles.spacing = 0.25 seeds 2 particles")


def test_unworkable_resolution_and_arrays_refused():
    data = _standing(resolution={"level": 1.0})
    data["initial"] = {"depth": 5.0}                 # no wave at all
    del data["mesh"], data["particles"]
    with pytest.raises(CaseError, match=r"\[resolution\].*makes none"):
        case_from_dict(data)
    with pytest.raises(CaseError, match="resolution.level = 20"):
        case_from_dict(_train(1.6, 0.05, resolution={"level": 20.0}))
    short = _train(_period_of_kd(1.0), 0.05, length=8.0, numerics="wavetank",
                   resolution={"level": 1.0}, gauges={"reflection_array": True})
    with pytest.raises(CaseError, match="too short for two arrays"):
        case_from_dict(short)


def test_warns_on_a_short_damping_zone_and_few_rows_per_height():
    T = _period_of_kd(1.0)
    data = _train(T, 0.02, mesh={"kind": "structured", "nx": 400, "ny": 20},
                  particles={"spacing": 0.015}, absorption={"length": 1.0})
    notes = case_from_dict(data).notes
    assert any("shorter than a wavelength" in n for n in notes)
    assert any("particle rows per wave height" in n for n in notes)


def test_free_shift_train_warned_below_8_per_triangle():
    """The free shift feeds a wave train where few particles share a triangle (a closed
    basin, kd = 1: +10 to +14% energy per period at 6.4 per triangle, on the JONSWAP sea's
    cells and on regular_intermediate's): 6.4 per triangle is warned about, with the spacing
    for 10; 12 is not; the rule keeps its own count (6 per wave height at standard)."""
    T = _period_of_kd(1.0)
    mesh = {"kind": "structured", "nx": 553, "ny": 40}            # 0.0445 × 0.02 m cells
    tri = 24.6 / 553 * 0.02 / 2
    warned = case_from_dict(_train(T, 0.04, length=24.6, dom_height=0.8, mesh=mesh,
                                   particles={"spacing": 0.05 / 6})).notes
    fix = [n for n in warned if "with the free shift a wave train gains energy" in n]
    assert len(fix) == 1 and f"{math.sqrt(tri / 10):.4g}" in fix[0]
    quiet = case_from_dict(_train(T, 0.04, length=24.6, dom_height=0.8, mesh=mesh,
                                  particles={"spacing": math.sqrt(tri / 12)})).notes
    assert not any("with the free shift" in n for n in quiet)
    auto = case_from_dict(_train(T, 0.04, length=24.6, dom_height=0.8, numerics="wavetank",
                                 resolution={"level": "standard"}))
    assert auto.particles.spacing == pytest.approx(0.04 / 6, rel=1e-5)
    assert not any("with the free shift" in n for n in auto.notes)


@pytest.mark.parametrize("name, old", [
    ("standing_wave", {"particles": {"shift_time": 0.0},
                       "transfer": {"scheme": "pic_flip", "pic_fraction": 0.02,
                                    "weighting": "unweighted"},
                       "solver": {"projection_weighting": "volume", "project_gradient": True},
                       "time": {"step": "fixed", "dt": 0.001}}),
    ("solitary_flat_h020", {"particles": {"shift_time": 0.0},
                            "transfer": {"scheme": "pic_flip", "pic_fraction": 0.03,
                                         "weighting": "unweighted"},
                            "solver": {"projection_weighting": "volume",
                                       "project_gradient": True},
                            "time": {"step": "fixed", "dt": 0.001}}),
    ("solitary_flat_h035", {"particles": {"shift_time": 0.0},
                            "transfer": {"scheme": "pic_flip", "pic_fraction": 0.03,
                                         "weighting": "unweighted"},
                            "solver": {"projection_weighting": "volume",
                                       "project_gradient": True},
                            "time": {"step": "fixed", "dt": 0.001}}),
    ("solitary_bar", {"particles": {"shift_time": 0.0},
                      "transfer": {"scheme": "pic_flip", "pic_fraction": 0.03},
                      "solver": {"projection_weighting": "volume", "project_gradient": True},
                      "time": {"step": "fixed", "dt": 0.001}}),
])
def test_paper_cases_on_the_preset_are_the_cases_they_were(name, old):
    """The paper's cases use numerics = "paper" in place of their former explicit keys: the
    concrete case is the same as with those keys written out."""
    data = tomllib.loads((ROOT / "cases" / f"{name}.toml").read_text())
    assert data.pop("numerics") == "paper"
    for table, keys in old.items():
        assert not set(keys) & set(data.get(table, {}))    # the case no longer sets them
        data.setdefault(table, {}).update(keys)
    before = case_from_dict(data).model_dump()
    now = load_case(ROOT / "cases" / f"{name}.toml").model_dump()
    assert now.pop("numerics") == "paper" and before.pop("numerics") is None
    assert now == before


def test_run_header_prints_the_derived_values(capsys, tmp_path):
    """The run's header lists each derived value with its reason, and the run folder's
    case.toml carries the same as comments."""
    out = tmp_path / "run"
    rc = main(["run", "--out", str(out), "--no-progress", "--set", "numerics=\"paper\"",
               "--set", "time.end=0.01", "--set", "output.plots=false",
               "--set", "mesh.nx=10", "--set", "mesh.ny=5", "--set", "particles.spacing=0.25"])
    assert rc == 0
    err = capsys.readouterr().err
    assert "  derived: transfer.weighting = 'unweighted'  (numerics = \"paper\": the paper's " \
           "Eq. 5 as printed)" in err
    written = (out / "case.toml").read_text()
    assert 'weighting = "unweighted"  # derived: numerics = "paper"' in written
