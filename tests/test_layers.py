"""The package imports downwards only: each module may import from its own part of the package
or from a lower layer, never from a higher one or a sibling of the same layer. The imports
are read with ``ast`` (lazy imports inside functions count too), so a cycle cannot hide
behind a function-level import."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "wavetank"

# lowest first; the parts of one layer may not import each other
LAYERS = [
    {"jit"},
    {"mesh"},                       # arrays, topology, structured/gmsh/file meshes, bed, motion
    {"meshquery"},                  # locate, walk, the sub-element interpolant
    {"fem"},
    {"particles", "transfer"},      # both stand on meshquery, neither on the other
    {"output"},                     # file formats: CSV, VTK, checkpoints, plots
    {"waves"},                      # motion laws, wave theory, the paddle's own reading
    {"case"},                       # schema and loader (checks against mesh.bed, waves)
    {"diagnostics"},                # measurements and post-processing (reads case files)
    {"results"},                    # a finished run's files as pandas and meshio objects
    {"timestep", "model"},
    {"schedules"},                  # when writers and callbacks act; the run's clock
    {"guard"},
    {"build"},                      # case -> parts -> Model
    {"analyses", "writers", "callbacks"},
    {"simulation"},
    {"sweep"},                      # many runs, each a child process of its own
    {"cli", "__init__", "__main__"},
]
RANK = {part: i for i, layer in enumerate(LAYERS) for part in layer}
# modules that belong with another part than their folder's: the sweep's child process is an
# entry point that runs the CLI (``python -m wavetank.sweep.child run ...``)
MODULE_PART = {"wavetank.sweep.child": "cli"}


def _part(module: str) -> str:
    """'wavetank.fem.pressure' -> 'fem'; 'wavetank' -> '__init__'."""
    bits = module.split(".")
    return bits[1] if len(bits) > 1 else "__init__"


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path):
    """(line, imported module) for every import of a wavetank module in the file."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "wavetank":
                    yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "wavetank":
                continue
            if mod == "wavetank" or _part(mod) == "__init__":
                # `from . import x` at the top: x is the part imported
                for a in node.names:
                    yield node.lineno, f"wavetank.{a.name}"
            else:
                yield node.lineno, mod


def _violations() -> list[str]:
    bad = []
    for path in sorted(SRC.rglob("*.py")):
        src = _module_name(path)
        here = _part(src) if src != "wavetank" else "__init__"
        if path.parent == SRC and path.stem not in ("__init__",):
            here = path.stem
        here = MODULE_PART.get(src, here)
        assert here in RANK, f"{path}: add '{here}' to a layer in tests/test_layers.py"
        for line, mod in _imports(path):
            there = _part(mod)
            if there == here:
                continue
            assert there in RANK, f"{path}:{line} imports '{mod}', in no layer"
            if RANK[there] >= RANK[here]:
                bad.append(f"{path.relative_to(SRC.parent)}:{line}: {here} imports {mod} "
                           f"({'a sibling' if RANK[there] == RANK[here] else 'a higher layer'})")
    return bad


def test_imports_go_downwards_only():
    assert _violations() == []


def test_the_checker_catches_an_upward_import(tmp_path, monkeypatch):
    """A module of a low layer importing a higher one is reported."""
    fake = tmp_path / "wavetank"
    (fake / "fem").mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "fem" / "__init__.py").write_text("")
    (fake / "fem" / "bad.py").write_text("def f():\n    from ..model import Model\n")
    (fake / "particles").mkdir()
    (fake / "particles" / "__init__.py").write_text("from ..transfer import interpolate\n")
    monkeypatch.setitem(globals(), "SRC", fake)
    found = _violations()
    assert any("fem/bad.py:2: fem imports wavetank.model (a higher layer)" in v for v in found)
    assert any("particles imports wavetank.transfer (a sibling)" in v for v in found)
    assert len(found) == 2


@pytest.mark.parametrize("line,expected", [
    ("from ..mesh import TriangleMesh", "wavetank.mesh"),
    ("from .energy import water_energy", "wavetank.diagnostics.energy"),
    ("import wavetank.case.load", "wavetank.case.load"),
    ("import numpy as np", None),
])
def test_relative_imports_are_resolved(tmp_path, monkeypatch, line, expected):
    d = tmp_path / "wavetank" / "diagnostics"
    d.mkdir(parents=True)
    f = d / "x.py"
    f.write_text(line + "\n")
    monkeypatch.setitem(globals(), "SRC", tmp_path / "wavetank")
    assert [m for _, m in _imports(f)] == ([expected] if expected else [])
