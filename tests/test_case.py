"""Case files: the paper's Table 1 case, validation messages, ``--set`` overrides, round trips."""
from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import pytest

from wavetank.case import (
    Case,
    CaseError,
    apply_overrides,
    case_from_dict,
    case_to_toml,
    load_case,
    parse_override,
)
from wavetank.particles.seeding import lattice_positions

ROOT = Path(__file__).resolve().parents[1]
STANDING_WAVE = ROOT / "cases" / "standing_wave.toml"


def default_data() -> dict:
    return tomllib.loads(resources.files("wavetank").joinpath("default_case.toml").read_text())


# ---------------------------------------------------------------- Table 1

def test_standing_wave_case_has_table_1_values():
    c = load_case(STANDING_WAVE)
    assert (c.domain.length, c.domain.height) == (20.0, 10.0)
    assert (c.mesh.nx, c.mesh.ny) == (80, 40)
    assert c.mesh.kind == "structured"
    assert c.particles.spacing == 0.02
    assert c.transfer.scheme == "pic_flip" and c.transfer.pic_fraction == 0.02
    assert c.time.dt == 0.001 and c.time.end == 15.0 and c.time.start == 0.0
    assert c.initial.depth == 5.0 and c.initial.surface == "cosine"
    assert c.initial.amplitude == 0.5 and c.initial.wavelength == 20.0
    assert (c.fluid.rho_water, c.fluid.rho_air, c.fluid.gravity) == (1000.0, 1.0, 9.81)
    assert c.boundaries.top == "wall"
    assert c.solver.project_gradient is True
    assert c.cell_size == (0.25, 0.25)
    # 15 000 steps, as the case file's header says
    assert round((c.time.end - c.time.start) / c.time.dt) == 15_000


def test_standing_wave_seeds_half_a_million_particles():
    c = load_case(STANDING_WAVE)
    n = round(c.domain.length / c.particles.spacing) * round(c.domain.height / c.particles.spacing)
    assert n == 1000 * 500 == 500_000
    pos, area = lattice_positions(c.domain.length, c.domain.height, c.particles.spacing)
    assert pos.shape == (500_000, 2)
    assert area == pytest.approx(0.02 ** 2, rel=1e-12)


def test_default_case_loads_and_fills_defaults():
    c = load_case()
    assert isinstance(c, Case)
    assert (c.mesh.nx, c.mesh.ny, c.particles.spacing, c.time.dt) == (40, 20, 0.05, 0.005)
    assert c.transfer.weighting == "mass"              # the built-in case uses the better fit
    assert c.run.threads is None and c.mesh.diagonal == "right"
    with pytest.raises(Exception):
        c.time.dt = 1.0                                # frozen


# ---------------------------------------------------------------- bad input

def set_(path: str, value):
    def mutate(d):
        node = d
        *head, last = path.split(".")
        for k in head:
            node = node.setdefault(k, {})
        node[last] = value
    return mutate


def delete(path: str):
    def mutate(d):
        node = d
        *head, last = path.split(".")
        for k in head:
            node = node[k]
        del node[last]
    return mutate


def both(*fs):
    def mutate(d):
        for f in fs:
            f(d)
    return mutate


