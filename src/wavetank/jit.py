"""Numba options in one place.

``WAVETANK_SERIAL=1`` turns ``prange`` loops into plain loops (useful with a debugger);
``NUMBA_DISABLE_JIT=1`` runs every kernel as Python (the tests do this for the slow twins).
Kernels take arrays and scalars only; no objects, logging or exceptions inside hot loops.
"""
from __future__ import annotations

import os

import numba

SERIAL = os.environ.get("WAVETANK_SERIAL", "0") == "1"

jit = numba.njit(cache=True, fastmath=False, nogil=True)
jit_parallel = numba.njit(cache=True, fastmath=False, nogil=True, parallel=not SERIAL)
inline = numba.njit(cache=True, inline="always")
prange = numba.prange


def set_threads(n: int | None) -> int:
    """Set the numba thread count (None: all cores) and return it."""
    if n is None:
        n = numba.config.NUMBA_NUM_THREADS
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n


def get_threads() -> int:
    return numba.get_num_threads()
