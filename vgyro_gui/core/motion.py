"""Motion in a gyro recording: stretches where a rate is far beyond the record's own static noise.

The noise analysis is meant for a sensor at rest; a record with turns between its static stretches
analysed whole reports the turns as noise. This module finds the turns, so an analysis can say so
(``data_quality.motion``) and, with ``--segment static``, keep only the static stretches.

Rule, per gyro, from the record itself (no sensor data sheet):

- the rest level ``b``: the median of the gyro's samples (its bias; the record is mostly at rest);
- the static spread ``s``: 1.4826 x the median absolute deviation from ``b`` (the standard deviation
  for Gaussian noise; untouched by motion on up to half the samples, and it includes the slow drift of
  a long static record, so drift is not taken for motion), at least the output's quantum (a quantized
  output mostly constant has a MAD of 0);
- a row's excursion ``z``: the largest ``|x - b| / s`` over the gyros.

A motion stretch is a run of rows with ``z >`` :data:`EDGE_SIGMAS` (its edges: where the rate leaves
and rejoins its rest level's noise; dips below it shorter than :data:`BRIDGE_S` are bridged) holding
at least :data:`MIN_MOVING` rows with ``z >`` :data:`MOTION_SIGMAS` (sustained: the spike rule of
:mod:`vgyro_gui.core.spikes` takes runs of up to ``WINDOW // 2`` = 5 outlying samples as spikes, so a
longer one is motion). Stretches less than :data:`MIN_STATIC_S` apart are one.

Why these numbers: for Gaussian noise ``P(|z| > 10) = 1.5e-23`` per sample, so a static record has no
motion even with heavy tails and several dozen gyros; real static records seen (six ADIS16405 records
of 3 h at 100 Hz; the MIMU4444's static stretches) stay below 6, while a knock of one ADIS16405
(17 deg/s, 0.1 s) reaches 47. The edge at 3 sigmas is where a sample of one gyro stops being all but
surely noise (0.27 % of static samples exceed it; isolated ones do not join a stretch). A turn that
reverses or rings passes through zero rate within a few samples (0.1 s: at 62.5 Hz, 6 samples;
static samples beyond the edge come one in 370 per gyro, so a bridge rarely carries a stretch's edge
more than a few samples into a rest). A rest shorter than 1 s between two motions leaves too little
to analyse (an Allan deviation needs taus of seconds). The rule assumes the record is mostly at rest
(more than half of each gyro's samples); a record mostly in motion has no static noise to measure
it by. Nothing here was tuned on a recording (tests/core/test_motion.py checks it on the MIMU4444
and on simulated turns).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.spikes import WINDOW, median, quantum

#: excursion (static sigmas) a moving sample exceeds
MOTION_SIGMAS = 10.0
#: excursion (static sigmas) where a motion stretch starts and ends
EDGE_SIGMAS = 3.0
#: fewest samples beyond MOTION_SIGMAS in a motion stretch (longer than the spike rule's runs)
MIN_MOVING = WINDOW // 2 + 1
#: longest dip below the edge inside a motion stretch, s (a turn passing through zero rate)
BRIDGE_S = 0.1
#: shortest rest between two motion stretches, s (shorter: one stretch)
MIN_STATIC_S = 1.0
_MAD_TO_SIGMA = 1.4826
#: stretches listed in a note at most
NOTE_STRETCHES = 5


@dataclass(frozen=True)
class Motion:
    """The motion stretches of a record.

    Attributes
    ----------
    starts, stops : ndarray of int (S,)
        First row and one past the last row of each stretch, in order.
    peaks : ndarray (S,)
        Largest ``|rate - rest level|`` in each stretch, deg/s.
    peak_gyros : ndarray of int (S,)
        Gyro column of that peak.
    rest : ndarray (n,)
        Each gyro's rest level ``b``, deg/s.
    spread : ndarray (n,)
        Each gyro's static spread ``s``, deg/s (0 for a constant gyro, left out).
    rows : int
        Rows of the record.
    """

    starts: np.ndarray
    stops: np.ndarray
    peaks: np.ndarray
    peak_gyros: np.ndarray
    rest: np.ndarray
    spread: np.ndarray
    rows: int

    @property
    def count(self) -> int:
        return int(self.starts.size)

    @property
    def moving_rows(self) -> int:
        """Rows inside the motion stretches."""
        return int(np.sum(self.stops - self.starts))

    def moving(self) -> np.ndarray:
        """Boolean (rows,), True inside a motion stretch (one byte a row: no count array of the
        record's length, 0.35 GB of int64 at 12 h x 1 kHz)."""
        out = np.zeros(self.rows, dtype=bool)
        for start, stop in zip(self.starts.tolist(), self.stops.tolist()):
            out[start:stop] = True
        return out

    def static_stretches(self) -> list[tuple[int, int]]:
        """(start, stop) rows of each stretch between the motions (stop exclusive; none empty)."""
        edges = [0, *np.column_stack([self.starts, self.stops]).ravel().tolist(), self.rows]
        return [(a, b) for a, b in zip(edges[::2], edges[1::2]) if b > a]

    def to_list(self, t: np.ndarray, names: tuple[str, ...]) -> list[dict[str, object]]:
        """JSON-ready ``[{t_start_s, t_end_s, peak_deg_s, peak_gyro}, ...]`` for the rows' times ``t``."""
        return [
            {
                "t_start_s": float(t[a]),
                "t_end_s": float(t[b - 1]),
                "peak_deg_s": float(p),
                "peak_gyro": names[g],
            }
            for a, b, p, g in zip(self.starts, self.stops, self.peaks, self.peak_gyros)
        ]

    def note(self, t: np.ndarray, names: tuple[str, ...], static_only: bool = False) -> str:
        """'motion: 3 stretches (41.2 s of 600 s), ...' for the user ("" when there is none)."""
        if not self.count:
            return ""
        seconds = float(np.sum(t[self.stops - 1] - t[self.starts]))
        span = float(t[-1] - t[0]) if len(t) > 1 else 0.0
        shown = ", ".join(
            f"{t[a]:.3f}-{t[b - 1]:.3f} s (peak {p:.4g} deg/s, {names[g]})"
            for a, b, p, g in list(zip(self.starts, self.stops, self.peaks, self.peak_gyros))[:NOTE_STRETCHES]
        )
        more = f", and {self.count - NOTE_STRETCHES} more" if self.count > NOTE_STRETCHES else ""
        what = (
            "left out (--segment static)"
            if static_only
            else "analysed as noise: --segment static keeps the static stretches only"
        )
        return (
            f"motion: {self.count} stretch{'es' if self.count > 1 else ''} where a rate is more than "
            f"{MOTION_SIGMAS:g} static sigmas off its rest level ({seconds:.4g} s of {span:.4g} s): "
            f"{shown}{more}; {what}"
        )


def _runs(flags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(starts, stops) of the runs of True in a 1-D boolean array."""
    edges = np.diff(flags.view(np.int8), prepend=np.int8(0), append=np.int8(0))  # int8: 1 byte a row
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def _counts(flags: np.ndarray, starts: np.ndarray, stops: np.ndarray) -> np.ndarray:
    """How many of ``flags`` are True in each run ``starts[k]:stops[k]`` (non-empty, in order, apart):
    sums over the runs' bounds only, no cumulative count of the record's length."""
    if starts.size == 0:
        return np.zeros(0, dtype=np.int64)
    padded = np.append(flags, False).view(np.int8)  # a stop may be the record's end
    return np.add.reduceat(padded, np.column_stack([starts, stops]).ravel(), dtype=np.int64)[::2]


#: rows of the excursion computed at a time (its work array: this many rows of the gyros used, 0.5 MB each)
_ROWS = 1 << 16


def _excursion(x: np.ndarray, used: np.ndarray, rest: np.ndarray, spread: np.ndarray) -> np.ndarray:
    """Each row's excursion ``z`` (N,): the largest ``|x - b| / s`` over the ``used`` gyros, NaN cells left
    out (a row of NaN only: NaN, not beyond), a block of :data:`_ROWS` rows at a time, so an overnight
    record needs no second copy of its samples."""
    z = np.empty(len(x))
    columns = np.flatnonzero(used)
    for start in range(0, len(x), _ROWS):
        dev = x[start : start + _ROWS, columns] - rest[used]
        np.abs(dev, out=dev)
        dev /= spread[used]
        np.fmax.reduce(dev, axis=1, out=z[start : start + _ROWS])
    return z


def _rest_and_spread(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each column's median and static spread (module docstring), NaN samples left out."""
    rest = np.zeros(x.shape[1])
    spread = np.zeros(x.shape[1])
    for g in range(x.shape[1]):
        column = x[:, g][np.isfinite(x[:, g])]
        if column.size < 2 or column.min() == column.max():
            continue
        rest[g] = median(column)
        step = quantum(column)
        np.abs(np.subtract(column, rest[g], out=column), out=column)  # its own copy: no second one
        spread[g] = max(_MAD_TO_SIGMA * median(column), step)
    return rest, spread


def find_motion(data: np.ndarray, rate_hz: float) -> Motion:
    """The motion stretches of rates ``data`` (N,) or (N, n), deg/s, at ``rate_hz`` [Hz], rows taken
    as evenly spaced (NaN cells count as at rest). See the module docstring for the rule."""
    x = np.asarray(data, dtype=np.float64)
    x = x.reshape(len(x), -1)
    rest, spread = _rest_and_spread(x)
    used = spread > 0
    rows = len(x)
    if not used.any() or rows == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Motion(empty, empty, np.zeros(0), empty, rest, spread, rows)
    z = _excursion(x, used, rest, spread)
    bridge = max(2, int(round(BRIDGE_S * rate_hz)))
    starts, stops = _runs(z > EDGE_SIGMAS)
    if starts.size > 1:  # a turn passing through zero rate dips below the edge for a moment
        close = starts[1:] - stops[:-1] < bridge
        starts = starts[np.concatenate([[True], ~close])]
        stops = stops[np.concatenate([~close, [True]])]
    keep = _counts(z > MOTION_SIGMAS, starts, stops) >= MIN_MOVING
    starts, stops = starts[keep], stops[keep]
    if starts.size > 1:  # join stretches less than MIN_STATIC_S apart
        apart = starts[1:] - stops[:-1] >= MIN_STATIC_S * rate_hz
        starts = starts[np.concatenate([[True], apart])]
        stops = stops[np.concatenate([apart, [True]])]
    peaks, peak_gyros = np.zeros(starts.size), np.zeros(starts.size, dtype=np.int64)
    columns = np.flatnonzero(used)
    for k, (a, b) in enumerate(zip(starts, stops)):
        off = np.nan_to_num(np.abs(x[a:b, columns] - rest[columns]), nan=0.0)
        row, col = np.unravel_index(int(np.argmax(off)), off.shape)
        peaks[k], peak_gyros[k] = off[row, col], columns[col]
    return Motion(starts.astype(np.int64), stops.astype(np.int64), peaks, peak_gyros, rest, spread, rows)
