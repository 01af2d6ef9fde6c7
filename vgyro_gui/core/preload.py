"""The heavy libraries core imports where it first needs them, imported ahead of need in the background.

Core imports scipy's submodules, pandas and statsmodels inside the functions that use them, so that
``vgyro --help`` and the window start without them. The first recording opened in a new window then
pays for them on its way to the results: about 2.5 s on this 2-core machine when quiet (pandas 0.5,
scipy's fft, linalg, special, optimize, signal and stats 1.2, statsmodels' ARIMA 1.0 more), twice that
under load. The Kalman kernels, compiled with numba, load from its cache on their first call (numba's
import 0.3 s, the kernels 0.3-0.5 s). :func:`start_preloading` imports the libraries and loads the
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
    "statsmodels.tsa.arima.model",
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
