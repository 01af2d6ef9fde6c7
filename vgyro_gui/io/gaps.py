"""Gaps in a recording: jumps in the time column or in the frame sequence counter."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vgyro_gui.core.recording import Gap

#: a step in t longer than this many nominal periods is a gap
GAP_PERIODS = 1.5
#: counter widths a sequence number may wrap around at
_SEQ_MODULI = (1 << 8, 1 << 16, 1 << 32)


def _seq_steps(seq: np.ndarray) -> np.ndarray:
    """Steps of the sequence counter, unwrapped where it wraps around its width.

    A step back counts as a wrap when, modulo the narrowest width that holds every value, it is a
    step forward of less than half that width; otherwise it is a restart (returned as <= 0).
    """
    steps = np.diff(seq.astype(np.int64))
    top = int(seq.max()) if len(seq) else 0
    modulus = next((m for m in _SEQ_MODULI if top < m), None)
    if modulus is not None:
        back = steps < 0
        wrapped = steps + modulus
        steps = np.where(back & (wrapped <= modulus // 2), wrapped, steps)
    return steps


def seq_positions(seq: ArrayLike) -> np.ndarray:
    """Sample positions (0, 1, ...) implied by a sequence counter: lost frames leave holes.

    Steps are unwrapped as in :func:`find_gaps`; a restart of the counter counts as one step.
    Divided by the rate, this is the time axis of a recording that has ``seq`` but no ``t``.
    """
    steps = _seq_steps(np.asarray(seq))
    return np.concatenate([[0], np.cumsum(np.where(steps >= 1, steps, 1))])


def find_gaps(t: ArrayLike, seq: ArrayLike | None = None, period: float | None = None) -> tuple[Gap, ...]:
    """Gaps in a recording.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in s, strictly increasing. A step longer than 1.5 times the median step is
        a gap.
    seq : array_like of int, shape (N,), optional
        Frame sequence numbers: a step other than +1 (after unwrapping at 2^8, 2^16 or 2^32) is a
        gap.
    period : float, optional
        The mean sample period [s] to count the missing samples of a gap with (``rint(step /
        period) - 1``); the median step when not given. Gaps are found against the median step.

    Returns
    -------
    tuple of Gap
        In row order.
    """
    times = np.asarray(t, dtype=np.float64)
    if len(times) < 2:
        return ()
    dt = np.diff(times)
    median = float(np.median(dt))
    period = median if period is None else float(period)
    missing = np.where(dt > GAP_PERIODS * median, np.maximum(np.rint(dt / period) - 1, 1), 0).astype(np.int64)
    jumps = missing > 0
    if seq is not None:
        steps = _seq_steps(np.asarray(seq))
        jumps |= steps != 1
        missing = np.maximum(missing, np.maximum(steps - 1, 0))
    return tuple(
        Gap(int(i) + 1, float(times[i]), float(times[i + 1]), int(missing[i])) for i in np.flatnonzero(jumps)
    )


def fill_missing_rows(
    t: ArrayLike, values: ArrayLike, rate_hz: float, previous_t: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """A block of frames on the regular sample grid: NaN rows where frames were dropped.

    Parameters
    ----------
    t : array_like (k,)
        Times of the frames received [s], increasing.
    values : array_like (k, n)
        Their rates.
    rate_hz : float
        The nominal sample rate [Hz].
    previous_t : float, optional
        Time of the last frame before this block [s] (a drop right before the block also counts).

    Returns
    -------
    t_grid, values_grid : ndarray
        With ``rint(step * rate_hz) - 1`` NaN rows inserted for every step over
        :data:`GAP_PERIODS` periods (their times on the grid).
    """
    times = np.asarray(t, dtype=np.float64)
    rows = np.asarray(values, dtype=np.float64).reshape(len(times), -1)
    if times.size == 0:
        return times, rows
    start = times[0] if previous_t is None else float(previous_t)
    steps = np.diff(np.concatenate([[start], times]))
    missing = np.where(steps > GAP_PERIODS / rate_hz, np.maximum(np.rint(steps * rate_hz) - 1, 1), 0)
    if previous_t is None:
        missing[0] = 0
    if not missing.any():
        return times, rows
    positions = np.arange(times.size) + np.cumsum(missing.astype(np.int64))
    size = int(positions[-1]) + 1
    grid = np.full((size, rows.shape[1]), np.nan)
    grid[positions] = rows
    offset = int(missing[0])
    first = times[0] - offset / rate_hz
    grid_t = first + np.arange(size) / rate_hz
    grid_t[positions] = times  # the frames keep their own times
    return grid_t, grid
