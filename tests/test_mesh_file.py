"""``mesh.kind = "file"``: a triangle mesh read with meshio (``wavetank.mesh.read_mesh``).

The structured mesh is written to gmsh 2.2 ``.msh`` (with and without physical line groups),
read back, and compared with ``rectangle_mesh``: the same nodes, the same triangles, the same
boundary tag on every boundary edge.
"""
from __future__ import annotations

import tomllib

import numpy as np
import pytest
import tomli_w

meshio = pytest.importorskip("meshio")

from wavetank.build import build_mesh, build_model  # noqa: E402
from wavetank.case import CaseError, case_from_dict, case_to_toml, load_case  # noqa: E402
from wavetank.mesh import MeshError, TriangleMesh, read_mesh, rectangle_mesh  # noqa: E402

L, H = 2.0, 1.0
NAMES = ("bed", "right", "top", "left")


def write_msh(mesh: TriangleMesh, path, groups: bool = True, tags=None, fmt="gmsh22"):
    """The mesh as gmsh .msh: triangles (physical surface 10 'water' when ``groups``) and, when
    ``groups``, its boundary edges as line cells in physical groups bed/right/top/left (``tags``:
    an edge → name index array to use instead of the mesh's own)."""
    pts = np.column_stack([mesh.nodes, np.zeros(mesh.n_nodes)])
    tags = mesh.boundary_edge_tags if tags is None else np.asarray(tags)
    cells = [("triangle", mesh.triangles)]
    if groups:
        cells.insert(0, ("line", mesh.boundary_edges))
        phys = [tags + 1, np.full(mesh.n_cells, 10)]
        field = {n: np.array([i + 1, 1]) for i, n in enumerate(NAMES)}
        field["water"] = np.array([10, 2])
    else:
        phys = [np.zeros(mesh.n_cells, dtype=int)]
        field = {}
    m = meshio.Mesh(pts, cells, cell_data={"gmsh:physical": phys, "gmsh:geometrical": phys},
                    field_data=field)
    meshio.write(path, m, file_format=fmt, binary=False)
    return path


def edge_tags(mesh: TriangleMesh) -> dict[tuple[int, int], str]:
    return {(min(a, b), max(a, b)): mesh.boundary_names[t]
            for (a, b), t in zip(mesh.boundary_edges.tolist(), mesh.boundary_edge_tags.tolist())}


@pytest.mark.parametrize("diagonal", ["right", "left", "alternate", "crossed"])
@pytest.mark.parametrize("groups", [True, False], ids=["groups", "geometry"])
def test_read_back_a_structured_mesh(tmp_path, diagonal, groups):
    ref = rectangle_mesh(L, H, 5, 3, diagonal)
    got = read_mesh(write_msh(ref, tmp_path / "m.msh", groups=groups))
    np.testing.assert_array_equal(got.nodes, ref.nodes)
    np.testing.assert_array_equal(got.triangles, ref.triangles)   # already counter-clockwise
    assert got.boundary_names == ref.boundary_names == NAMES
    assert edge_tags(got) == edge_tags(ref)
    assert len(got.boundary_edges) == len(ref.boundary_edges) == 2 * (5 + 3)
    np.testing.assert_array_equal(got.neighbours, ref.neighbours)  # same topology, same tags
    assert np.all(got.areas > 0)


