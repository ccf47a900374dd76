"""Checkpoints: the full state of a run in one ``.npz`` (arrays) with a JSON ``meta`` entry.

A checkpoint holds everything the next step reads: the particles, the mesh's node positions, the
clock, the reseeding generator's state, the projector's area scale, the time-step controller and
the diagnostics so far. Files are written to a temporary name and renamed, so a checkpoint on
disk is always whole; only the newest ``keep`` of the run's own checkpoints are kept (each
carries its run's id in ``meta["run_id"]``; checkpoints of another run are never deleted).

    ckpt = read_checkpoint(latest_checkpoint(out_dir / "checkpoints"))
"""
from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np

from .files import atomic_write_bytes, to_jsonable

FORMAT = 2    # 2: each writer's state under its own name
_NAME = re.compile(r"^ckpt_(\d{9})\.npz$")


class CheckpointError(ValueError):
    """A checkpoint that is missing, unreadable, or does not belong to the case."""


def checkpoint_path(folder: Path, step: int) -> Path:
    return Path(folder) / f"ckpt_{int(step):09d}.npz"


def list_checkpoints(folder: Path, run_id: str | None = None) -> list[Path]:
    """The checkpoints in ``folder`` by step; with ``run_id`` only those of that run."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    found = sorted(p for p in folder.iterdir() if _NAME.match(p.name))
    if run_id is None:
        return found
    return [p for p in found if checkpoint_run_id(p) == run_id]


def checkpoint_run_id(path: Path) -> str | None:
    """The run id a checkpoint was written by (None: unreadable or written before run ids)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return json.loads(str(z["meta"])).get("run_id")
    except (OSError, ValueError, KeyError):
        return None


def run_dir_of(checkpoint: str | Path) -> Path:
    """The output folder of the run that wrote ``checkpoint`` (``<run>/checkpoints/ckpt_*.npz``,
    or a checkpoint file kept directly in a folder)."""
    ck = Path(checkpoint).resolve()
    return ck.parent.parent if ck.parent.name == "checkpoints" else ck.parent


def latest_checkpoint(where: str | Path) -> Path:
    """``where``: a checkpoint file, a ``checkpoints/`` folder or a run's output folder."""
    p = Path(where)
    if p.is_file():
        return p
    for folder in (p / "checkpoints", p):
        found = list_checkpoints(folder)
        if found:
            # the run that wrote last: its newest step (another run's checkpoints in the same
            # folder may have higher steps)
            newest = max(found, key=lambda f: f.stat().st_mtime_ns)
            rid = checkpoint_run_id(newest)
            own = [f for f in found if checkpoint_run_id(f) == rid] if rid is not None else []
            return own[-1] if own else newest
    raise CheckpointError(f"no checkpoint found in '{p}' (expected {p}/checkpoints/ckpt_*.npz); "
                          "was the run started with checkpoints on (checkpoint.interval)?")


def write_checkpoint(folder: Path, step: int, arrays: dict[str, np.ndarray], meta: dict,
                     keep: int) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    meta = dict(meta, format=FORMAT)
    np.savez(buf, meta=np.array(json.dumps(to_jsonable(meta))), **arrays)
    path = atomic_write_bytes(checkpoint_path(folder, step), buf.getvalue())
    # retention: only this run's own checkpoints, oldest first (another run's, e.g. one that
    # reached higher steps in this folder before, are left alone)
    run_id = meta.get("run_id")
    own = list_checkpoints(folder, run_id) if run_id is not None else list_checkpoints(folder)
    own = [p for p in own if p != path] + [path]
    for old in own[:-keep]:
        old.unlink(missing_ok=True)
    return path


def read_checkpoint(path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k != "meta"}
            meta = json.loads(str(z["meta"]))
    except (OSError, ValueError, KeyError) as err:
        raise CheckpointError(f"checkpoint '{path}' cannot be read ({err}); restart from an "
                              "older one (pass its file to --restart)") from None
    if meta.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint '{path}' has format {meta.get('format')}, this "
                              f"wavetank reads format {FORMAT}")
    return arrays, meta