# (id, mutation of the default case's dict, strings the message must contain: the key and the
# bad value as the user wrote it)
BAD_DICTS = [
    ("unknown_table", set_("turbulence", {"model": "k-eps"}), ["turbulence", "k-eps"]),
    ("unknown_key", set_("mesh.nxx", 40), ["mesh.nxx", "40"]),
    ("string_for_nx", set_("mesh.nx", "forty"), ["mesh.nx", "'forty'"]),
    ("float_for_nx", set_("mesh.nx", 40.5), ["mesh.nx", "40.5"]),
    ("table_is_value", set_("mesh", 3), ["mesh", "3"]),
    ("negative_depth", set_("initial.depth", -5.0), ["initial.depth", "-5.0"]),
    ("zero_nx", set_("mesh.nx", 0), ["mesh.nx", "0"]),
    ("pic_fraction_above_one", set_("transfer.pic_fraction", 1.5),
     ["transfer.pic_fraction", "1.5"]),
    ("pic_fraction_negative", set_("transfer.pic_fraction", -0.1),
     ["transfer.pic_fraction", "-0.1"]),
    ("depth_at_top", set_("initial.depth", 10.0), ["initial.depth", "10.0", "domain.height"]),
    ("crest_above_domain", set_("initial.amplitude", 5.5), ["initial.amplitude", "5.5"]),
    ("trough_below_bed", both(set_("domain.height", 20.0), set_("initial.amplitude", 5.0)),
     ["initial.amplitude", "5.0"]),
    ("spacing_coarser_than_cells", set_("particles.spacing", 0.6), ["particles.spacing", "0.6"]),
    ("gauge_outside", set_("gauges.x", [1.0, 25.0]), ["gauges.x", "25.0"]),
    ("dt_longer_than_run", both(set_("time.dt", 0.5), set_("time.end", 0.2)),
     ["time.dt", "0.5"]),
    ("end_not_after_start", both(set_("time.start", 3.0), set_("time.end", 2.0)),
     ["time.end", "2.0", "time.start", "3.0"]),
    ("end_equals_start", both(set_("time.start", 2.0), set_("time.end", 2.0)),
     ["time.end", "2.0"]),
    ("zero_dt", set_("time.dt", 0.0), ["time.dt", "0.0"]),
    ("missing_mesh_table", delete("mesh"), ["mesh", "missing"]),
    ("missing_domain_length", delete("domain.length"), ["domain.length", "missing"]),
    ("bad_surface_enum", set_("initial.surface", "square"), ["initial.surface", "'square'"]),
    ("bad_weighting_enum", set_("transfer.weighting", "heavy"), ["transfer.weighting", "'heavy'"]),
    ("bad_top_enum", set_("boundaries.top", "lid"), ["boundaries.top", "'lid'"]),
    ("pressure_reference_outside", set_("boundaries.pressure_reference", [30.0, 1.0]),
     ["boundaries.pressure_reference", "30.0"]),
    ("zero_particle_stride", set_("output.particle_stride", 0), ["output.particle_stride", "0"]),
]


@pytest.mark.parametrize("mutate,must", [b[1:] for b in BAD_DICTS], ids=[b[0] for b in BAD_DICTS])
def test_bad_case_dict_raises_case_error_naming_key_and_value(mutate, must):
    d = default_data()
    mutate(d)
    with pytest.raises(CaseError) as info:
        case_from_dict(d, "<test>")
    msg = str(info.value)
    for s in must:
        assert s in msg, f"{s!r} not in message:\n{msg}"


def test_bad_case_file_reports_every_error_and_the_file(tmp_path):
    d = default_data()
    d["mesh"]["nx"] = 0
    d["fluid"]["rho_air"] = -1.0
    import tomli_w
    p = tmp_path / "bad.toml"
    p.write_text(tomli_w.dumps(d))
    with pytest.raises(CaseError) as info:
        load_case(p)
    msg = str(info.value)
    assert "bad.toml" in msg
    assert "mesh.nx = 0" in msg and "fluid.rho_air = -1.0" in msg


