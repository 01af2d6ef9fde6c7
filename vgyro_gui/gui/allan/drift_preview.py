"""The Allan tab's drift plot: block means of a recording's channels, at most :data:`DRIFT_POINTS` a channel.

The gyros' means are found once per recording (:func:`gyro_drift`) and kept while the recording is in
use; the reading worker finds them for a file (``analysis_service.read_recording``), so the GUI thread
does not read the record when it opens (12 h x 3 at 1 kHz: 0.98 s of CPU; 8 h x 3 at 100 Hz: 0.06 s).
"""

from __future__ import annotations

import threading
import weakref

import numpy as np

from vgyro_gui.core.recording import Recording

#: most block means drawn per channel in the drift plot
DRIFT_POINTS = 600
_GYRO_DRIFT: weakref.WeakKeyDictionary[Recording, tuple[np.ndarray, np.ndarray]] = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()  # the GUI thread asking while the reading worker averages waits for it


def drift_preview(
    t: np.ndarray, gyros: np.ndarray, points: int = DRIFT_POINTS
) -> tuple[np.ndarray, np.ndarray]:
    """Block means ``(t [s], rates (points, n) [deg/s])`` of at most ``points`` blocks."""
    block = max(1, len(t) // points)
    count = len(t) // block
    if count == 0:
        return t[:0], gyros[:0]
    shaped = gyros[: count * block].reshape(count, block, -1)
    return t[: count * block].reshape(count, block).mean(axis=1), shaped.mean(axis=1)


def gyro_drift(recording: Recording) -> tuple[np.ndarray, np.ndarray]:
    """:func:`drift_preview` of ``recording``'s gyros, once per recording (recordings are immutable)."""
    with _LOCK:
        if recording not in _GYRO_DRIFT:
            _GYRO_DRIFT[recording] = drift_preview(recording.t, recording.gyros)
        return _GYRO_DRIFT[recording]
