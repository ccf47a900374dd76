"""``python -m wavetank.sweep.child run ...``: ``wavetank`` for a sweep's child process.

Before running, the child asks Linux to send it SIGTERM when the process that started it dies
(``PR_SET_PDEATHSIG``), so a killed sweep never leaves runs going on unseen: each child
checkpoints, writes its summary as interrupted and exits, and ``--resume`` continues it.
"""
from __future__ import annotations

import os
import signal
import sys


def _die_with_parent() -> None:
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGTERM), 0, 0, 0)         # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        return
    parent = os.environ.get("WAVETANK_PARENT_PID")
    if parent and os.getppid() != int(parent):               # the parent died before prctl
        sys.exit(130)


if __name__ == "__main__":
    _die_with_parent()
    from ..cli import main
    sys.exit(main(sys.argv[1:]))
