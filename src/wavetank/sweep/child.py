"""``python -m wavetank.sweep.child run ...``: ``wavetank`` for a sweep's child process.

A watcher thread checks every 0.2 s that the process which started the child is still
its parent; once it is gone, the child sends itself one SIGTERM, which a run answers as it does
a batch scheduler's stop (checkpoint, summary as interrupted, exit). So a killed sweep never
leaves runs going on unseen, and ``--resume`` continues them. The command line itself is
``wavetank.cli``, run as ``__main__``.
"""
from __future__ import annotations

import os
import runpy
import signal
import sys
import threading
import time


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(0.2)
    os.kill(os.getpid(), signal.SIGTERM)      # exactly once


if __name__ == "__main__":
    parent = int(os.environ.get("WAVETANK_PARENT_PID", os.getppid()))
    if os.getppid() != parent:                # the parent died before we got here
        sys.exit(130)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True,
                     name="wavetank-parent-watch").start()
    sys.argv = ["wavetank", *sys.argv[1:]]
    runpy.run_module("wavetank.cli", run_name="__main__", alter_sys=True)
