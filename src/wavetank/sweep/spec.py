"""A sweep file: a base case, the axes to vary, how to combine them and what to collect.

```toml
base = "../cases/standing_wave.toml"   # omit for the built-in default case
combine = "product"                    # or "zip" (all axes the same length)
collect = ["period_measured", "energy_loss_after_4_periods"]

[set]                                  # overrides applied to every point
"time.end" = 4.0

[axes]
"mesh.nx" = [20, 40, 80]               # a list of values
"wavemaker.seed" = {range = [1, 20]}   # whole numbers 1 .. 20, both ends included
"wavemaker.height" = {linspace = [0.05, 0.15, 3]}
```

Every point is validated as a case before anything runs; a point that cannot be run refuses
the whole sweep with the point's parameters and the key at fault.
"""
from __future__ import annotations

import itertools
import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any, Literal

import tomli_w
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from ..case import CaseError, load_case


class SweepError(ValueError):
    """A sweep that cannot be run, with a message meant for the user."""


class ClusterSpec(BaseModel):
    """A dask-jobqueue cluster to run the points on (Slurm, PBS, SGE, LSF, ...)."""
    model_config = ConfigDict(extra="forbid", frozen=True)
    kind: str = Field(description="dask-jobqueue cluster class without 'Cluster': 'slurm', "
                      "'pbs', 'sge', 'lsf', 'htcondor', 'moab', 'oar'.")
    jobs: int = Field(1, ge=1, description="Batch jobs to start (each one Dask worker).")
    options: dict[str, Any] = Field(default_factory=dict, description="Keyword arguments of the "
                                    "cluster class (cores, memory, queue, walltime, ...).")


class SweepSpec(BaseModel):
    """The sweep file's tables, validated."""
    model_config = ConfigDict(extra="forbid", frozen=True)
    base: str | None = Field(None, description="Base case file, relative to the sweep file; "
                             "none: the built-in default case.")
    combine: Literal["product", "zip"] = Field("product", description="'product': every "
                                               "combination of the axes; 'zip': the i-th value "
                                               "of every axis together.")
    collect: list[str] = Field(default_factory=list, description="summary.json keys copied into "
                               "the results table (status, wall time and the parameters always are).")
    out: str | None = Field(None, description="Folder of the sweep (default: sweeps/<file stem>), "
                            "relative to the working directory.")
    workers: int | None = Field(None, ge=1, description="Runs at once on this machine (default: "
                                "one per core, at most one per point).")
    threads: int | None = Field(None, ge=1, description="numba threads per run (default: the "
                                "cores divided between the workers).")
    set: dict[str, Any] = Field(default_factory=dict, description="Overrides for every point, "
                                "as with --set (dotted keys).")
    axes: dict[str, Any] = Field(description="Dotted case keys and their values: a list, "
                                 "{range = [a, b]} or {range = [a, b, step]} (ends included), or "
                                 "{linspace = [a, b, n]}.")
    cluster: ClusterSpec | None = None

    @field_validator("axes")
    @classmethod
    def _axes(cls, v):
        if not v:
            raise ValueError("give at least one axis, e.g. \"wavemaker.height\" = [0.05, 0.1]")
        return {k: axis_values(k, spec) for k, spec in v.items()}


def axis_values(key: str, spec) -> list:
    """The values of one axis from a list, a ``range`` or a ``linspace`` table."""
    if isinstance(spec, list):
        if not spec:
            raise ValueError(f"axis '{key}' has no values")
        return list(spec)
    if isinstance(spec, dict) and set(spec) == {"range"}:
        r = spec["range"]
        if not (isinstance(r, list) and len(r) in (2, 3) and all(isinstance(x, int) for x in r)):
            raise ValueError(f"axis '{key}': range = [first, last] or [first, last, step] with "
                             f"whole numbers, got {r!r}")
        step = r[2] if len(r) == 3 else 1
        if step == 0 or (r[1] - r[0]) * step < 0:
            raise ValueError(f"axis '{key}': range {r!r} is empty (check the step's sign)")
        return list(range(r[0], r[1] + (1 if step > 0 else -1), step))
    if isinstance(spec, dict) and set(spec) == {"linspace"}:
        a = spec["linspace"]
        if not (isinstance(a, list) and len(a) == 3 and isinstance(a[2], int) and a[2] >= 1
                and all(isinstance(x, (int, float)) and math.isfinite(x) for x in a[:2])):
            raise ValueError(f"axis '{key}': linspace = [first, last, count], got {a!r}")
        n = a[2]
        return [a[0] + (a[1] - a[0]) * i / (n - 1) if n > 1 else a[0] for i in range(n)]
    raise ValueError(f"axis '{key}': give a list of values, {{range = [a, b]}} or "
                     f"{{linspace = [a, b, n]}}, got {spec!r}")


