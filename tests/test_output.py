"""Output: atomic writes, CSV series, ParaView VTU/PVD files, PNG plots."""
from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from wavetank.output import (
    CsvSeries,
    PvdSeries,
    atomic_write_json,
    atomic_write_text,
    plot_energy,
    plot_gauges,
    read_csv_header,
    read_csv_series,
    write_mesh_snapshot,
    write_particle_snapshot,
)


# ---------------------------------------------------------------- atomic files

def test_atomic_write_text_replaces_and_leaves_no_temp(tmp_path):
    p = tmp_path / "a.txt"
    atomic_write_text(p, "first")
    atomic_write_text(p, "second ✓")
    assert p.read_text(encoding="utf-8") == "second ✓"
    assert [f.name for f in tmp_path.iterdir()] == ["a.txt"]


def test_atomic_write_json_numpy_and_nan(tmp_path):
    p = tmp_path / "r.json"
    obj = {"a": np.float64(1.5), "n": np.int64(3), "arr": np.arange(3), "m": np.eye(2),
           "bad": float("nan"), "inf": np.inf, "nested": [np.float32(0.25), {"x": np.nan}],
           "flag": np.bool_(True)}
    atomic_write_json(p, obj)
    text = p.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert text.startswith("{\n  ")                       # indent=2
    back = json.loads(text)
    assert back == {"a": 1.5, "n": 3, "arr": [0, 1, 2], "m": [[1.0, 0.0], [0.0, 1.0]],
                    "bad": None, "inf": None, "nested": [0.25, {"x": None}], "flag": True}
    assert [f.name for f in tmp_path.iterdir()] == ["r.json"]


def test_atomic_write_json_failure_keeps_old_file_and_no_temp(tmp_path):
    p = tmp_path / "r.json"
    atomic_write_json(p, {"ok": 1})
    with pytest.raises(TypeError):
        atomic_write_json(p, {"bad": object()})
    assert json.loads(p.read_text()) == {"ok": 1}
    assert [f.name for f in tmp_path.iterdir()] == ["r.json"]


# ---------------------------------------------------------------- CSV series

def test_csv_round_trip_with_header_and_flush(tmp_path):
    p = tmp_path / "gauges.csv"
    cols = ["t", "g0", "g1"]
    rows = [[0.0, 0.1, -0.2], [0.05, 1.0 / 3.0, 2.0e-7], [0.1, -12345.678901234, 0.0]]
    s = CsvSeries(p, cols, header={"x_g0": 0.5, "x_g1": 10.0, "case": "standing"})
    for r in rows:
        s.append(r)
    # flushed: readable before close
    text = p.read_text()
    assert text.splitlines()[:3] == ["# x_g0: 0.5", "# x_g1: 10.0", "# case: standing"]
    assert text.splitlines()[3] == "t,g0,g1"
    c, data = read_csv_series(p)
    assert c == cols
    np.testing.assert_allclose(data, rows, rtol=1e-9)   # .10g
    # numpy / csv module agree (what pandas.read_csv(comment='#') would see)
    with open(p) as f:                                      # drop comment lines like pandas does
        body = [ln for ln in f if not ln.startswith("#")]
    g = np.genfromtxt(body, delimiter=",", names=True)
    assert list(g.dtype.names) == cols
    np.testing.assert_allclose(g["g0"], [r[1] for r in rows], rtol=1e-9)
    with open(p, newline="") as f:
        lines = [ln for ln in csv.reader(f) if not ln[0].startswith("#")]
    assert lines[0] == cols and len(lines) == 4
    s.close()
    s.close()                                               # idempotent
    assert s.closed
    assert read_csv_header(p) == {"x_g0": "0.5", "x_g1": "10.0", "case": "standing"}


def test_csv_context_manager_and_errors(tmp_path):
    p = tmp_path / "e.csv"
    with CsvSeries(p, ["t", "E"]) as s:
        s.append((0.0, 1.0))
        s.append(np.array([1.0, 0.5]))
        with pytest.raises(ValueError, match="2 values, expected 2|expected 2"):
            s.append([1.0, 2.0, 3.0])
    assert s.closed
    with pytest.raises(ValueError, match="closed"):
        s.append([2.0, 0.1])
    c, data = read_csv_series(p)
    assert c == ["t", "E"] and data.shape == (2, 2)
    with pytest.raises(ValueError, match="comma"):
        CsvSeries(tmp_path / "x.csv", ["a,b"])


def test_csv_partial_last_line_dropped(tmp_path):
    p = tmp_path / "k.csv"
    s = CsvSeries(p, ["t", "y"])
    s.append([0.0, 1.0])
    s.append([1.0, 2.0])
    s.close()
    with open(p, "a") as f:
        f.write("2.0,3.")                                   # killed mid-row
    c, data = read_csv_series(p)
    np.testing.assert_array_equal(data, [[0.0, 1.0], [1.0, 2.0]])


def test_csv_empty_series(tmp_path):
    p = tmp_path / "z.csv"
    with CsvSeries(p, ["t", "y"], header={"n": 0}):
        pass
    c, data = read_csv_series(p)
    assert c == ["t", "y"] and data.shape == (0, 2)


# ---------------------------------------------------------------- VTU / PVD

def _square_mesh():
    nodes = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    return nodes, tri


