"""The heavy libraries core imports where it first needs them, imported ahead of need in the background.

Core imports scipy's submodules and pandas inside the functions that use them, so that
``vgyro --help`` and the window start without them. The first recording opened in a new window then
pays for them on its way to the results: about 1.6 s of CPU on this 2-core machine when quiet (pandas
0.5, scipy's fft, linalg, special, optimize, signal and stats 1.1), twice that under load. statsmodels
is not among them: the ARMA fit has its own likelihood (:mod:`~vgyro_gui.core.fusion.arma_likelihood`),
and nothing on the way from a file to its results imports it (its ARIMA model cost 0.1 s more here).
The Kalman kernels, compiled with numba, load from its cache on their first call (numba's import 0.3 s,
the kernels 0.3-0.5 s). :func:`start_preloading` imports the libraries and loads the
kernels in a daemon thread as soon as the window is up, while the user picks a file; a module asked for
while it is being imported is waited for (Python's import lock) and a kernel while it is loaded (the
kernels' lock), never done twice, so a file opened at once (``vgyro gui FILE``) loses nothing.
"""

from __future__ import annotations

import importlib
import threading

#: what the reading, the analysis and the fusion import on their way (in the order they need it)
HEAVY_MODULES = (
    "pandas",
    "scipy.fft",
    "scipy.linalg",
    "scipy.special",
    "scipy.optimize",
    "scipy.signal",
    "scipy.stats",
)


def preload(modules: tuple[str, ...] = HEAVY_MODULES) -> None:
    """Import ``modules`` (a module that fails to import is left for its user to report)."""
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            continue


_started: list[threading.Thread] = []
_START_LOCK = threading.Lock()


def _preload_all() -> None:
    """:data:`HEAVY_MODULES`, then the Kalman kernels."""
    from vgyro_gui.core.kalman import kernels

    preload()
    kernels.load_all()


def start_preloading() -> threading.Thread:
    """The heavy libraries and the Kalman kernels loaded in a daemon thread of its own (named
    ``preload``), once per process: the thread started by the first call (later calls return it)."""
    with _START_LOCK:
        if not _started:
            _started.append(threading.Thread(target=_preload_all, name="preload", daemon=True))
            _started[0].start()
        return _started[0]
