"""What part of a recording an analysis looks at, and how (the Allan tab's controls, Qt-free)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from vgyro_gui.core.analysis import AnalysisSettings


@dataclass(frozen=True)
class AnalysisRequest:
    """What the Allan tab asks the core for.

    Attributes
    ----------
    taus : tau grid, "octave", "decade" or "log:N" (N points per decade).
    detrend_order : polynomial order removed first, ``None`` for none (the default).
    rate_hz : sample rate [Hz] to analyse with, ``None`` for the recording's.
    t_start, t_stop : sample range [s of the recording's t], ``None`` for its ends.
    despike : remove the spikes found as missing samples (they are marked either way).
    segment : "all" (every sample) or "static" (the static stretches only, motion as gaps).
    temp_compensate : remove each gyro's thermal model (its temperature channel's) first.
    """

    taus: str = "octave"
    detrend_order: int | None = None
    rate_hz: float | None = None
    t_start: float | None = None
    t_stop: float | None = None
    despike: bool = False
    segment: str = "all"
    temp_compensate: bool = False

    def settings(self) -> AnalysisSettings:
        """The core's settings for this request (every sample; gaps are missing samples)."""
        return AnalysisSettings(
            taus=self.taus,
            detrend_order=self.detrend_order,
            despike=self.despike,
            segment=self.segment,
            temp_compensate=self.temp_compensate,
        )

    def describe(self, recording_rate_hz: float | None = None) -> str:
        """A short account for labels: the range, detrend, and the rate when it is not the
        recording's (``recording_rate_hz``)."""
        parts = []
        if self.t_start is not None or self.t_stop is not None:
            lo = "start" if self.t_start is None else f"{self.t_start:g} s"
            hi = "end" if self.t_stop is None else f"{self.t_stop:g} s"
            parts.append(f"{lo} to {hi}")
        if self.detrend_order is not None:
            parts.append(f"detrend order {self.detrend_order}")
        if self.rate_hz is not None and self.rate_hz != recording_rate_hz:
            parts.append(f"at {self.rate_hz:g} Hz")
        if self.despike:
            parts.append("spikes removed")
        if self.segment == "static":
            parts.append("static stretches only")
        if self.temp_compensate:
            parts.append("temperature compensated")
        return ", ".join(parts) or "whole recording"


def select_range(recording, t_start: float | None, t_stop: float | None, rate_hz: float | None = None):
    """The part of ``recording`` with ``t_start <= t <= t_stop`` [s], its gaps re-indexed, at ``rate_hz``;
    the recording itself when that is all of it (what is computed once per recording, such as its
    spikes, is then not computed again for the copy)."""
    t = recording.t
    i0 = 0 if t_start is None else int(np.searchsorted(t, t_start, side="left"))
    i1 = recording.samples if t_stop is None else int(np.searchsorted(t, t_stop, side="right"))
    if i0 == 0 and i1 == recording.samples and float(rate_hz or recording.rate_hz) == recording.rate_hz:
        return recording
    part = slice(i0, i1)
    return replace(
        recording,
        t=t[part],
        gyros=recording.gyros[part],
        host_t=None if recording.host_t is None else recording.host_t[part],
        seq=None if recording.seq is None else recording.seq[part],
        aux={name: values[part] for name, values in recording.aux.items()},
        gaps=tuple(replace(g, index=g.index - i0) for g in recording.gaps if i0 < g.index < i1),
        rate_hz=float(rate_hz or recording.rate_hz),
    )
