"""Time-series CSV files: ``# key: value`` header comments, a column row, one flushed row per append."""
from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Sequence

import numpy as np

from .files import named


def _fmt(v) -> str:
    """Format one value with 10 significant digits."""
    return format(float(v), ".10g")


class CsvSeries:
    """A CSV written row by row and flushed after each row, so a killed run leaves a readable file.

    Readable with ``pandas.read_csv(path, comment='#')`` or :func:`read_csv_series`.
    """

    def __init__(self, path: str | os.PathLike, columns: list[str],
                 header: dict[str, object] | None = None):
        """Open ``path`` for writing, write the header comment lines and the column-name row."""
        columns = [str(c) for c in columns]
        if not columns:
            raise ValueError("CsvSeries needs at least one column name")
        for c in columns:
            if any(ch in c for ch in ',"\n\r#'):
                raise ValueError(f"CsvSeries column name {c!r} contains a comma, quote, '#' or newline")
        self.path = Path(path)
        self.columns = columns
        self._file = open(self.path, "w", newline="", encoding="utf-8")
        for key, value in (header or {}).items():
            text = f"{key}: {value}"
            if "\n" in text or "\r" in text:
                raise ValueError(f"CsvSeries header entry {key!r} contains a newline")
            self._file.write(f"# {text}\n")
        self._file.write(",".join(columns) + "\n")
        self._file.flush()

    @classmethod
    def resume(cls, path: str | os.PathLike, columns: list[str], until: float) -> "CsvSeries":
        """Reopen a series written by an earlier run, keeping its header and the rows whose first
        column (time) is at most ``until``; later rows (and a half-written last line) are dropped,
        the file is rewritten atomically and new rows are appended (restarts)."""
        from .files import atomic_write_text

        path = Path(path)
        with open(path, encoding="utf-8") as f:
            raw = f.readlines()
        if raw and not raw[-1].endswith("\n"):
            raw = raw[:-1]
        head, body, seen_cols = [], [], False
        for ln in raw:
            if not seen_cols:
                head.append(ln)
                if not ln.startswith("#"):
                    seen_cols = True
                    if [c.strip() for c in ln.strip().split(",")] != [str(c) for c in columns]:
                        raise ValueError(f"{path}: its columns {ln.strip()!r} are not "
                                         f"{','.join(columns)}; it belongs to another case")
            elif ln.strip() and float(ln.split(",", 1)[0]) <= until:
                body.append(ln)
        if not seen_cols:
            raise ValueError(f"{path} has no column-name row")
        atomic_write_text(path, "".join(head + body))
        self = cls.__new__(cls)
        self.path = path
        self.columns = [str(c) for c in columns]
        self._file = open(path, "a", newline="", encoding="utf-8")
        return self

    def append(self, row: Sequence[float]) -> None:
        """Write one row of floats (``.10g``) and flush it to disk."""
        if self._file is None:
            raise ValueError(f"CsvSeries {self.path} is closed")
        values = list(np.asarray(row, dtype=float).ravel()) if np.ndim(row) else [row]
        if len(values) != len(self.columns):
            raise ValueError(f"CsvSeries {self.path}: row has {len(values)} values, "
                             f"expected {len(self.columns)} ({', '.join(self.columns)})")
        with named(self.path):
            self._file.write(",".join(_fmt(v) for v in values) + "\n")
            self._file.flush()

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has been called."""
        return self._file is None

    def close(self) -> None:
        """Close the file (safe to call twice)."""
        if self._file is not None:
            f, self._file = self._file, None
            with named(self.path):
                f.close()

    def __enter__(self) -> "CsvSeries":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_csv_header(path: str | os.PathLike) -> dict[str, str]:
    """Return the ``# key: value`` comment lines at the top of a CSV as a dict of strings."""
    header: dict[str, str] = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            key, sep, value = line[1:].strip().partition(":")
            if sep:
                header[key.strip()] = value.strip()
    return header


def read_csv_series(path: str | os.PathLike) -> tuple[list[str], np.ndarray]:
    """Read a CSV written by :class:`CsvSeries`; return (column names, (nrows, ncols) float array)."""
    with open(path, encoding="utf-8") as f:
        raw = f.readlines()
    # a killed run may leave a partial last line (no newline): drop it
    if raw and not raw[-1].endswith("\n") and len(raw) > 1:
        raw = raw[:-1]
    lines = [ln for ln in raw if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise ValueError(f"{path} has no column-name row")
    rows = list(csv.reader(io.StringIO("".join(lines))))
    columns = [c.strip() for c in rows[0]]
    body = rows[1:]
    for i, r in enumerate(body):
        if len(r) != len(columns):
            raise ValueError(f"{path}: data row {i + 1} has {len(r)} values, expected {len(columns)}")
    data = np.array([[float(v) for v in r] for r in body], dtype=float).reshape(len(body), len(columns))
    return columns, data
