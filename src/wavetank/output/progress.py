"""What a run does to the user's terminal and process while it steps: the progress bar, and
BLAS kept to one thread."""
from __future__ import annotations

import functools
import sys

BAR_FORMAT = "{desc} {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]"
FIRST_STEP = "{desc}: first step, compiling kernels (first run only) ..."


def one_blas_thread(fn):
    """Run ``fn`` with BLAS on one thread (wavetank's BLAS calls are short vector operations,
    where a thread pool costs more than it gives); the caller's setting is restored after."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from threadpoolctl import threadpool_limits
        with threadpool_limits(1, "blas"):
            return fn(*args, **kwargs)
    return wrapper


def progress_bar(case, enabled: bool, t0: float):
    """A tqdm bar over simulated seconds from ``t0`` to ``case.time.end`` (None if not
    ``enabled``). The first step compiles the numba kernels on a fresh install, so until it is
    done the bar says so instead of an ETA, and the rate is measured from the end of that
    step."""
    if not enabled:
        return None
    from tqdm import tqdm

    class _Bar(tqdm):
        _warm = False

        def update(self, n=1):
            if self._warm:
                return super().update(n)
            self._warm = True
            self.n += n
            self.initial = self.n            # the rate (and ETA) counts from here on
            self.start_t = self.last_print_t = self._time()
            self.last_print_n = self.n
            self.bar_format = BAR_FORMAT
            self.refresh()
            return True

    tty = sys.stderr.isatty()
    return _Bar(total=case.time.end - case.time.start, initial=t0 - case.time.start,
                desc=case.run.name, dynamic_ncols=True, mininterval=0.5 if tty else 30.0,
                file=sys.stderr, bar_format=FIRST_STEP)
