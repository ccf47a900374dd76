"""Atomic file writes (a temp file in the target folder, then ``os.replace``) and I/O errors
that name the file they were writing (``named``, ``describe_os_error``, ``OutputError``)."""
from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np


class OutputError(OSError):
    """A run stopped by an I/O error (a full disk, a folder removed); the message names the
    file, what was kept and how to continue. ``summary``: the run's summary (or None)."""

    def __init__(self, message: str, summary: dict | None = None):
        super().__init__(message)
        self.message, self.summary = message, summary

    def __str__(self) -> str:
        return self.message


@contextlib.contextmanager
def named(path):
    """Re-raise an OSError raised inside with ``path`` as its file name when it has none
    (``f.write`` on a full disk raises ``[Errno 28]`` naming no file)."""
    try:
        yield
    except OSError as err:
        if getattr(err, "filename", None) is None and not isinstance(err, OutputError) \
                and err.errno is not None:
            raise OSError(err.errno, err.strerror or os.strerror(err.errno),
                          os.fspath(path)) from err
        raise


def describe_os_error(err: OSError) -> str:
    """One line for an I/O error: the file, the cause, and for a full disk what to do."""
    if isinstance(err, OutputError):
        return err.message
    name = getattr(err, "filename", None)
    what = err.strerror or str(err)
    where = f"writing '{os.fspath(name)}'" if name is not None else "writing the outputs"
    msg = f"I/O error {where}: {what}"
    if err.errno in (errno.ENOSPC, errno.EDQUOT):
        msg += " (the disk or quota is full: free space or move the run, then restart it)"
    return msg


def public_mode(fd_or_path) -> None:
    """Give a ``mkstemp`` file (mode 0600) the permissions an ordinary ``open`` would (0666 & ~umask)."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(fd_or_path, 0o666 & ~mask)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; readers see the old file or the new one, never half."""
    path = Path(path)
    with named(path):
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with named(path):
            public_mode(fd)
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
    except BaseException as err:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(err, OSError) and err.filename is not None \
                and os.fspath(err.filename) == tmp:
            raise OSError(err.errno, err.strerror, os.fspath(path)) from err
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def to_jsonable(obj):
    """Convert ``obj`` recursively to plain JSON types: numpy scalars/arrays to Python, NaN/inf to None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def atomic_write_json(path: str | os.PathLike, obj) -> Path:
    """Write ``obj`` as indented JSON to ``path`` atomically (numpy converted, NaN written as null)."""
    text = json.dumps(to_jsonable(obj), indent=2, allow_nan=False)
    return atomic_write_text(path, text + "\n")
