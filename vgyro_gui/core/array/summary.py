"""The array summary of a noise analysis: per board axis, the spread of N, B and K over the IMUs
(min, median, max of the identified values) and the correlation between the IMUs on that axis.

A board axis of an IMU whose map picks one channel (a signed permutation) has that channel's terms
(a sign changes no Allan deviation), so its analysis is reused; an axis that mixes an IMU's gyros is
analysed as mapped. The correlation is computed on the mapped rates as the analysis computes its own
(:func:`~vgyro_gui.core.correlation.correlation_matrix`, its detrend order).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from vgyro_gui.core.analysis import AnalysisSettings, GyroAnalysis, analysed_gyros, analyze_array
from vgyro_gui.core.array.board import AxisChannels, Board
from vgyro_gui.core.correlation import correlation_matrix
from vgyro_gui.core.noise.terms import TERM_INFO

#: the terms whose spread is summarised: N, B, K
SPREAD_TERMS = ("angle_random_walk", "bias_instability", "rate_random_walk")


@dataclass(frozen=True)
class Spread:
    """One term over the IMUs of an axis, in its customary unit: ``values`` per IMU (None where not
    identified); ``minimum``, ``median``, ``maximum`` of the identified ones (None when none is)."""

    term: str
    unit: str
    values: tuple[float | None, ...]
    minimum: float | None
    median: float | None
    maximum: float | None

    @property
    def identified(self) -> int:
        return sum(v is not None for v in self.values)


@dataclass(frozen=True, eq=False)
class AxisSummary:
    """One board axis: its ``channels``, a :class:`Spread` per term of :data:`SPREAD_TERMS`, and the
    ``correlation`` (n_imus, n_imus) between the IMUs' rates on it."""

    channels: AxisChannels
    spreads: tuple[Spread, ...]
    correlation: np.ndarray

    @property
    def axis(self) -> str:
        return self.channels.axis

    @property
    def mean_correlation(self) -> float:
        """The mean of the off-diagonal correlations (NaN for one IMU)."""
        n = self.correlation.shape[0]
        if n < 2:
            return float("nan")
        return float((np.nansum(self.correlation) - np.trace(self.correlation)) / (n * (n - 1)))


def spread(term: str, values: list[float | None]) -> Spread:
    """The :class:`Spread` of ``values`` (customary units, None = not identified)."""
    known = [v for v in values if v is not None]
    if not known:
        return Spread(term, TERM_INFO[term].unit, tuple(values), None, None, None)
    return Spread(term, TERM_INFO[term].unit, tuple(values), min(known), float(np.median(known)), max(known))


def board_summary(
    recording, board: Board, analysis, settings: AnalysisSettings | None = None
) -> tuple[AxisSummary, ...]:
    """The summary per board axis of ``analysis`` (the ``RecordingAnalysis`` of ``recording``'s
    gyros with ``settings``, default ``AnalysisSettings()``).

    Raises
    ------
    DataError
        A channel of the board that is not a gyro of the recording.
    """
    axes = board.axes(tuple(recording.names), str(recording.path) if recording.path else "the recording")
    settings = AnalysisSettings() if settings is None else settings
    by_name = {g.name: g for g in analysis.gyros}
    data, rate_hz = analysed_gyros(recording, settings)
    out = []
    for channels in axes:
        rates = channels.rates(data)
        gyros: list[GyroAnalysis | None] = [
            None if signed is None else by_name[signed[0]] for signed in channels.signed
        ]
        mixed = [i for i, g in enumerate(gyros) if g is None]
        if mixed:  # analysed as mapped; the data are detrended already
            own = analyze_array(
                rates[:, mixed],
                rate_hz,
                [channels.labels[i] for i in mixed],
                replace(settings, detrend_order=None),
            )
            for i, g in zip(mixed, own.gyros):
                gyros[i] = g
        spreads = tuple(
            spread(term, [g.joint.terms[term].value for g in gyros if g is not None]) for term in SPREAD_TERMS
        )
        out.append(
            AxisSummary(channels, spreads, correlation_matrix(rates, settings.correlation_detrend_order))
        )
    return tuple(out)