def write_msh41(mesh: TriangleMesh, path):
    """gmsh 4.1 ASCII (gmsh's own default), written out by hand because meshio's 4.1 writer
    drops the entities' physical tags: curves 1-4 in physical line groups bed/right/top/left,
    the surface in physical group 10 'water'."""
    out = ["$MeshFormat", "4.1 0 8", "$EndMeshFormat", "$PhysicalNames", "5"]
    out += [f'1 {i + 1} "{n}"' for i, n in enumerate(NAMES)]
    out += ['2 10 "water"', "$EndPhysicalNames"]
    lo, hi = mesh.nodes.min(axis=0).tolist(), mesh.nodes.max(axis=0).tolist()
    box = f"{lo[0]!r} {lo[1]!r} 0 {hi[0]!r} {hi[1]!r} 0"
    out += ["$Entities", "0 4 1 0"] + [f"{i + 1} {box} 1 {i + 1} 0" for i in range(4)]
    out += [f"1 {box} 1 10 0", "$EndEntities"]
    n = mesh.n_nodes
    out += ["$Nodes", f"1 {n} 1 {n}", f"2 1 0 {n}"] + [str(k + 1) for k in range(n)]
    out += [f"{x!r} {y!r} 0" for x, y in mesh.nodes.tolist()] + ["$EndNodes"]
    blocks, tag = [], 1
    for i in range(4):
        rows = []
        for a, b in mesh.boundary_edges[mesh.boundary_edge_tags == i].tolist():
            rows.append(f"{tag} {a + 1} {b + 1}")
            tag += 1
        blocks.append((f"1 {i + 1} 1 {len(rows)}", rows))
    rows = []
    for a, b, c in mesh.triangles.tolist():
        rows.append(f"{tag} {a + 1} {b + 1} {c + 1}")
        tag += 1
    blocks.append((f"2 1 2 {len(rows)}", rows))
    out += ["$Elements", f"{len(blocks)} {tag - 1} 1 {tag - 1}"]
    for head, rows in blocks:
        out += [head] + rows
    path.write_text("\n".join(out + ["$EndElements"]) + "\n")
    return path


def test_gmsh41_physical_groups_are_read_too(tmp_path):
    ref = rectangle_mesh(L, H, 4, 2, "alternate")
    got = read_mesh(write_msh41(ref, tmp_path / "m.msh"))
    np.testing.assert_array_equal(got.nodes, ref.nodes)
    np.testing.assert_array_equal(got.triangles, ref.triangles)
    assert edge_tags(got) == edge_tags(ref)


def test_meshio_cell_sets_alone_tag_the_boundary(tmp_path, monkeypatch):
    # formats other than gmsh hand the groups over as cell_sets only (no gmsh:physical data)
    ref = rectangle_mesh(L, H, 3, 2)
    tags = ref.boundary_edge_tags.copy()
    tags[tags == NAMES.index("left")] = NAMES.index("right")      # so geometry alone is wrong
    m = meshio.Mesh(np.column_stack([ref.nodes, np.zeros(ref.n_nodes)]),
                    [("line", ref.boundary_edges), ("triangle", ref.triangles)],
                    cell_sets={n: [np.flatnonzero(tags == i), np.array([], dtype=int)]
                               for i, n in enumerate(NAMES)})
    monkeypatch.setattr(meshio, "read", lambda path, *a, **k: m)
    (tmp_path / "x.msh").write_text("")
    got = read_mesh(tmp_path / "x.msh")
    want = {e: ("right" if n == "left" else n) for e, n in edge_tags(ref).items()}
    assert edge_tags(got) == want


def test_physical_groups_win_over_geometry(tmp_path):
    ref = rectangle_mesh(L, H, 4, 2)
    tags = ref.boundary_edge_tags.copy()
    tags[tags == NAMES.index("right")] = NAMES.index("top")       # an open far end, say
    got = read_mesh(write_msh(ref, tmp_path / "m.msh", tags=tags))
    want = {e: ("top" if n == "right" else n) for e, n in edge_tags(ref).items()}
    assert edge_tags(got) == want


def test_edges_no_group_covers_are_classified_by_geometry(tmp_path):
    ref = rectangle_mesh(L, H, 4, 2)
    m = meshio.Mesh(np.column_stack([ref.nodes, np.zeros(ref.n_nodes)]),
                    [("line", ref.boundary_edges[ref.boundary_edge_tags == 2]),  # top only
                     ("triangle", ref.triangles)],
                    cell_data={"gmsh:physical": [np.full(4, 3), np.zeros(ref.n_cells, int)],
                               "gmsh:geometrical": [np.full(4, 3), np.zeros(ref.n_cells, int)]},
                    field_data={"top": np.array([3, 1])})
    meshio.write(tmp_path / "m.msh", m, file_format="gmsh22", binary=False)
    assert edge_tags(read_mesh(tmp_path / "m.msh")) == edge_tags(ref)


