"""Checkpoints: the full state of a run in one ``.npz`` (arrays) with a JSON ``meta`` entry.

A checkpoint holds everything the next step reads: the particles, the mesh's node positions, the
clock, the reseeding generator's state, the projector's area scale, the time-step controller and
the diagnostics so far. Files are written to a temporary name and renamed, so a checkpoint on
disk is always whole; only the newest ``keep`` are kept.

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


def list_checkpoints(folder: Path) -> list[Path]:
    folder = Path(folder)
    if not folder.is_dir():
        return []
    return sorted(p for p in folder.iterdir() if _NAME.match(p.name))


def latest_checkpoint(where: str | Path) -> Path:
    """``where``: a checkpoint file, a ``checkpoints/`` folder or a run's output folder."""
    p = Path(where)
    if p.is_file():
        return p
    for folder in (p / "checkpoints", p):
        found = list_checkpoints(folder)
        if found:
            return found[-1]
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
    for old in list_checkpoints(folder)[:-keep]:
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