def toml_value(value) -> str:
    """``value`` written as a TOML literal (what ``--set key=VALUE`` reads back)."""
    return tomli_w.dumps({"v": value}).split("=", 1)[1].strip()


def _name_part(value) -> str:
    text = f"{value:.6g}" if isinstance(value, float) else str(value)
    return re.sub(r"[^A-Za-z0-9.+-]+", "-", text).strip("-") or "empty"


def folder_names(keys: list[str], points: list[dict]) -> list[str]:
    """One folder name per point from its parameters, e.g. ``height0.05_period2``: each key's
    last part (the whole dotted key where last parts collide) followed by its value."""
    last = [k.rsplit(".", 1)[-1] for k in keys]
    labels = [k.replace(".", "-") if last.count(s) > 1 else s for k, s in zip(keys, last)]
    names = ["_".join(f"{lab}{_name_part(p[k])}" for lab, k in zip(labels, keys)) for p in points]
    seen: dict[str, int] = {}
    out = []
    for n in names:                                  # values that print alike still get apart
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n}__{seen[n]}")
    return out


class Point(BaseModel):
    """One run of a sweep: its parameters, its folder and the overrides that make its case."""
    model_config = ConfigDict(frozen=True)
    index: int
    name: str
    params: dict[str, Any]
    overrides: list[str]


class Sweep(BaseModel):
    """A validated sweep: where it lives, its base case and its points."""
    model_config = ConfigDict(frozen=True)
    spec: SweepSpec
    source: str
    base: str | None
    out: Path
    points: list[Point]


def load_sweep(path: str | os.PathLike, out: str | None = None) -> Sweep:
    """Read a sweep file, expand its points and validate every point as a case."""
    p = Path(path)
    if not p.is_file():
        raise SweepError(f"sweep file '{p}' does not exist (check the path)")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise SweepError(f"sweep file '{p}' is not valid TOML: {err}") from None
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as err:
        lines = [f"  {'.'.join(str(x) for x in e['loc']) or '(top)'}: {e['msg']}"
                 for e in err.errors()]
        raise SweepError(f"sweep file '{p}' is not valid:\n" + "\n".join(lines)) from None
    base = None
    if spec.base is not None:
        b = Path(spec.base)
        b = b if b.is_absolute() else (p.parent / b)
        if not b.is_file():
            raise SweepError(f"base = {spec.base!r}: no such case file (looked for '{b}'); a "
                             "relative path is read from the sweep file's folder")
        base = str(b.resolve())
    keys = list(spec.axes)
    values = [spec.axes[k] for k in keys]
    if spec.combine == "zip":
        if len({len(v) for v in values}) > 1:
            lens = ", ".join(f"{k}: {len(v)}" for k, v in zip(keys, values))
            raise SweepError(f"combine = 'zip' needs axes of one length ({lens}); use "
                             "combine = 'product' for every combination")
        combos = list(zip(*values))
    else:
        combos = list(itertools.product(*values))
    params = [dict(zip(keys, c)) for c in combos]
    names = folder_names(keys, params)
    common = [f"{k}={toml_value(v)}" for k, v in spec.set.items()]
    points = []
    for i, (prm, name) in enumerate(zip(params, names)):
        ov = common + [f"{k}={toml_value(v)}" for k, v in prm.items()]
        try:
            load_case(base, ov)
        except CaseError as err:
            shown = ", ".join(f"{k} = {v!r}" for k, v in prm.items())
            raise SweepError(f"point {i} ({shown}) cannot be run: {err}") from None
        points.append(Point(index=i, name=name, params=prm, overrides=ov))
    where = Path(out or spec.out or Path("sweeps") / p.stem)
    return Sweep(spec=spec, source=str(p.resolve()), base=base, out=where, points=points)
