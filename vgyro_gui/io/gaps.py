"""Gaps in a recording: jumps in the time column or in the frame sequence counter."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from vgyro_gui.core.recording import Gap

#: a step in t longer than this many of the clock's usual longest steps is a gap
GAP_PERIODS = 1.5
#: the clock's usual longest step: this quantile of the steps up to twice the lower quartile step
#: (so a clock that alternates 7 and 13 ms, or jitters, is read by its own spread; up to 10 % of
#: single losses among the steps still leave it a step of the clock)
SPREAD_QUANTILE = 0.9
#: the most NaN rows :func:`fill_missing_rows` puts in one live block (1000 s at 100 Hz: a paused
#: stream or a re-plugged device; 2.4 MB for 3 gyros, 26 MB for 32); a longer step is a restart
MAX_FILLED_ROWS = 100_000
#: counter widths a sequence number may wrap around at
_SEQ_MODULI = (1 << 8, 1 << 16, 1 << 32)


def counter_slots(d: ArrayLike, max_gap: int) -> np.ndarray:
    """The one rule for a wrapping frame counter: slots advanced by steps ``d = (seq - previous) mod
    modulus`` (the reader's :class:`~vgyro_gui.acquisition.protocol_common.SequenceCounter` and the
    loaders' :func:`find_gaps` both use it).

    - ``1 <= d <= max_gap + 1``: ``d`` slots (``d - 1`` frames missing);
    - ``d == 0``: 0 (a duplicate);
    - otherwise (a step back, or a jump beyond ``max_gap``): -1, a restart of the counter (the
      counter alone cannot place the frame: the reader asks the host clock, a loader counts 1).
    """
    steps = np.asarray(d, dtype=np.int64)
    return np.where((steps >= 1) & (steps <= max_gap + 1), steps, np.where(steps == 0, 0, -1))


def counter_slot(d: int, max_gap: int) -> int:
    """:func:`counter_slots` of one step, without arrays: the live reader places each frame as it
    comes (1,000 a second from a 1 kHz board), and the array form costs ~8 us a call, the GIL held."""
    if 1 <= d <= max_gap + 1:
        return int(d)
    return 0 if d == 0 else -1


def _seq_steps(seq: np.ndarray) -> np.ndarray:
    """Steps of the sequence counter, by :func:`counter_slots` at the narrowest width holding every
    value (2^8, 2^16, 2^32; a gap of up to half that width): a restart is returned as -1."""
    raw = np.diff(seq.astype(np.int64))
    top = int(seq.max()) if len(seq) else 0
    modulus = next((m for m in _SEQ_MODULI if top < m), None)
    if modulus is None:  # beyond 32 bits: the numbers are unwrapped already
        return np.where(raw >= 1, raw, np.where(raw == 0, 0, -1))
    return counter_slots(np.mod(raw, modulus), modulus // 2 - 1)


def seq_positions(seq: ArrayLike) -> np.ndarray:
    """Sample positions (0, 1, ...) implied by a sequence counter: lost frames leave holes.

    Steps are unwrapped as in :func:`find_gaps`; a restart of the counter counts as one step.
    Divided by the rate, this is the time axis of a recording that has ``seq`` but no ``t``.
    """
    steps = _seq_steps(np.asarray(seq))
    return np.concatenate([[0], np.cumsum(np.where(steps >= 1, steps, 1))])


def gap_threshold(dt: np.ndarray) -> float:
    """The step [s] beyond which a step of ``dt`` (the steps of a time column) is a gap:
    :data:`GAP_PERIODS` times the clock's usual longest step (see :data:`SPREAD_QUANTILE`)."""
    core = dt[dt <= 2.0 * float(np.quantile(dt, 0.25))]
    if not core.size:
        return GAP_PERIODS * float(np.quantile(dt, SPREAD_QUANTILE))
    return GAP_PERIODS * float(np.quantile(core, SPREAD_QUANTILE, overwrite_input=True))  # core is ours


def find_gaps(
    t: ArrayLike, seq: ArrayLike | None = None, period: float | None = None, threshold: float | None = None
) -> tuple[Gap, ...]:
    """Gaps in a recording.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in s, strictly increasing. A step beyond :func:`gap_threshold` (1.5 times the
        clock's usual longest step) is a gap.
    seq : array_like of int, shape (N,), optional
        Frame sequence numbers: a step other than +1 (after unwrapping at 2^8, 2^16 or 2^32) is a
        gap.
    period : float, optional
        The mean sample period [s] to count the missing samples of a gap with (``rint(step /
        period) - 1``); the mean step inside the gap-free stretches when not given.
    threshold : float, optional
        :func:`gap_threshold` of ``t``'s steps, when the caller has it (the loader, for the clock too).

    Returns
    -------
    tuple of Gap
        In row order.
    """
    times = np.asarray(t, dtype=np.float64)
    if len(times) < 2:
        return ()
    dt = np.diff(times)
    threshold = gap_threshold(dt) if threshold is None else threshold
    period = float(dt[dt <= threshold].mean()) if period is None else float(period)
    # the missing samples of each step beyond the threshold only (few): no more arrays of the
    # record's length than dt (an overnight record at 1 kHz has 4.3e7 steps)
    jumps = np.flatnonzero(dt > threshold)
    missing = np.maximum(np.rint(dt[jumps] / period) - 1, 1).astype(np.int64)
    if seq is not None:
        steps = _seq_steps(np.asarray(seq))
        counted = np.zeros(len(dt), dtype=np.int64)
        counted[jumps] = missing
        jumps = np.flatnonzero((counted > 0) | (steps != 1))
        missing = np.maximum(counted[jumps], np.maximum(steps[jumps] - 1, 0))
    return tuple(
        Gap(int(i) + 1, float(times[i]), float(times[i + 1]), int(k)) for i, k in zip(jumps, missing)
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
        :data:`GAP_PERIODS` periods (their times on the grid), at most :data:`MAX_FILLED_ROWS` in
        all: a step that would pass that (a clock that jumped to the Unix epoch, 1.7e9 s, asked for
        1.7e11 rows), a step back, or a time that is not finite is a restart of the stream: its
        frames follow on the grid without NaN rows (the filters run on from where they were), and
        the memory stays that of the block.
    """
    times = np.asarray(t, dtype=np.float64)
    rows = np.asarray(values, dtype=np.float64).reshape(len(times), -1)
    if times.size == 0:
        return times, rows
    start = times[0] if previous_t is None else float(previous_t)
    with np.errstate(invalid="ignore", over="ignore"):
        steps = np.diff(np.concatenate([[start], times])) * rate_hz  # in periods
        wanted = np.where(steps > GAP_PERIODS, np.maximum(np.rint(steps) - 1, 1), 0)
    wanted = np.where(np.isfinite(wanted) & (wanted <= MAX_FILLED_ROWS), wanted, 0)
    if previous_t is None:
        wanted[0] = 0
    if not wanted.any():
        return times, rows
    missing = wanted.astype(np.int64)
    missing[np.cumsum(missing) > MAX_FILLED_ROWS] = 0  # the block's rows in all stay bounded too
    positions = np.arange(times.size) + np.cumsum(missing)
    size = int(positions[-1]) + 1
    grid = np.full((size, rows.shape[1]), np.nan)
    grid[positions] = rows
    grid_t = np.empty(size)
    grid_t[positions] = times  # the frames keep their own times; each NaN row is on its frame's grid
    filled = np.flatnonzero(missing)
    for index in filled:
        before = positions[index] - missing[index]
        grid_t[before : positions[index]] = times[index] - np.arange(missing[index], 0, -1) / rate_hz
    return grid_t, grid