def test_clockwise_triangles_are_turned_and_unused_nodes_dropped(tmp_path):
    ref = rectangle_mesh(L, H, 3, 2)
    cw = ref.triangles[:, [0, 2, 1]]
    pts = np.concatenate([ref.nodes, [[5.0, 5.0]]])                  # a stray geometry point
    m = meshio.Mesh(np.column_stack([pts, np.zeros(len(pts))]),
                    [("vertex", np.array([[len(pts) - 1]])), ("triangle", cw)])
    meshio.write(tmp_path / "cw.msh", m, file_format="gmsh22", binary=False)
    got = read_mesh(tmp_path / "cw.msh")
    assert got.n_nodes == ref.n_nodes
    np.testing.assert_array_equal(got.nodes, ref.nodes)
    assert np.all(got.signed_areas() > 0)
    assert {frozenset(t) for t in got.triangles.tolist()} == {
        frozenset(t) for t in ref.triangles.tolist()}
    assert edge_tags(got) == edge_tags(ref)


def test_a_sloping_edge_is_bed(tmp_path):
    # a trapezoid: a sloping bed from (0, 0.5) to (1, 0); the slope is neither wall nor top
    nodes = np.array([[0.0, 0.5], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    m = meshio.Mesh(np.column_stack([nodes, np.zeros(4)]),
                    [("triangle", np.array([[0, 1, 2], [0, 2, 3]]))])
    meshio.write(tmp_path / "t.msh", m, file_format="gmsh22", binary=False)
    got = edge_tags(read_mesh(tmp_path / "t.msh"))
    assert got == {(0, 1): "bed", (1, 2): "right", (2, 3): "top", (0, 3): "left"}


# ---------------------------------------------------------------- refused files

def quads_file(path):
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    meshio.write(path, meshio.Mesh(pts, [("quad", np.array([[0, 1, 2, 3]]))],
                                   cell_data={"gmsh:physical": [np.array([1])],
                                              "gmsh:geometrical": [np.array([1])]}),
                 file_format="gmsh22", binary=False)
    return path


def test_a_file_of_quads_is_refused(tmp_path):
    p = quads_file(tmp_path / "quads.msh")
    with pytest.raises(MeshError) as info:
        read_mesh(p)
    msg = str(info.value)
    assert str(p) in msg and "quad" in msg and "triangles" in msg


def test_triangles_mixed_with_quads_are_refused(tmp_path):
    ref = rectangle_mesh(L, H, 2, 1)
    pts = np.column_stack([ref.nodes, np.zeros(ref.n_nodes)])
    m = meshio.Mesh(pts, [("triangle", ref.triangles[:1]), ("quad", np.array([[0, 1, 4, 3]]))])
    meshio.write(tmp_path / "mixed.msh", m, file_format="gmsh22", binary=False)
    with pytest.raises(MeshError, match="quad"):
        read_mesh(tmp_path / "mixed.msh")


def test_a_file_without_triangles_is_refused(tmp_path):
    pts = np.array([[0, 0, 0], [1, 0, 0]], dtype=float)
    meshio.write(tmp_path / "lines.msh", meshio.Mesh(pts, [("line", np.array([[0, 1]]))]),
                 file_format="gmsh22", binary=False)
    with pytest.raises(MeshError) as info:
        read_mesh(tmp_path / "lines.msh")
    assert "lines.msh" in str(info.value) and "no triangles" in str(info.value)


def test_missing_and_unreadable_files_are_refused(tmp_path):
    with pytest.raises(MeshError) as info:
        read_mesh(tmp_path / "nope.msh")
    assert "nope.msh" in str(info.value) and "does not exist" in str(info.value)
    junk = tmp_path / "junk.msh"
    junk.write_text("this is not a mesh\n")
    with pytest.raises(MeshError) as info:
        read_mesh(junk)
    assert "junk.msh" in str(info.value) and "cannot be read" in str(info.value)


def test_an_unknown_line_group_is_refused(tmp_path):
    ref = rectangle_mesh(L, H, 2, 1)
    m = meshio.Mesh(np.column_stack([ref.nodes, np.zeros(ref.n_nodes)]),
                    [("line", ref.boundary_edges[:1]), ("triangle", ref.triangles)],
                    cell_data={"gmsh:physical": [np.array([7]), np.zeros(ref.n_cells, int)],
                               "gmsh:geometrical": [np.array([7]), np.zeros(ref.n_cells, int)]},
                    field_data={"inlet": np.array([7, 1])})
    meshio.write(tmp_path / "g.msh", m, file_format="gmsh22", binary=False)
    with pytest.raises(MeshError, match="'inlet'"):
        read_mesh(tmp_path / "g.msh")


# ---------------------------------------------------------------- the case table

def case_dict(**mesh):
    return {"domain": {"length": L, "height": H}, "mesh": mesh, "initial": {"depth": 0.5},
            "particles": {"spacing": 0.1},
            "time": {"step": "fixed", "dt": 0.01, "end": 0.02}}


def test_case_mesh_file_resolved_from_the_case_folder(tmp_path, monkeypatch):
    folder = tmp_path / "case"
    folder.mkdir()
    write_msh(rectangle_mesh(L, H, 5, 3, "alternate"), folder / "flume.msh")
    (folder / "c.toml").write_text(
        '[domain]\nlength = 2.0\nheight = 1.0\n[mesh]\nkind = "file"\nfile = "flume.msh"\n'
        '[initial]\ndepth = 0.5\n[particles]\nspacing = 0.1\n'
        '[time]\nstep = "fixed"\ndt = 0.01\nend = 0.02\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    c = load_case("../case/c.toml")
    assert c.mesh.kind == "file" and c.mesh.nx is None
    assert c.mesh.file == str((folder / "flume.msh").resolve())
    # the resolved case still loads from anywhere (it is written to <out>/case.toml)
    (tmp_path / "again.toml").write_text(case_to_toml(c))
    assert load_case(tmp_path / "again.toml") == c
    mesh = build_mesh(c)
    ref = rectangle_mesh(L, H, 5, 3, "alternate")
    np.testing.assert_array_equal(mesh.triangles, ref.triangles)
    model = build_model(c)
    assert model.mesh.n_cells == ref.n_cells and model.particles.n == 20 * 10


def test_case_mesh_file_relative_to_working_directory(tmp_path, monkeypatch):
    write_msh(rectangle_mesh(L, H, 4, 2), tmp_path / "m.msh")
    monkeypatch.chdir(tmp_path)
    sub = tmp_path / "cases"
    sub.mkdir()
    (sub / "c.toml").write_text(tomli_w.dumps(case_dict(kind="file", file="m.msh")))
    c = load_case(sub / "c.toml")                   # not in cases/, found in the cwd
    assert c.mesh.file == str((tmp_path / "m.msh").resolve())
    assert build_mesh(c).n_cells == 16


def test_structured_mesh_keys_unchanged():
    c = case_from_dict(case_dict(nx=4, ny=2))
    assert (c.mesh.kind, c.mesh.nx, c.mesh.ny, c.mesh.file) == ("structured", 4, 2, None)
    assert tomllib.loads(case_to_toml(c))["mesh"] == {"kind": "structured", "nx": 4, "ny": 2,
                                                      "diagonal": "right"}
    with pytest.raises(CaseError, match="mesh.ny"):
        case_from_dict(case_dict(nx=4))
    with pytest.raises(CaseError, match="mesh.file"):
        case_from_dict(case_dict(nx=4, ny=2, file="m.msh"))


def test_file_mesh_keys_checked():
    with pytest.raises(CaseError, match="missing required key 'mesh.file'"):
        case_from_dict(case_dict(kind="file"))
    with pytest.raises(CaseError, match="mesh.nx = 4"):
        case_from_dict(case_dict(kind="file", file="m.msh", nx=4))
    c = case_from_dict(case_dict(kind="file", file="m.msh"))
    with pytest.raises(ValueError, match="structured"):
        c.cell_size


def test_file_mesh_must_fill_the_domain_and_be_finer_than_the_particles(tmp_path):
    write_msh(rectangle_mesh(3.0, H, 6, 2), tmp_path / "long.msh")
    c = case_from_dict(case_dict(kind="file", file=str(tmp_path / "long.msh")))
    with pytest.raises(MeshError, match="domain.length = 3"):
        build_mesh(c)
    write_msh(rectangle_mesh(L, H, 40, 2), tmp_path / "fine.msh")
    c = case_from_dict(case_dict(kind="file", file=str(tmp_path / "fine.msh")))
    with pytest.raises(MeshError, match="particles.spacing = 0.1 is coarser"):
        build_mesh(c)
