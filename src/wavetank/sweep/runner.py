"""Run a sweep's points on an executor and keep one results table.

Each point is an ordinary ``wavetank run`` in its own process and folder
(``<sweep>/<point name>/``), started by :func:`run_point`. The executor only decides where and
how many at once: a local thread pool that starts the processes here, or a Dask cluster
(``distributed.Client(...).get_executor()``) whose workers start them on their machines (the
sweep folder must then be on a file system the workers share). Both are ``concurrent.futures``
executors, so the loop below is the same for both.

The run folders are the record: a point counts as finished when its ``summary.json`` says
``completed`` or ``failed``. ``results.csv`` and ``results.parquet`` are rewritten atomically
after every finished point, so a killed sweep keeps every row it had, and ``--resume`` reads
the folders again: finished points are skipped, interrupted ones continue from their newest
checkpoint, the rest start afresh.
"""
from __future__ import annotations

import concurrent.futures as cf
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

import pandas as pd

from ..output.files import atomic_write_bytes, atomic_write_json, atomic_write_text
from .spec import Point, Sweep, SweepError

FINISHED = ("completed", "failed")


def read_summary(run_dir: Path) -> dict | None:
    try:
        return json.loads((Path(run_dir) / "summary.json").read_text())
    except (OSError, ValueError):
        return None


def point_state(run_dir: Path) -> str:
    """'finished', 'interrupted' (a checkpoint to continue from) or 'new'."""
    s = read_summary(run_dir)
    if s is not None and s.get("status") in FINISHED:
        return "finished"
    if any((Path(run_dir) / "checkpoints").glob("ckpt_*.npz")):
        return "interrupted"
    return "new"


def run_point(name: str, base: str | None, overrides: list[str], run_dir: str, log: str,
              threads: int, restart: bool) -> dict:
    """Run one point as ``wavetank run`` in a child process and return its row's run fields.

    The child gets ``threads`` numba threads and is ended (SIGTERM: it checkpoints and writes
    its summary) if the process that started it dies."""
    cmd = [sys.executable, "-m", "wavetank.sweep.child", "run", "--no-progress"]
    if restart:
        # the folder is this sweep's point: a lock left in it is the killed child's (the
        # kernel repeats the parent-death SIGTERM for each of the parent's threads, and a
        # repeat after the run's handlers are gone ends the child before it unlocks); a live
        # run's lock is still refused
        cmd += ["--restart", run_dir, "--take-over-lock"]
    else:
        cmd += ([base] if base else []) + ["--out", run_dir]
        for ov in overrides:
            cmd += ["--set", ov]
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), WAVETANK_PARENT_PID=str(os.getpid()))
    Path(log).parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with open(log, "ab") as lf:
        lf.write(f"$ {' '.join(cmd)}\n".encode())
        lf.flush()
        proc = subprocess.Popen(cmd, stdout=lf, stderr=subprocess.STDOUT, env=env)
        _CHILDREN.add(proc)
        try:
            rc = proc.wait()
        finally:
            _CHILDREN.discard(proc)
    wall = time.perf_counter() - t0
    s = read_summary(Path(run_dir)) or {}
    status = s.get("status") or "failed"
    reason = s.get("reason")
    if not s:
        reason = f"no summary.json (exit status {rc}); see {log}"
    elif rc not in (0, 1, 130) and status == "completed":
        status, reason = "failed", f"exit status {rc}; see {log}"
    return {"name": name, "status": status, "reason": reason, "returncode": rc,
            "wall_seconds": wall, "summary": s}


_CHILDREN: set = set()


def _stop_children(sig=signal.SIGTERM) -> None:
    for p in list(_CHILDREN):
        try:
            p.send_signal(sig)
        except OSError:
            pass


def local_executor(workers: int) -> cf.Executor:
    """Runs at once on this machine: each is a process; the pool's threads only wait on them."""
    return cf.ThreadPoolExecutor(max_workers=workers, thread_name_prefix="wavetank-sweep")


def dask_executor(scheduler: str | None = None, cluster=None):
    """A ``concurrent.futures`` executor on a Dask cluster (``scheduler`` address, or a
    ``[cluster]`` table naming a dask-jobqueue class), with the number of its worker threads."""
    try:
        from distributed import Client
    except ImportError:
        raise SweepError("a Dask scheduler needs the 'distributed' package: "
                         "pip install 'wavetank[sweep]'") from None
    if cluster is not None:
        try:
            import dask_jobqueue
        except ImportError:
            raise SweepError("[cluster] needs dask-jobqueue: pip install dask-jobqueue") from None
        cls_name = cluster.kind.upper() + "Cluster" if cluster.kind.lower() in ("pbs", "sge", "lsf", "oar") \
            else cluster.kind.capitalize() + "Cluster"
        cls = getattr(dask_jobqueue, cls_name, None)
        if cls is None:
            raise SweepError(f"cluster.kind = {cluster.kind!r}: dask_jobqueue has no {cls_name}")
        jq = cls(**cluster.options)
        jq.scale(jobs=cluster.jobs)
        client = Client(jq)
    else:
        client = Client(scheduler)
    client.wait_for_workers(1, timeout=600)
    slots = max(1, sum(client.nthreads().values()))
    return client.get_executor(pure=False), slots, client


