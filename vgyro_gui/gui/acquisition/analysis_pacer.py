"""When the Acquisition tab hands the growing recording to the live analyses (the Allan tab's
"Follow live recording").

The Allan tab analyses each recording it is handed, one at a time, the newest waiting while one runs.
Handed one every few seconds, it ran back to back: at 1 kHz x 24 gyros an analysis of the 6-minute
ring takes some 25 s of CPU, so the live analysis alone kept a core busy for the whole hour, and on a
machine with other work the window's other threads (the reader draining the port, the plots) got
what was left (frames were lost). :class:`AnalysisPacer` leaves the analyses at most
:data:`ANALYSIS_SHARE` of the time: after an analysis that took ``d`` seconds from the hand-over to
its result, the next recording is handed no sooner than ``d * (1 / share - 1)`` after that result
(the analyses' results on a slow machine come half as often: the Allan plot of a 6-minute window
once a minute instead of every 27 s). No recording is handed while one is out, unless it has been
out :data:`OUT_LIMIT_S` (nobody analysed it: "Follow live recording" off, or the analysis failed).
"""

from __future__ import annotations

#: the fraction of the time the live analyses may take (one analysis runs at a time)
ANALYSIS_SHARE = 0.5
#: a recording handed and never analysed holds the next back this long at most, s
OUT_LIMIT_S = 60.0


class AnalysisPacer:
    """Whether a new live recording may be handed now (times in s, ``time.monotonic``).

    Parameters
    ----------
    interval_s : float
        The least time between two hand-overs, s.
    """

    def __init__(self, interval_s: float) -> None:
        self.interval_s = float(interval_s)
        self.reset(0.0)

    def reset(self, now: float) -> None:
        """A new stream from ``now``: its first recording after ``interval_s``."""
        self._last = now
        self._out: float | None = None  # when the recording not yet analysed was handed
        self._hold_until = 0.0

    def due(self, now: float) -> bool:
        """Whether to hand a recording at ``now``."""
        if now - self._last < self.interval_s or now < self._hold_until:
            return False
        return self._out is None or now - self._out >= OUT_LIMIT_S

    def handed(self, now: float) -> None:
        """A recording was handed at ``now``."""
        self._last = now
        self._out = now

    def analysed(self, now: float) -> None:
        """An analysis result came at ``now``: the next hand-over waits in proportion to its time."""
        if self._out is None:
            return  # not one of ours (a file's analysis)
        took = now - self._out
        self._out = None
        self._hold_until = now + took * (1.0 / ANALYSIS_SHARE - 1.0)
