"""The sample clock of a recording with a time column: mean rate, jitter, and a unit that looks wrong.

The rate is the **mean** sample rate over the gap-free stretches (steps counted, divided by the time
they span), not the most common step: a logger that stamps every 23 or 24 ms runs at 43.05 Hz on
average, while its median step says 43.48 Hz. Gaps (steps over 1.5 median steps, see
:func:`vgyro_gui.io.gaps.find_gaps`) are left out of the mean. Jitter is the standard deviation of
the steps inside those stretches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vgyro_gui.io.gaps import GAP_PERIODS

#: what a ``--time-unit`` names, in seconds
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
#: jitter (rms step spread over the mean step) above which a recording gets a note
JITTER_NOTE = 0.10
#: a rate from t below this [Hz] suggests a t column in ms or us (gyros sample faster)
SLOW_CLOCK_HZ = 1.0


@dataclass(frozen=True)
class Clock:
    """What the time column says.

    Attributes
    ----------
    rate_hz : float
        Mean sample rate over the gap-free stretches [Hz].
    jitter_s : float
        Standard deviation of the steps inside them [s] (0 for a perfect clock).
    steps : int
        Number of steps the mean uses.
    """

    rate_hz: float
    jitter_s: float
    steps: int

    @property
    def relative_jitter(self) -> float:
        """Jitter as a fraction of the mean step."""
        return self.jitter_s * self.rate_hz

    def summary(self) -> str:
        """One line: 'clock 43.05 Hz (mean over gap-free stretches), step jitter 2.1 % rms'."""
        percent = 100.0 * self.relative_jitter
        jitter = "< 0.01 %" if percent < 0.01 else f"{percent:.2g} %"
        return f"clock {self.rate_hz:.6g} Hz (mean over gap-free stretches), step jitter {jitter} rms"


def measure_clock(t: np.ndarray) -> Clock | None:
    """The :class:`Clock` of strictly increasing times ``t`` [s]; None with fewer than 2 samples."""
    dt = np.diff(np.asarray(t, dtype=np.float64))
    if dt.size == 0:
        return None
    inside = dt[dt <= GAP_PERIODS * float(np.median(dt))]
    mean_step = float(inside.mean())
    return Clock(1.0 / mean_step, float(inside.std()), int(inside.size))


def clock_notes(name: str, clock: Clock, declared: bool) -> list[str]:
    """Notes on a clock: strong jitter; a rate so slow that t is probably not in seconds."""
    notes = []
    if clock.relative_jitter > JITTER_NOTE:
        notes.append(
            f"{name}: the time steps jitter by {100.0 * clock.relative_jitter:.0f} % rms of the mean step "
            f"({clock.rate_hz:.6g} Hz): the analysis takes the samples as evenly spaced at the mean rate"
        )
    if not declared and clock.rate_hz < SLOW_CLOCK_HZ:
        step = 1.0 / clock.rate_hz
        notes.append(
            f"{name}: t steps by {step:g} on average, a {clock.rate_hz:g} Hz gyro: if t is in "
            "milliseconds, microseconds or nanoseconds, give --time-unit ms (or us, ns), or --rate"
        )
    return notes
