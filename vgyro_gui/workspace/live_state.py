"""The live stream's state: the source, its format and rate, its frames and its growing recording.

The Acquisition tab writes it (:meth:`LiveState.set_source` when a source connects or goes,
:meth:`LiveState.push_frames` with each batch of new frames, :meth:`LiveState.set_recording` every
few seconds, :meth:`LiveState.check_clock` with the host clock's measured rate); the Fusion tab's
live view and the Allan tab's "Follow live recording" read it through its events. The rate is the
source's: it comes with the format (a frame description's ``rate_hz``, else the built-in formats'
:data:`DEFAULT_RATE_HZ`) and a new source brings its own. No Qt here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vgyro_gui.workspace.events import Event

#: the nominal rate of a format that declares none, Hz (as ``vgyro record`` without ``--rate``)
DEFAULT_RATE_HZ = 100.0
#: a host-clock rate further than this (relative) from the nominal rate earns a warning (as
#: ``vgyro record``'s: over 1 s of frames the host clock measures the rate to about 5 %)
RATE_TOLERANCE = 0.1


#: host time a rate is measured over, s (as ``Recorder.measured_rate_hz``: the host time of a frame
#: is when its read returned, so over 1 s or more it measures the device's rate to about 5 %)
MIN_CLOCK_SPAN_S = 1.0


@dataclass(frozen=True)
class LiveSource:
    """What streams: ``name`` ("simulated array" or a port path), its wire ``format_name`` and its
    nominal ``rate_hz`` [Hz] (times are sequence number / rate unless the frames carry their own)."""

    name: str
    format_name: str
    rate_hz: float


def frame_rates(t: np.ndarray, host_t: np.ndarray) -> tuple[float, float] | None:
    """(the rate the frames' t implies, the rate by the host clock), Hz, over frames with times ``t``
    and host arrival times ``host_t`` [s]; None before :data:`MIN_CLOCK_SPAN_S` of host time."""
    if len(t) < 2 or host_t[-1] - host_t[0] < MIN_CLOCK_SPAN_S or t[-1] <= t[0]:
        return None
    frames = len(t) - 1
    return frames / float(t[-1] - t[0]), frames / float(host_t[-1] - host_t[0])


def clock_disagreement(source: LiveSource, t_rate_hz: float, host_rate_hz: float) -> str | None:
    """The warning when the host clock's rate [Hz] is more than :data:`RATE_TOLERANCE` from the rate
    the frames' t implies (``t_rate_hz``: the nominal rate for t = sequence / rate; a device's own
    clock agrees with the host's), else None."""
    if abs(host_rate_hz / t_rate_hz - 1.0) <= RATE_TOLERANCE:
        return None
    measured_hz = host_rate_hz
    return (
        f"{source.name}: frames come at {measured_hz:.4g} Hz by the host clock, not the "
        f"{source.rate_hz:g} Hz set as the rate; t is wrong by that factor (set the rate to "
        f"{measured_hz:.4g} Hz and connect again)"
    )


class LiveState:
    """The live stream (see the module docstring).

    Events: ``source_changed(LiveSource | None)``, ``frames(t, rates, rate_hz)`` (new frames only: t
    (k,) s, rates (k, n) deg/s), ``recording_changed(Recording | None)``, ``clock_changed(str | None)``
    (the host-clock warning, or None once it agrees).
    """

    def __init__(self) -> None:
        self.source: LiveSource | None = None
        self.recording: Any = None
        self.clock_warning: str | None = None
        self.source_changed = Event("source_changed")
        self.frames = Event("frames")
        self.recording_changed = Event("recording_changed")
        self.clock_changed = Event("clock_changed")

    def set_source(self, source: LiveSource | None) -> None:
        """A source connected (or ``None``: it went): what belonged to the previous one is forgotten."""
        self.source = source
        self.recording = None
        self._set_clock(None)
        self.source_changed.emit(source)

    def push_frames(self, t: np.ndarray, rates: np.ndarray) -> None:
        """New frames of the current source (ignored when none is connected)."""
        if self.source is not None and len(t):
            self.frames.emit(t, rates, self.source.rate_hz)

    def set_recording(self, recording: Any) -> None:
        """The stream's frames so far as a Recording (``path`` None)."""
        self.recording = recording
        self.recording_changed.emit(recording)

    def check_clock(self, t: np.ndarray, host_t: np.ndarray) -> str | None:
        """Compare the rate the frames' times ``t`` imply with the host clock's (``host_t``, s), as
        ``vgyro record`` does; returns (and keeps) the warning, or None."""
        rates = frame_rates(t, host_t)
        if self.source is not None and rates is not None:
            self._set_clock(clock_disagreement(self.source, *rates))
        return self.clock_warning

    def _set_clock(self, warning: str | None) -> None:
        if warning != self.clock_warning:
            self.clock_warning = warning
            self.clock_changed.emit(warning)