def test_invalid_toml_syntax(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("[domain]\nlength = 20.0\n[mesh\nnx = 3\n")
    with pytest.raises(CaseError) as info:
        load_case(p)
    msg = str(info.value)
    assert "broken.toml" in msg and "not valid TOML" in msg
    assert "line 3" in msg                                   # where the syntax error is


def test_nonexistent_file(tmp_path):
    p = tmp_path / "nowhere" / "case.toml"
    with pytest.raises(CaseError) as info:
        load_case(p)
    assert str(p) in str(info.value) and "does not exist" in str(info.value)


@pytest.mark.parametrize("item,must", [
    ("time.end", ["time.end", "KEY=VALUE"]),
    ("=3", ["'=3'", "key"]),
    ("domain.length.x=1", ["domain.length.x=1", "'length' is a value"]),
])
def test_bad_override_syntax(item, must):
    with pytest.raises(CaseError) as info:
        load_case(None, [item])
    for s in must:
        assert s in str(info.value), str(info.value)


def test_bad_override_value_names_the_key():
    with pytest.raises(CaseError) as info:
        load_case(STANDING_WAVE, ["mesh.nx=-3"])
    assert "mesh.nx = -3" in str(info.value)
    assert "standing_wave.toml" in str(info.value)


@pytest.mark.parametrize("item", ["time.end=inf", "domain.length=inf"])
def test_infinite_values_are_rejected(item):
    with pytest.raises(CaseError, match=item.split("=")[0]):
        load_case(None, [item])


@pytest.mark.parametrize("item", ["mesh.nx=true", 'mesh.nx="8"', "fluid.gravity=true"])
def test_wrong_toml_types_are_not_coerced(item):
    with pytest.raises(CaseError):
        load_case(None, [item, "particles.spacing=0.01"])


# ---------------------------------------------------------------- overrides

def test_override_float():
    c = load_case(None, ["time.end=2"])
    assert c.time.end == 2.0 and isinstance(c.time.end, float)


def test_override_bare_word_is_a_string():
    c = load_case(None, ["transfer.weighting=mass"])
    assert c.transfer.weighting == "mass"


def test_override_kinds_of_values():
    c = load_case(None, ["gauges.x=[1, 2.5]", "output.plots=false", "run.name=my run",
                         "boundaries.pressure_reference=[1.0, 9.0]", "mesh.nx=80"])
    assert c.gauges.x == [1.0, 2.5]
    assert c.output.plots is False
    assert c.run.name == "my run"
    assert c.boundaries.pressure_reference == [1.0, 9.0]
    assert c.mesh.nx == 80
    # later overrides win
    assert load_case(None, ["time.end=2", "time.end=3"]).time.end == 3.0


def test_parse_override():
    assert parse_override("time.end=2") == (["time", "end"], 2)
    assert parse_override(" run.name = 'a=b' ") == (["run", "name"], "a=b")
    assert parse_override("transfer.weighting=mass") == (["transfer", "weighting"], "mass")


def test_apply_overrides_does_not_touch_its_input():
    d = default_data()
    before = tomllib.loads(resources.files("wavetank").joinpath("default_case.toml").read_text())
    out = apply_overrides(d, ["time.end=2", "gauges.x=[1.0]", "newtable.k=1"])
    assert d == before
    assert out["time"]["end"] == 2 and out["gauges"]["x"] == [1.0] and out["newtable"] == {"k": 1}


# ---------------------------------------------------------------- round trip

@pytest.mark.parametrize("source,overrides", [
    (None, []),
    (STANDING_WAVE, []),
    (None, ["boundaries.pressure_reference=[1.0, 9.0]", "gauges.width=0.3", "run.threads=2",
            "boundaries.top=\"open\"", "transfer.weighting=mass", "mesh.diagonal=alternate",
            "initial.wavelength=13.5", "time.start=1.5"]),
])
def test_case_to_toml_round_trip(tmp_path, source, overrides):
    c = load_case(source, overrides)
    text = case_to_toml(c)
    assert case_from_dict(tomllib.loads(text)) == c
    p = tmp_path / "case.toml"
    p.write_text(text)
    c2 = load_case(p)
    assert c2 == c
    assert case_to_toml(c2) == text                     # a fixed point


def test_round_trip_keeps_outputs_switched_off():
    d = default_data()
    d["output"]["fields_interval"] = 0.0          # 0 switches the mesh snapshots off
    c = case_from_dict(d)
    assert c.output.fields_interval == 0.0
    assert case_from_dict(tomllib.loads(case_to_toml(c))) == c


@pytest.mark.parametrize("path", sorted((ROOT / "cases").glob("*.toml")), ids=lambda p: p.stem)
def test_every_shipped_case_loads_and_is_named_after_its_file(path):
    """The cases are what users copy: each must validate as it stands, run under its own name
    (its outputs go to runs/<name>), and keep its gauges inside the flume."""
    case = load_case(path, [])
    assert case.run.name == path.stem
    assert all(0.0 <= x <= case.domain.length for x in case.gauges.x)
