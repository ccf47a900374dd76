"""Issue #6, item 1: every way a case can be wrong gives one clear message, exit status 2 and
no traceback, from ``wavetank run CASE``.

Each test writes a small case (a 4 × 2 mesh, a 0.02 s run) with one thing wrong, calls
``wavetank.cli.main`` in-process and checks: status 2, stderr starts with ``wavetank: ``, it
names the key and the bad value (and, where the message has one, the fix), no ``Traceback``,
and nothing was written to the output folder. Everything here fails before the first step.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest
import tomli_w

from wavetank.cli import main

BASE = {
    "domain": {"length": 2.0, "height": 1.0},
    "mesh": {"nx": 4, "ny": 2},
    "initial": {"depth": 0.5},
    "particles": {"spacing": 0.25},
    "time": {"step": "fixed", "dt": 0.01, "end": 0.02},
    "output": {"plots": False, "progress": False},
}


def case(**changes) -> dict:
    """BASE with dotted-key changes; a value of ``None`` deletes the key (or table)."""
    d = copy.deepcopy(BASE)
    for path, value in changes.items():
        *head, last = path.split("__")
        node = d
        for k in head:
            node = node.setdefault(k, {})
        if value is None:
            node.pop(last, None)
        else:
            node[last] = value
    return d


OPEN_TOP = {"boundaries__top": "open"}


def run(tmp_path, capsys, data: dict | None = None, *args, text: str | None = None,
        out=None, file="case.toml"):
    path = tmp_path / file
    if text is not None:
        path.write_text(text)
    elif data is not None:
        path.write_text(tomli_w.dumps(data))
    out = tmp_path / "out" if out is None else out
    rc = main(["run", str(path), "--out", str(out), "--no-progress", *args])
    cap = capsys.readouterr()
    return rc, cap.err, out


def assert_bad(result, *must, started=False):
    rc, err, out = result
    assert rc == 2, (rc, err)
    assert "Traceback" not in err, err
    assert err.startswith("wavetank: "), err
    for s in must:
        assert s in err, f"{s!r} not in:\n{err}"
    if not started:
        assert not out.exists(), "a bad case must not create its output folder"
    return err


def test_the_base_case_is_good(tmp_path, capsys):
    # the reference the other tests break one thing in: it runs (2 steps of a 16-cell tank)
    rc, err, out = run(tmp_path, capsys, case())
    assert rc == 0, err
    assert (out / "summary.json").is_file()


# ---------------------------------------------------------------- the TOML itself

def test_case_file_does_not_exist(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, None, file="nope.toml"), "nope.toml", "does not exist",
               "check the path")


def test_case_file_is_a_folder(tmp_path, capsys):
    (tmp_path / "cases").mkdir()
    assert_bad(run(tmp_path, capsys, None, file="cases"), "cases", "is a folder")


def test_case_file_is_not_text(tmp_path, capsys):
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00[domain]")
    assert_bad(run(tmp_path, capsys, None, file="bin.toml"), "bin.toml", "not a text file")


def test_broken_toml(tmp_path, capsys):
    text = tomli_w.dumps(case()).replace("[mesh]", "[mesh", 1)
    assert_bad(run(tmp_path, capsys, text=text), "case.toml", "not valid TOML", "line")


# ---------------------------------------------------------------- keys and types

def test_unknown_top_level_table(tmp_path, capsys):
    err = assert_bad(run(tmp_path, capsys, case(turbulence__model="k-eps")),
                     "unknown table [turbulence]", "k-eps", "remove it")
    assert "domain" in err                          # the tables it could have meant


def test_unknown_key_in_a_table(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(mesh__nxx=3)), "unknown key 'mesh.nxx'", "(value 3)",
               "did you mean 'mesh.nx'?")


def test_string_for_a_number(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(domain__length="twenty")), "domain.length",
               "'twenty'", "expected a number", "without quotes")


def test_float_for_an_int(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(mesh__nx=4.5)), "mesh.nx = 4.5",
               "expected a whole number", "4 or 5")


def test_value_where_a_table_belongs(tmp_path, capsys):
    d = case()
    d["mesh"] = 3
    assert_bad(run(tmp_path, capsys, d), "mesh = 3", "expected a table [mesh]")


def test_bad_choice(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(initial__surface="square")), "initial.surface",
               "'square'", "'flat' or 'cosine'")


@pytest.mark.parametrize("table,keys", [("domain", "length, height"), ("time", "end"),
                                        ("initial", "depth"), ("particles", "spacing")])
def test_missing_required_table(tmp_path, capsys, table, keys):
    assert_bad(run(tmp_path, capsys, case(**{table: None})),
               f"missing required table [{table}]", f"add it with {keys}")


def test_missing_required_key(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(domain__length=None)),
               "missing required key 'domain.length'", "add it to [domain]")


def test_structured_mesh_without_nx(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(mesh__nx=None)), "missing required key 'mesh.nx'",
               "mesh.kind = 'structured' needs mesh.nx")


# ---------------------------------------------------------------- sizes

@pytest.mark.parametrize("key,value", [
    ("domain__length", -2.0), ("domain__length", 0.0), ("domain__height", -1.0),
    ("mesh__nx", 0), ("mesh__ny", -2), ("particles__spacing", 0.0),
    ("particles__spacing", -0.1), ("time__dt", 0.0), ("time__dt", -0.01), ("time__end", 0.0),
    ("time__end", -1.0), ("initial__depth", -0.5)])
def test_zero_or_negative_size(tmp_path, capsys, key, value):
    name = key.replace("__", ".")
    assert_bad(run(tmp_path, capsys, case(**{key: value})), f"{name} = {value!r}",
               "must be greater than 0")


def test_infinite_size(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, None, "--set", "domain.length=inf",
                   text=tomli_w.dumps(case())), "domain.length", "inf")


def test_particles_coarser_than_cells(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(particles__spacing=0.6)), "particles.spacing = 0.6",
               "coarser than the cells", "use spacing ≤ 0.5")


# ---------------------------------------------------------------- geometry

def test_depth_above_the_domain(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(initial__depth=1.5)), "initial.depth = 1.5",
               "domain.height = 1.0", "lower the depth")


def test_cosine_crest_above_the_top(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(initial__surface="cosine", initial__amplitude=0.6)),
               "initial.amplitude = 0.6", "crest", "above the domain top", "smaller amplitude")


def test_cosine_trough_below_the_bed(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(initial__depth=0.3, initial__surface="cosine",
                                          initial__amplitude=0.4)),
               "initial.amplitude = 0.4", "trough", "reaches the bed", "amplitude < depth")


@pytest.mark.parametrize("x", [-0.1, 2.5])
def test_gauge_outside_the_flume(tmp_path, capsys, x):
    assert_bad(run(tmp_path, capsys, case(gauges__x=[1.0, x])), f"gauges.x[1] = {x}",
               "outside the flume [0, 2.0]", "move the gauge")


def test_pressure_reference_outside(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(boundaries__pressure_reference=[1.0, 3.0])),
               "boundaries.pressure_reference = [1.0, 3.0]", "outside the domain")


# ---------------------------------------------------------------- time

def test_end_before_start(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(time__start=1.0, time__end=0.5)), "time.end = 0.5",
               "time.start = 1.0", "set time.end > time.start")


def test_dt_longer_than_the_run(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(time__dt=0.05)), "time.dt = 0.05", "longer than the run")


@pytest.mark.parametrize("t", [0.5, -1.0])
def test_profile_time_outside_the_run(tmp_path, capsys, t):
    assert_bad(run(tmp_path, capsys, case(output__profile_times=[0.01, t])),
               f"output.profile_times[1] = {t}", "outside the run [0.0, 0.02]")


def test_fixed_step_without_dt(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(time__dt=None)), "time.step = 'fixed' needs time.dt")


# ---------------------------------------------------------------- wavemaker

def test_wavemaker_with_a_wall_top(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(wavemaker__motion="sinusoid",
                                          wavemaker__amplitude=0.05, wavemaker__period=1.0)),
               "boundaries.top = 'open'", "got boundaries.top = 'wall'")


@pytest.mark.parametrize("motion,given,needs", [
    ("sinusoid", {"amplitude": 0.05}, "period"), ("sinusoid", {"period": 1.0}, "amplitude"),
    ("solitary", {}, "height"), ("csv", {}, "file")])
def test_wavemaker_motion_missing_its_parameter(tmp_path, capsys, motion, given, needs):
    d = case(**OPEN_TOP, wavemaker__motion=motion,
             **{f"wavemaker__{k}": v for k, v in given.items()})
    assert_bad(run(tmp_path, capsys, d), f"wavemaker.motion = '{motion}' needs wavemaker.{needs}",
               "add it to [wavemaker]")


def test_unknown_wavemaker_motion(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(**OPEN_TOP, wavemaker__motion="flap")),
               "wavemaker.motion", "'flap'")


def test_piston_stroke_longer_than_the_flume_sinusoid(tmp_path, capsys):
    # A = 5 m in a 2 m flume: by t = T/4 the piston would be through the far wall
    d = case(**OPEN_TOP, time__end=0.5, wavemaker__motion="sinusoid", wavemaker__amplitude=5.0,
             wavemaker__period=1.0)
    assert_bad(run(tmp_path, capsys, d), "cannot set up the case", "the piston reaches X = 5 m",
               "flume length 2 m", "domain.length", "shorter stroke", "[wavemaker]")


def test_piston_stroke_longer_than_the_flume_solitary(tmp_path, capsys):
    # H/d = 0.7 is a legal solitary wave, but its stroke √(16 H d / 3) ≈ 0.97 m does not fit
    # into a 1 m flume
    d = case(**OPEN_TOP, domain__length=1.0, particles__spacing=0.25, time__end=10.0,
             wavemaker__motion="solitary", wavemaker__height=0.35)
    assert_bad(run(tmp_path, capsys, d), "cannot set up the case", "the piston reaches X = 0.9",
               "flume length 1 m", "shorter stroke")


def test_solitary_wave_beyond_breaking(tmp_path, capsys):
    d = case(**OPEN_TOP, wavemaker__motion="solitary", wavemaker__height=0.45)
    assert_bad(run(tmp_path, capsys, d), "wavemaker.height = 0.45", "initial.depth = 0.5",
               "use wavemaker.height ≤ 0.39")


def test_csv_wavemaker_file_missing(tmp_path, capsys):
    d = case(**OPEN_TOP, wavemaker__motion="csv", wavemaker__file="paddle.csv")
    assert_bad(run(tmp_path, capsys, d), "wavemaker.file = 'paddle.csv'",
               "no such paddle record file", str(tmp_path / "paddle.csv"), "check the path")


@pytest.mark.parametrize("body,must", [
    ("t,X\n0,0\n0.1,abc\n", ["line 3", "expected two numbers t, X", "'0.1,abc'"]),
    ("0,0\n0.1,0.01,7\n", ["line 2", "expected two columns t, X, got 3", "'0.1,0.01,7'"]),
    ("0,0\n0.2,0.01\n0.1,0.02\n", ["line 3", "t = 0.1 s is not greater than t = 0.2 s",
                                   "strictly increasing"]),
    ("t,X\n0,0\n", ["needs at least 2 (t, X) rows", "found 1"]),
    ("0,0\n0.1,nan\n", ["line 2", "must be finite", "'0.1,nan'"]),
])
def test_csv_wavemaker_file_malformed(tmp_path, capsys, body, must):
    (tmp_path / "paddle.csv").write_text(body)
    d = case(**OPEN_TOP, wavemaker__motion="csv", wavemaker__file="paddle.csv")
    assert_bad(run(tmp_path, capsys, d), "cannot set up the case", "paddle.csv", *must)


def test_csv_wavemaker_file_not_text(tmp_path, capsys):
    (tmp_path / "paddle.csv").write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    d = case(**OPEN_TOP, wavemaker__motion="csv", wavemaker__file="paddle.csv")
    assert_bad(run(tmp_path, capsys, d), "paddle.csv", "not a text file", "wavemaker.file")


# ---------------------------------------------------------------- reseeding

@pytest.mark.parametrize("lo,hi", [(4, 4), (10, 5)])
def test_reseed_max_not_above_min(tmp_path, capsys, lo, hi):
    assert_bad(run(tmp_path, capsys, case(reseed__min_per_cell=lo, reseed__max_per_cell=hi)),
               f"reseed.max_per_cell = {hi}", f"reseed.min_per_cell = {lo}", "must exceed")


# ---------------------------------------------------------------- mesh files

def msh(path, cell_type, cells, points):
    meshio = pytest.importorskip("meshio")
    pts = np.column_stack([np.asarray(points, float), np.zeros(len(points))])
    tags = [np.zeros(len(cells), dtype=int)]
    meshio.write(path, meshio.Mesh(pts, [(cell_type, np.asarray(cells))],
                                   cell_data={"gmsh:physical": tags, "gmsh:geometrical": tags}),
                 file_format="gmsh22", binary=False)


def test_mesh_file_missing(tmp_path, capsys):
    d = case(mesh={"kind": "file", "file": "flume.msh"})
    assert_bad(run(tmp_path, capsys, d), "mesh.file = 'flume.msh'", "no such mesh file",
               str(tmp_path / "flume.msh"), "check the path")


def test_mesh_file_of_quads(tmp_path, capsys):
    msh(tmp_path / "quads.msh", "quad", [[0, 1, 2, 3]], [[0, 0], [2, 0], [2, 1], [0, 1]])
    d = case(mesh={"kind": "file", "file": "quads.msh"})
    assert_bad(run(tmp_path, capsys, d), "cannot set up the case", "mesh.file = '",
               "quads.msh", "has quad cells", "triangles only")


def test_mesh_file_not_a_mesh(tmp_path, capsys):
    (tmp_path / "junk.msh").write_text("hello\n")
    d = case(mesh={"kind": "file", "file": "junk.msh"})
    err = assert_bad(run(tmp_path, capsys, d), "cannot set up the case", "junk.msh",
                     "cannot be read as a mesh", "gmsh")
    assert err.count("\n") <= 2                    # meshio's own chatter is kept out


def test_mesh_file_that_does_not_fill_the_domain(tmp_path, capsys):
    msh(tmp_path / "m.msh", "triangle", [[0, 1, 2], [0, 2, 3]],
        [[0, 0], [3, 0], [3, 1], [0, 1]])
    d = case(mesh={"kind": "file", "file": "m.msh"})
    assert_bad(run(tmp_path, capsys, d), "mesh.file = '", "spans [0, 3] × [0, 1]",
               "set domain.length = 3")


def test_particles_coarser_than_the_file_mesh(tmp_path, capsys):
    msh(tmp_path / "m.msh", "triangle", [[0, 1, 2], [0, 2, 3]],
        [[0, 0], [2, 0], [2, 1], [0, 1]])
    d = case(mesh={"kind": "file", "file": "m.msh"}, particles__spacing=1.5)
    assert_bad(run(tmp_path, capsys, d), "particles.spacing = 1.5",
               "coarser than the smallest cell", "use spacing ≤ 1")


def test_mesh_file_given_for_a_structured_mesh(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(mesh__file="m.msh")), "mesh.file = 'm.msh'",
               "only read with mesh.kind = 'file'")


# ---------------------------------------------------------------- the command line

def test_output_folder_under_a_file(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    target = blocker / "out"
    assert_bad(run(tmp_path, capsys, case(), out=target), str(target), "cannot be written",
               "--out")
    assert blocker.read_text() == "not a folder"


def test_set_without_equals(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(), "--set", "time.end"), "--set 'time.end'",
               "expected KEY=VALUE")


def test_set_unknown_key(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(), "--set", "time.ennd=3"), "unknown key 'time.ennd'",
               "(value 3)", "did you mean 'time.end'?")


def test_set_bad_value(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(), "--set", "mesh.nx=many"), "mesh.nx = 'many'",
               "expected a whole number")


def test_set_into_a_value(tmp_path, capsys):
    assert_bad(run(tmp_path, capsys, case(), "--set", "domain.length.x=1"),
               "'length' is a value, not a table")


def test_unknown_option(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", "--bogus"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "--bogus" in err and "Traceback" not in err
