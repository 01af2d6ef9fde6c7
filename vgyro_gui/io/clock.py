"""The sample clock of a recording with a time column: mean rate, jitter, and a unit that looks wrong.

The rate is the **mean** sample rate over the gap-free stretches (steps counted, divided by the time
they span), not the most common step: a logger that stamps every 23 or 24 ms runs at 43.05 Hz on
average, while its median step says 43.48 Hz. Gaps (steps well beyond the clock's own spread, see
:func:`vgyro_gui.io.gaps.gap_threshold`: a logger alternating 7 and 13 ms steps runs at 100 Hz with no
gap) are left out of the mean. Jitter is the standard deviation of
the steps inside those stretches.
"""

from __future__ import annotations

import numpy as np

from vgyro_gui.core.recording import Clock
from vgyro_gui.io.gaps import gap_threshold

#: what a ``--time-unit`` names, in seconds
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
#: jitter (rms step spread over the mean step) above which a recording gets a note
JITTER_NOTE = 0.10
#: a rate from t below this [Hz] suggests a t column in ms or us (gyros sample faster)
SLOW_CLOCK_HZ = 1.0
#: the sample rates of gyros [Hz]: MEMS output data rates run from ~1 Hz to 32 kHz (1 Hz to 50 kHz
#: here). :func:`implied_time_unit` reads t in the one unit that puts its rate in this span.
GYRO_RATES_HZ = (1.0, 5e4)
#: a rate from t in s below this [Hz] (one sample in ~17 min) cannot be a gyro's: t is in another unit
IMPOSSIBLE_HZ = 1e-3


def measure_clock(t: np.ndarray, threshold: float | None = None) -> Clock | None:
    """The :class:`Clock` of strictly increasing times ``t`` [s]; None with fewer than 2 samples.
    ``threshold``: the :func:`~vgyro_gui.io.gaps.gap_threshold` of ``t``'s steps, when known."""
    dt = np.diff(np.asarray(t, dtype=np.float64))
    if dt.size == 0:
        return None
    inside = dt[dt <= (gap_threshold(dt) if threshold is None else threshold)]
    del dt  # before the std's temporary: two arrays of the record's length at most, not three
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


def implied_time_unit(clock: Clock) -> str | None:
    """The unit a time column must be in when, read in seconds, its ``clock`` is no gyro's.

    Only when seconds are impossible (a rate below :data:`IMPOSSIBLE_HZ`) and exactly one of ms, us
    and ns gives a rate within :data:`GYRO_RATES_HZ`; None otherwise (seconds, or no telling: the user
    says with ``--time-unit``). With units 1000x apart two candidates fit only where the span's ends
    overlap (steps of 2e4 to 1e6: us or ns), and then none is chosen. In practice this reads the us
    stamps of PX4 logs and the ns stamps of Android and ROS exports; ms is never implied (seconds are
    impossible only beyond steps of 1000, which in ms are slower than any gyro).
    """
    if clock.rate_hz >= IMPOSSIBLE_HZ:
        return None
    low, high = GYRO_RATES_HZ
    fits = [u for u in ("ms", "us", "ns") if low <= clock.rate_hz / TIME_UNITS[u] <= high]
    return fits[0] if len(fits) == 1 else None