def _row(point: Point, run: dict, collect: list[str], folder: Path) -> dict:
    row = {"index": point.index, "name": point.name, **point.params,
           "status": run["status"], "reason": run.get("reason"),
           "returncode": run.get("returncode"), "wall_seconds": run.get("wall_seconds"),
           "steps": run.get("summary", {}).get("steps"), "folder": str(folder)}
    summ = run.get("summary", {})
    for k in collect:
        v = summ.get(k)
        row[k] = v if isinstance(v, (int, float, str, bool)) or v is None else json.dumps(v)
    return row


def write_table(out: Path, rows: dict[int, dict], columns: list[str]) -> pd.DataFrame:
    """``results.csv`` and ``results.parquet`` (where pyarrow is installed), atomically."""
    df = pd.DataFrame([rows[i] for i in sorted(rows)], columns=columns)
    atomic_write_text(out / "results.csv", df.to_csv(index=False))
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return df
    import io
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    atomic_write_bytes(out / "results.parquet", buf.getvalue())
    return df


def run_sweep(sweep: Sweep, *, resume: bool = False, scheduler: str | None = None,
              workers: int | None = None, threads: int | None = None, progress: bool = True,
              on_event: Callable[[str, Point, dict | None], None] | None = None) -> pd.DataFrame:
    """Run every point that is not finished yet; return the results table."""
    out = sweep.out
    spec = sweep.spec
    if out.exists() and any(out.iterdir()) and not resume:
        raise SweepError(f"'{out}' holds a sweep already: add --resume to continue it (finished "
                         "points are kept), or give another --out")
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / "sweep.json", {"source": sweep.source, "base": sweep.base,
                                           "spec": spec.model_dump(mode="json"),
                                           "points": [p.model_dump() for p in sweep.points]})
    columns = (["index", "name"] + list(spec.axes) + ["status", "reason", "returncode",
               "wall_seconds", "steps"] + [k for k in spec.collect if k not in spec.axes]
               + ["folder"])
    rows: dict[int, dict] = {}
    todo: list[tuple[Point, bool]] = []
    for pt in sweep.points:
        folder = out / pt.name
        state = point_state(folder)
        if state == "finished":
            s = read_summary(folder) or {}
            rows[pt.index] = _row(pt, {"status": s.get("status"), "reason": s.get("reason"),
                                       "returncode": None, "wall_seconds": s.get("wall_seconds"),
                                       "summary": s}, spec.collect, folder)
        else:
            if state == "new" and folder.exists():
                # a run killed before its first checkpoint: nothing to continue from, and its
                # partial files would be refused as another run's; move them aside, keep them
                stale = out / ".incomplete" / f"{pt.name}.{int(time.time())}"
                stale.parent.mkdir(exist_ok=True)
                shutil.move(str(folder), stale)
            todo.append((pt, state == "interrupted"))
    write_table(out, rows, columns)

    client = None
    if scheduler is not None or spec.cluster is not None:
        executor, slots, client = dask_executor(scheduler, spec.cluster)
        workers = workers or spec.workers or slots
        threads = threads or spec.threads or 1
    else:
        cores = os.cpu_count() or 1
        workers = workers or spec.workers or max(1, min(cores, len(todo)))
        threads = threads or spec.threads or max(1, cores // workers)
        executor = local_executor(workers)

    from tqdm import tqdm
    bar = tqdm(total=len(sweep.points), initial=len(rows), unit="run", disable=not progress,
               desc=f"sweep {out.name}", file=sys.stderr)
    failed = sum(r["status"] == "failed" for r in rows.values())
    running = 0
    old_term = signal.getsignal(signal.SIGTERM)

    def _term(signum, frame):
        _stop_children(signal.SIGTERM)
        raise KeyboardInterrupt

    interrupted = False
    try:
        if threading_is_main():
            signal.signal(signal.SIGTERM, _term)
        futures = {}
        for pt, restart in todo:
            f = executor.submit(run_point, pt.name, sweep.base, pt.overrides, str(out / pt.name),
                                str(out / "logs" / f"{pt.name}.log"), threads, restart)
            futures[f] = pt
        running = min(workers, len(futures))
        bar.set_postfix(running=running, failed=failed)
        pending = set(futures)
        while pending:
            done, pending = cf.wait(pending, timeout=1.0, return_when=cf.FIRST_COMPLETED)
            for f in done:
                pt = futures[f]
                try:
                    run = f.result()
                except Exception as err:                      # the runner itself, not the run
                    run = {"status": "failed", "reason": f"{type(err).__name__}: {err}"}
                rows[pt.index] = _row(pt, run, spec.collect, out / pt.name)
                if run["status"] == "interrupted":
                    interrupted = True
                failed += run["status"] == "failed"
                write_table(out, rows, columns)
                bar.update(1)
                if on_event is not None:
                    on_event("finished", pt, run)
            running = min(workers, len(pending))
            bar.set_postfix(running=running, failed=failed)
    except KeyboardInterrupt:
        interrupted = True
        _stop_children(signal.SIGINT)
        _shutdown(executor)
    finally:
        if threading_is_main():
            signal.signal(signal.SIGTERM, old_term)
        _shutdown(executor)
        if client is not None:
            client.close()
        bar.close()
    df = write_table(out, rows, columns)
    if interrupted:
        df.attrs["interrupted"] = True
    return df


def _shutdown(executor) -> None:
    """Cancel what has not started, then wait for what runs (its children end by themselves)."""
    try:
        executor.shutdown(wait=True, cancel_futures=True)
    except TypeError:                                   # distributed's ClientExecutor
        executor.shutdown(wait=True)


def threading_is_main() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()
