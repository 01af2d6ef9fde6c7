"""One BLAS thread for the calling thread while a block of small-matrix work runs.

OpenBLAS starts a pool of threads that busy-wait for the next call. Work made of many calls on tiny
matrices (statsmodels' Kalman filter in the ARMA maximum-likelihood fit: 3 x 3 products, thousands a
likelihood evaluation) gains nothing from them, yet their spinning cost as much CPU again as the work
(measured: the ARMA fallback fit of an 8 h record, 18 s of CPU, 8.9 s with one BLAS thread; the same
numbers to the last bit: one thread runs the same kernels on such sizes). The stages that run beside
each other (the analysis' gyros, the fusion's comparison job and dynamic check) use it too: two threads
in OpenBLAS's pool at once made its rounding change from run to run.

:func:`single_blas_thread` sets OpenBLAS's thread-local count (``openblas_set_num_threads_local``,
OpenBLAS >= 0.3.27: other threads keep theirs) of every OpenBLAS library loaded in the process (numpy
and scipy ship one each) to 1 and puts the previous counts back after. Where no such library is loaded
(another BLAS, an older OpenBLAS, a system without ``/proc/self/maps``) it does nothing.
"""

from __future__ import annotations

import ctypes
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import cache


@cache
def _thread_setters() -> tuple[Callable[[int], int], ...]:
    """``openblas_set_num_threads_local`` of each OpenBLAS library loaded (found once)."""
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as maps:
            paths = sorted({line.split()[-1] for line in maps if "openblas" in line.lower() and "/" in line})
    except OSError:
        return ()
    setters: list[Callable[[int], int]] = []
    for path in paths:
        try:
            library = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)  # loaded already: no new copy
            setter = library.openblas_set_num_threads_local
        except (OSError, AttributeError):
            continue
        setter.restype, setter.argtypes = ctypes.c_int, [ctypes.c_int]
        setters.append(setter)
    return tuple(setters)


@contextmanager
def single_blas_thread() -> Iterator[None]:
    """Within the block, the calling thread's BLAS calls run on one thread (see the module)."""
    import numpy  # noqa: F401 - its OpenBLAS (and scipy's, when imported) loaded before the search
    import scipy.linalg  # noqa: F401

    setters = _thread_setters()
    previous = [setter(1) for setter in setters]
    try:
        yield
    finally:
        for setter, count in zip(setters, previous):
            setter(count)
