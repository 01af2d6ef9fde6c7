"""The data types of a recording: :class:`Recording`, its :class:`Gap` s and its :class:`Clock`.

These are core's types (every analysis takes a :class:`Recording`); :mod:`vgyro_gui.io` builds them:
:func:`vgyro_gui.io.loader.load_recording` (which re-exports :class:`Recording`, where GUIDE documents
it), :func:`vgyro_gui.io.sources.open_recording` for bags, :func:`vgyro_gui.io.gaps.find_gaps` and
:func:`vgyro_gui.io.clock.measure_clock`, and the live session for the live stream. A Recording's
arrays are read-only views; an analysis or a fusion never changes it, which is what lets
:func:`vgyro_gui.core.gridded.spikes_of` remember each recording's spikes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vgyro_gui.errors import DataError

__all__ = ["Clock", "Gap", "Recording", "grid_positions"]


@dataclass(frozen=True)
class Gap:
    """A jump in ``t`` or ``seq`` between rows ``index - 1`` and ``index``.

    Attributes
    ----------
    index : int
        Row of the first sample after the gap.
    t_before, t_after : float
        Times of the samples either side, in s.
    missing : int
        Estimated number of samples lost (0 when the sequence counter restarted without a jump
        in time).
    """

    index: int
    t_before: float
    t_after: float
    missing: int


def grid_positions(samples: int, gaps: tuple[Gap, ...]) -> np.ndarray:
    """Each sample's index on the regular sample grid: its row plus the samples missing before it.

    Parameters
    ----------
    samples : int
        Rows of the recording.
    gaps : tuple of Gap
        Its gaps (``missing`` samples lost before row ``index``).

    Returns
    -------
    ndarray of int64, shape (samples,)
        Strictly increasing, starting at 0; the grid has ``positions[-1] + 1`` slots.
    """
    shift = np.zeros(samples, dtype=np.int64)
    for gap in gaps:
        shift[gap.index] += gap.missing
    return np.arange(samples, dtype=np.int64) + np.cumsum(shift)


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


def _frozen(array: NDArray | None, dtype: type) -> NDArray | None:
    if array is None:
        return None
    view: NDArray = np.asarray(array, dtype=dtype).view()
    view.flags.writeable = False
    return view


@dataclass(frozen=True, eq=False)
class Recording:
    """A gyro-array recording, validated, as rates in deg/s.

    Attributes
    ----------
    path : Path or None
        The file it came from.
    t : ndarray, shape (N,)
        Time of each sample in s, strictly increasing.
    gyros : ndarray, shape (N, n)
        Rates in deg/s, one column per gyro.
    names : tuple of str
        Gyro column names.
    rate_hz : float
        Nominal sample rate in Hz.
    host_t, seq : ndarray or None
        Host arrival time (s) and frame sequence number of each sample, when recorded.
    gaps : tuple of Gap
        Jumps in ``t`` or ``seq``.
    units, data_type : str
        What the file held before conversion (e.g. ``rad/s``, ``delta-angle``).
    comments : tuple of str
        The file's ``#`` comment lines.
    warnings : tuple of str
        What a user should know about how the file was read.
    clock : Clock or None
        What the time column says (mean rate over gap-free stretches, jitter); None without ``t``.
    aux : mapping of str to ndarray
        Auxiliary channels by column name, shape (N,), as read: accelerometer (``acc*``, m/s^2),
        temperature (``temp*``, degC), magnetometer (``mag*``, uT); see :func:`aux_unit`.
    """

    path: Path | None
    t: NDArray[np.float64]
    gyros: NDArray[np.float64]
    names: tuple[str, ...]
    rate_hz: float
    host_t: NDArray[np.float64] | None = None
    seq: NDArray[np.int64] | None = None
    gaps: tuple[Gap, ...] = ()
    units: str = "deg/s"
    data_type: str = "rate"
    comments: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    clock: Clock | None = None
    aux: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        gyros = np.asarray(self.gyros, dtype=np.float64)
        gyros = gyros.reshape(len(gyros), -1)
        object.__setattr__(self, "gyros", _frozen(gyros, np.float64))
        object.__setattr__(self, "t", _frozen(self.t, np.float64))
        object.__setattr__(self, "host_t", _frozen(self.host_t, np.float64))
        object.__setattr__(self, "seq", _frozen(self.seq, np.int64))
        object.__setattr__(self, "names", tuple(self.names))
        if len(self.names) != gyros.shape[1]:
            raise ValueError(f"{len(self.names)} names for {gyros.shape[1]} gyro columns")
        aux = {str(k): _frozen(v, np.float64) for k, v in self.aux.items()}
        object.__setattr__(self, "aux", aux)
        for extra in (self.t, self.host_t, self.seq, *aux.values()):
            if extra is not None and extra.shape != (len(gyros),):
                raise ValueError(f"a column of shape {extra.shape} for {len(gyros)} samples")

    @property
    def samples(self) -> int:
        """Number of samples N."""
        return int(self.gyros.shape[0])

    @property
    def n_gyros(self) -> int:
        """Number of gyros n."""
        return int(self.gyros.shape[1])

    def gyro(self, which: int | str) -> NDArray[np.float64]:
        """The rates of one gyro in deg/s, by column index or name (read-only, shape (N,))."""
        if isinstance(which, str):
            if which not in self.names:
                raise DataError(f"no gyro named '{which}' (the gyros are {', '.join(self.names)})")
            which = self.names.index(which)
        return self.gyros[:, which]

    def on_grid(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """The recording on its regular sample grid, NaN where samples are missing.

        Returns
        -------
        t_grid : ndarray (M,)
            ``t[0] + k / rate_hz`` [s], M = rows + samples missing in the gaps.
        data : ndarray (M, n)
            Rates in deg/s; NaN rows for the missing samples (NaN cells already in ``gyros``, e.g.
            one gyro's despiked sample, stay NaN).
        present : ndarray of bool (M,)
            True where the recording has the sample.

        Without gaps: ``t_grid`` is ``t`` and ``data`` is ``gyros`` itself (no copy).
        """
        if not self.gaps:
            return self.t, self.gyros, np.ones(self.samples, dtype=bool)
        positions = grid_positions(self.samples, self.gaps)
        size = int(positions[-1]) + 1
        data = np.full((size, self.n_gyros), np.nan)
        data[positions] = self.gyros
        present = np.zeros(size, dtype=bool)
        present[positions] = True
        return float(self.t[0]) + np.arange(size) / self.rate_hz, data, present

    @property
    def missing(self) -> int:
        """Samples missing in the gaps (the grid has ``samples + missing`` slots)."""
        return int(sum(gap.missing for gap in self.gaps))

    def longest_segment(self) -> Recording:
        """The longest gap-free part (the first of equal ones), or this recording if it has no gap.

        Its ``warnings`` end with 'using the longest gap-free segment: rows A-B of N' (1-based rows
        of this recording, inclusive).
        """
        if not self.gaps:
            return self
        bounds = [0, *(gap.index for gap in self.gaps), self.samples]
        lengths = np.diff(bounds)
        best = int(np.argmax(lengths))
        start, stop = bounds[best], bounds[best + 1]
        note = (
            f"using the longest gap-free segment: rows {start + 1}-{stop} of {self.samples} "
            f"(t = {self.t[start]:.3f} to {self.t[stop - 1]:.3f} s; the recording has "
            f"{len(self.gaps)} gap{'s' if len(self.gaps) > 1 else ''})"
        )
        return replace(
            self,
            t=self.t[start:stop],
            gyros=self.gyros[start:stop],
            host_t=None if self.host_t is None else self.host_t[start:stop],
            seq=None if self.seq is None else self.seq[start:stop],
            aux={k: v[start:stop] for k, v in self.aux.items()},
            gaps=(),
            warnings=(*self.warnings, note),
        )
