"""The output folder of one run: claimed with a lock, never shared with another run's files.

    folder = RunFolder.claim("runs/sw", run_id=new_run_id())   # RunFolderError if taken
    ...                                                         # the run writes into it
    folder.release()

A claim takes ``<out>/.wavetank.lock`` (created exclusively; it holds the PID, host, run id and
start time). A second run into the folder refuses at once with the first run's PID; a lock left
by a process that is gone (same host, PID not running) is reported and taken over only with
``take_over=True``. A folder that holds the files of a run (``RUN_FILES``) is refused unless the
run continues it (``restart=True``) or ``overwrite=True``, which moves those files aside into a
sibling folder ``<out>.old-<time>`` (files of other programs are left where they are). Nothing
of an earlier run is deleted.

``copy_history`` starts a restart's new folder (``--restart DIR --out OTHER``) with DIR's time
series and snapshot list (copied) and snapshots (hard links where possible).
"""
from __future__ import annotations

import fnmatch
import json
import os
import shutil
import socket
import time
import uuid
from pathlib import Path

LOCK_NAME = ".wavetank.lock"
# the names a run writes at the top of its folder (``wavetank.simulation``, ``output.plots``)
RUN_FILES = ("summary.json", "case.toml", "energy.csv", "gauges.csv", "probes.csv",
             "paddle.csv", "paddle_components.csv", "fields.pvd", "particles.pvd",
             "fields_*.vtu", "particles_*.vtu", "profile_t*.csv", "checkpoints", "*.png",
             "wave_trains.json")
# what a continued run reads from the folder it continues (its resumed series and snapshots)
HISTORY_FILES = ("case.toml", "energy.csv", "gauges.csv", "probes.csv", "paddle.csv",
                 "paddle_components.csv", "fields.pvd", "particles.pvd", "profile_t*.csv")
HISTORY_LINKS = ("fields_*.vtu", "particles_*.vtu")


class RunFolderError(RuntimeError):
    """The output folder is taken: another run's files or a live (or stale) lock."""


def new_run_id() -> str:
    """A fresh run id: UTC time and 8 random hex digits (sorts by start time)."""
    return time.strftime("%Y%m%dT%H%M%SZ", time.gmtime()) + "-" + uuid.uuid4().hex[:8]


def run_files(folder: Path) -> list[str]:
    """The names in ``folder`` that a run writes (sorted); [] for a missing or clean folder."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    names = [p.name for p in folder.iterdir()]
    return sorted(n for n in names if any(fnmatch.fnmatchcase(n, pat) for pat in RUN_FILES))


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:          # it exists, owned by someone else
        return True
    except OSError:
        return False
    return True


def read_lock(folder: Path) -> dict | None:
    """The lock's content ({pid, host, run_id, started}); {} if unreadable; None if none."""
    path = Path(folder) / LOCK_NAME
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except OSError:
        return {}
    try:
        d = json.loads(text)
        return d if isinstance(d, dict) else {}
    except ValueError:
        return {}


def _describe_run(folder: Path) -> str:
    """A few words on the run whose files are in ``folder`` (from its summary.json)."""
    try:
        s = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "a run with no summary.json (still running, killed or crashed)"
    bits = [f"run '{s.get('case')}'"]
    if s.get("run_id"):
        bits.append(f"id {s['run_id']}")
    if s.get("status"):
        bits.append(f"status {s['status']}")
    if isinstance(s.get("t_end"), (int, float)):
        bits.append(f"t = {s['t_end']:.6g} s")
    return ", ".join(bits)