def _pvd_entries(path):
    root = ET.parse(path).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def test_mesh_snapshots_round_trip_and_pvd(tmp_path):
    nodes, tri = _square_mesh()
    series = PvdSeries(tmp_path / "vtk", "mesh")
    times = [0.0, 0.125, 0.3]
    for k, t in enumerate(times):
        p = np.arange(4, dtype=float) * (k + 1)
        u = np.array([[1.0, 2.0], [3.0, -4.0]]) * (k + 1)
        rho = np.array([1000.0, 1.2])
        out = write_mesh_snapshot(series, t, nodes, tri, p, u, rho)
        assert out.name == f"mesh_{k:05d}.vtu"
    folder = tmp_path / "vtk"
    assert sorted(f.name for f in folder.iterdir()) == \
        ["mesh.pvd", "mesh_00000.vtu", "mesh_00001.vtu", "mesh_00002.vtu"]      # no temp files left
    entries = _pvd_entries(folder / "mesh.pvd")
    assert entries == [(t, f"mesh_{k:05d}.vtu") for k, t in enumerate(times)]
    m = meshio.read(folder / "mesh_00002.vtu")
    np.testing.assert_array_equal(m.points, np.c_[nodes, np.zeros(4)])
    np.testing.assert_array_equal(m.cells_dict["triangle"], tri)
    np.testing.assert_array_equal(m.point_data["pressure"], np.arange(4) * 3.0)
    vel = m.cell_data["velocity"][0]
    assert vel.shape == (2, 3)
    np.testing.assert_array_equal(vel, np.array([[3.0, 6.0, 0.0], [9.0, -12.0, 0.0]]))
    np.testing.assert_array_equal(m.cell_data["density"][0], [1000.0, 1.2])


def test_particle_snapshot_stride_float32(tmp_path):
    rng = np.random.default_rng(0)
    n = 101
    pos = rng.random((n, 2))
    vel = rng.standard_normal((n, 2))
    phase = (pos[:, 1] > 0.5).astype(np.int8)
    series = PvdSeries(tmp_path, "particles")
    write_particle_snapshot(series, 0.0, pos, vel, phase)
    write_particle_snapshot(series, 0.5, pos, vel, phase, stride=10)
    m0 = meshio.read(tmp_path / "particles_00000.vtu")
    assert m0.points.shape == (n, 3) and m0.points.dtype == np.float32
    m = meshio.read(tmp_path / "particles_00001.vtu")
    sel = slice(None, None, 10)
    assert m.points.shape == (11, 3)
    np.testing.assert_array_equal(m.points[:, :2], pos[sel].astype(np.float32))
    np.testing.assert_array_equal(m.points[:, 2], 0.0)
    assert m.point_data["velocity"].dtype == np.float32
    np.testing.assert_array_equal(m.point_data["velocity"][:, :2], vel[sel].astype(np.float32))
    np.testing.assert_array_equal(m.point_data["phase"], phase[sel])
    np.testing.assert_array_equal(m.cells_dict["vertex"].ravel(), np.arange(11))
    assert _pvd_entries(tmp_path / "particles.pvd") == [(0.0, "particles_00000.vtu"),
                                                         (0.5, "particles_00001.vtu")]
    with pytest.raises(ValueError, match="stride"):
        write_particle_snapshot(series, 1.0, pos, vel, phase, stride=0)


def test_pvd_write_errors(tmp_path):
    nodes, tri = _square_mesh()
    s = PvdSeries(tmp_path, "m")
    with pytest.raises(ValueError, match="rows for 4 points"):
        s.write(0.0, nodes, [("triangle", tri)], point_data={"p": np.zeros(3)})
    with pytest.raises(ValueError, match="rows for 2 triangle cells"):
        s.write(0.0, nodes, [("triangle", tri)], cell_data={"rho": np.zeros(5)})
    s.write(1.0, nodes, [("triangle", tri)])
    with pytest.raises(ValueError, match="before the previous"):
        s.write(0.5, nodes, [("triangle", tri)])
    assert sorted(f.name for f in tmp_path.iterdir()) == ["m.pvd", "m_00000.vtu"]
    with pytest.raises(ValueError, match="plain file stem"):
        PvdSeries(tmp_path, "a/b")


# ---------------------------------------------------------------- plots

PNG = b"\x89PNG\r\n\x1a\n"


def test_plot_gauges_png(tmp_path):
    t = np.linspace(0.0, 10.0, 201)
    eta = {"x=0.5": 0.1 * np.cos(t), "x=10": -0.1 * np.cos(t)}
    theory = {"x=0.5": 0.1 * np.cos(1.01 * t)}
    out = plot_gauges(t, eta, theory, tmp_path / "g.png", title="standing wave")
    assert out.read_bytes().startswith(PNG)
    plot_gauges(t, {"g": np.sin(t)}, None, tmp_path / "g1.png")
    assert (tmp_path / "g1.png").read_bytes().startswith(PNG)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["g.png", "g1.png"]
    with pytest.raises(ValueError, match="unknown gauge"):
        plot_gauges(t, eta, {"nope": t}, tmp_path / "x.png")
    with pytest.raises(ValueError, match="shape"):
        plot_gauges(t, {"g": t[:-1]}, None, tmp_path / "x.png")


def test_plot_energy_png(tmp_path):
    t = np.linspace(0.0, 10.0, 101)
    ep = 2.0 * np.cos(t) ** 2
    ek = 2.0 * np.sin(t) ** 2
    out = plot_energy(t, ek, ep, tmp_path / "e.png", title="energy")
    assert out.read_bytes().startswith(PNG)
    with pytest.raises(ValueError, match="initial potential energy"):
        plot_energy(t, ek, np.zeros_like(t), tmp_path / "x.png")