class RunFolder:
    """A claimed output folder (see the module docstring); ``release()`` removes the lock."""

    def __init__(self, path: Path, run_id: str, lock: Path, moved_to: Path | None,
                 took_over: dict | None):
        self.path, self.run_id, self.lock = path, run_id, lock
        self.moved_to = moved_to          # where --overwrite moved the earlier run's files
        self.took_over = took_over        # the stale lock taken over, if any
        self.notes: list[str] = []
        if took_over is not None:
            self.notes.append(
                f"took over the stale lock of PID {took_over.get('pid')} on "
                f"{took_over.get('host')} (run id {took_over.get('run_id')}, not running)")
        if moved_to is not None:
            self.notes.append(f"--overwrite: moved the earlier run's files from '{path}' to "
                              f"'{moved_to}'")

    @classmethod
    def claim(cls, path: str | os.PathLike, run_id: str | None = None, *,
              restart: bool = False, overwrite: bool = False,
              take_over: bool = False) -> "RunFolder":
        path = Path(path)
        run_id = run_id or new_run_id()
        created = None                    # the outermost folder this claim creates
        for p in [path, *path.parents]:
            if p.exists():
                break
            created = p
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise RunFolderError(f"output folder '{path}' cannot be written "
                                 f"({err.strerror or err}); choose another with --out") from None
        if not path.is_dir():
            raise RunFolderError(f"output folder '{path}' is a file; choose another with --out")
        lock = path / LOCK_NAME
        took_over = None
        mine = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "run_id": run_id,
                           "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
        for _ in range(3):
            try:
                fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                held = read_lock(path)
                if held is None:
                    continue                              # released meanwhile: try again
                took_over = cls._stale_or_refuse(path, held, take_over)
                try:
                    lock.unlink()
                except FileNotFoundError:
                    pass
                continue
            except OSError as err:
                raise RunFolderError(f"output folder '{path}' cannot be written "
                                     f"({err.strerror or err}); choose another with --out") \
                    from None
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as f:
                    f.write(mine + "\n")
            except OSError as err:
                lock.unlink(missing_ok=True)
                raise RunFolderError(f"output folder '{path}' cannot be written "
                                     f"({err.strerror or err}); choose another with --out") \
                    from None
            break
        else:
            raise RunFolderError(f"output folder '{path}': could not take its lock {lock}")
        moved = None
        try:
            found = run_files(path)
            if found and not restart:
                if not overwrite:
                    shown = ", ".join(found[:6]) + (", ..." if len(found) > 6 else "")
                    raise RunFolderError(
                        f"output folder '{path}' holds another run ({_describe_run(path)}; "
                        f"{shown}); a new run would mix its files with that one. Choose "
                        f"another --out, continue that run with --restart {path}, or pass "
                        f"--overwrite to move its files aside (to '{path}.old-<time>')")
                moved = _move_aside(path, found)
        except BaseException:
            lock.unlink(missing_ok=True)
            _remove_if_empty(path, created)
            raise
        folder = cls(path, run_id, lock, moved, took_over)
        folder.created = created
        return folder

    @staticmethod
    def _stale_or_refuse(path: Path, held: dict, take_over: bool) -> dict:
        if not held:
            try:
                age = time.time() - (path / LOCK_NAME).stat().st_mtime
            except OSError:
                age = 0.0
            if age < 10.0:                  # another run is writing its lock right now
                raise RunFolderError(f"output folder '{path}' is being claimed by another run "
                                     f"(its lock {path / LOCK_NAME} was just created); wait "
                                     "for it or choose another --out")
        pid, host = held.get("pid"), held.get("host")
        here = socket.gethostname()
        alive = isinstance(pid, int) and host == here and _pid_alive(pid)
        if alive:
            raise RunFolderError(
                f"output folder '{path}' is in use by another run: PID {pid} on {host} (run "
                f"id {held.get('run_id')}, started {held.get('started')}; lock "
                f"{path / LOCK_NAME}). Wait for it, stop it, or choose another --out")
        if not take_over:
            why = ("its process is not running" if host == here and isinstance(pid, int)
                   else f"it was taken on host {host!r}, which this machine cannot check"
                   if host != here else "it cannot be read")
            raise RunFolderError(
                f"output folder '{path}' has a stale lock from PID {pid} on {host} (run id "
                f"{held.get('run_id')}): {why}. If no run is writing there, pass "
                f"--take-over-lock to take it over (or delete {path / LOCK_NAME})")
        return held

    def release(self) -> None:
        """Remove the lock if it is still this run's."""
        held = read_lock(self.path)
        if held is not None and held.get("run_id") == self.run_id \
                and held.get("pid") == os.getpid():
            self.lock.unlink(missing_ok=True)
            _remove_if_empty(self.path, getattr(self, "created", None))

    def __enter__(self) -> "RunFolder":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _remove_if_empty(path: Path, created: Path | None) -> None:
    """Remove ``path`` and its parents up to ``created`` (the folders a claim made) while
    they are empty: a run that wrote nothing (a case refused at set-up) leaves nothing."""
    if created is None:
        return
    p = path
    while True:
        try:
            p.rmdir()
        except OSError:
            return
        if p == created or p.parent == p:
            return
        p = p.parent


def _move_aside(path: Path, names: list[str]) -> Path:
    """Move ``names`` (an earlier run's files) from ``path`` into ``<path>.old-<time>``."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    dest = path.with_name(f"{path.name}.old-{stamp}")
    k = 1
    while dest.exists():
        k += 1
        dest = path.with_name(f"{path.name}.old-{stamp}-{k}")
    try:
        dest.mkdir(parents=True)
    except OSError:                       # the parent is not writable: keep it inside
        dest = path / f".old-{stamp}"
        dest.mkdir(parents=True, exist_ok=True)
    for n in names:
        os.replace(path / n, dest / n)
    return dest


def copy_history(src: Path, dst: Path, checkpoint: Path) -> list[str]:
    """Start ``dst`` (a claimed, empty folder) as the continuation of the run in ``src``: the
    time series, case and snapshot lists are copied, the snapshots hard-linked (copied where
    links fail) and the checkpoint restarted from linked into ``dst/checkpoints``. Returns the
    names copied. The continued run rewrites only its own copies; ``src`` is left as it was."""
    src, dst = Path(src), Path(dst)
    done = []
    for p in sorted(src.iterdir()) if src.is_dir() else []:
        if any(fnmatch.fnmatchcase(p.name, pat) for pat in HISTORY_FILES) and p.is_file():
            shutil.copy2(p, dst / p.name)
            done.append(p.name)
        elif any(fnmatch.fnmatchcase(p.name, pat) for pat in HISTORY_LINKS) and p.is_file():
            _link_or_copy(p, dst / p.name)
            done.append(p.name)
    ck = dst / "checkpoints"
    ck.mkdir(exist_ok=True)
    _link_or_copy(Path(checkpoint), ck / Path(checkpoint).name)
    done.append(f"checkpoints/{Path(checkpoint).name}")
    return done


def _link_or_copy(a: Path, b: Path) -> None:
    """Hard-link ``a`` as ``b`` (both are only ever replaced, never written in place), else
    copy it."""
    try:
        os.link(a, b)
    except OSError:
        shutil.copy2(a, b)
