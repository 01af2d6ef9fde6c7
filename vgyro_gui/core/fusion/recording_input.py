"""The one recording -> fusion policy, shared by ``vgyro fuse`` and the Fusion tab.

:func:`fusion_input` cuts a :class:`FusionInput` from a :class:`~vgyro_gui.core.recording.Recording`
(the regular grid with NaN for the missing samples, the segment, the spikes; the gaps and spikes
policy is :mod:`vgyro_gui.core.gridded`'s, as for the analysis); :func:`fuse_input` runs
:func:`~vgyro_gui.core.fusion.pipeline.fuse` on it; :func:`fuse_recording` does both.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from vgyro_gui.core.duplicates import check_distinct
from vgyro_gui.core.failures import computing
from vgyro_gui.core.fusion.options import MIN_SAMPLES, FusionOptions, FusionResult, PartialCallback
from vgyro_gui.core.fusion.pipeline import RowsCallback, fuse
from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.core.gridded import DataQuality, prepare
from vgyro_gui.core.noise.terms import NoiseTerms
from vgyro_gui.core.progress import ProgressCallback
from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError

__all__ = ["FusionInput", "fuse_input", "fuse_recording", "fusion_input", "writeable_samples"]


@dataclass(frozen=True)
class FusionInput:
    """What a fusion runs on, cut from a ``Recording`` by :func:`fusion_input`.

    ``data`` (N, n) deg/s, ``t`` (N,) s (empty after :meth:`without_times`), ``names``, ``rate_hz``,
    ``path`` (the file or None);
    ``note`` says what the policy did (gaps, spikes, the segment; empty for a clean recording);
    ``warnings`` are the recording's, with the segment's own; ``quality`` the gaps and spikes. With
    gaps, ``data`` has NaN rows (and cells, despiked) on the regular grid ``t``. ``at_rest`` (N,) is
    True on the rows outside the motion found (None: all).
    """

    data: np.ndarray
    t: np.ndarray
    names: tuple[str, ...]
    rate_hz: float
    path: Path | None = None
    note: str = ""
    warnings: tuple[str, ...] = ()
    quality: DataQuality | None = None
    at_rest: np.ndarray | None = None

    @property
    def samples(self) -> int:
        return int(self.data.shape[0])

    def first(self, samples: int) -> FusionInput:
        """This input cut to its first ``samples`` grid rows (``data``, ``t`` and ``at_rest``)."""
        at_rest = None if self.at_rest is None else self.at_rest[:samples]
        return replace(self, data=self.data[:samples], t=self.t[:samples], at_rest=at_rest)

    def without_times(self) -> FusionInput:
        """This input with an empty ``t`` and no ``quality`` (whose motion times are the time column),
        for a caller that writes no rows and has taken what it needs of ``quality`` (``vgyro fuse``
        without ``--output``): once the recording is let go too, the time column's memory is (12 h at
        1 kHz: 0.35 GB). Nothing of :func:`fuse_input` reads either."""
        return replace(self, t=np.empty(0), quality=None)


def fusion_input(
    recording: Recording, samples: int | None = None, *, segment: str = "all", despike: bool = False
) -> FusionInput:
    """The recording → fusion policy, shared by ``vgyro fuse`` and the Fusion tab: at least 2 gyros;
    every sample on the regular grid with NaN rows for the missing ones (``segment="longest"``: the
    longest gap-free segment; ``"static"``: the static stretches); spikes removed as NaN cells with
    ``despike``; at least
    :data:`~vgyro_gui.core.fusion.options.MIN_SAMPLES` samples present, then the first ``samples``
    grid rows when given.

    Raises
    ------
    DataError
        Naming the file: too few gyros, too few samples, more gap than data, or ``samples`` out of
        range.
    """
    where = f"{recording.path}: " if recording.path is not None else ""
    if recording.n_gyros < 2:
        raise DataError(f"{where}fusion needs at least 2 gyro columns, the file has {recording.n_gyros}")
    prepared = prepare(recording, segment, despike)
    used = prepared.recording
    note = "; ".join(prepared.notes)
    if prepared.quality.samples_used < MIN_SAMPLES:
        part = "the file has"
        if segment == "longest" and recording.gaps:
            part = "this segment has"
        elif segment == "static":
            part = "its static stretches have"
        raise DataError(
            f"{where}fusion needs at least {MIN_SAMPLES} samples, {part} {prepared.quality.samples_used}"
        )
    data, t = prepared.data, prepared.t
    at_rest = None if prepared.moving is None else ~prepared.moving
    if samples is not None:
        if not MIN_SAMPLES <= samples <= len(data):
            raise DataError(
                f"{where}--samples {samples}: must be {MIN_SAMPLES} to {len(data)}"
                " (the samples in the file, gaps included)"
            )
    names, warnings, rate = tuple(used.names), tuple(used.warnings), float(used.rate_hz)
    whole = FusionInput(data, t, names, rate, used.path, note, warnings, prepared.quality, at_rest)
    return whole if samples is None else whole.first(samples)


def fuse_input(
    given: FusionInput,
    options: FusionOptions | None = None,
    terms: Sequence[NoiseTerms | GyroTermsUsed] | None = None,
    progress: ProgressCallback | None = None,
    *,
    correlation: np.ndarray | None = None,
    computed_correlation: np.ndarray | None = None,
    on_partial: PartialCallback | None = None,
    on_rows: RowsCallback | None = None,
    overwrite_data: bool = False,
) -> FusionResult:
    """:func:`~vgyro_gui.core.fusion.pipeline.fuse` on a :class:`FusionInput` -> ``FusionResult``
    (``overwrite_data``: ``given.data`` detrended in place, see ``fuse``: also when it is the
    recording's own read-only samples, :func:`writeable_samples`, so the caller gives up the recording),
    after refusing two of its gyros that are one sensor recorded twice
    (:func:`~vgyro_gui.core.duplicates.check_distinct`, on its rows at rest); a ``DataError`` from
    either is prefixed with the file's path."""
    try:
        check_distinct(given.data, given.names, given.at_rest)
        with computing("the fusion"):  # the Kalman filter's or the ARMA fit's failure: one line
            return fuse(
                writeable_samples(given.data) if overwrite_data else given.data,
                given.rate_hz,
                given.names,
                FusionOptions() if options is None else options,
                terms,
                progress,
                correlation=correlation,
                computed_correlation=computed_correlation,
                on_partial=on_partial,
                on_rows=on_rows,
                overwrite_data=overwrite_data,
            )
    except DataError as exc:
        if given.path is None:
            raise
        raise DataError(f"{given.path}: {exc}") from None


def writeable_samples(data: np.ndarray) -> np.ndarray:
    """``data`` as a writeable array of the same memory: a :class:`~vgyro_gui.core.recording.Recording`'s
    samples (and so ``fusion_input``'s of a recording without gaps) are a read-only view of the array the
    reader made, and :func:`fuse_input` with ``overwrite_data`` detrends them in place (measured, 12 h x 3
    at 1 kHz: 1.04 GB fewer than the detrended copy ``fuse`` otherwise makes). ``data`` itself when that
    array is not writeable, or not an array's own memory (a file mapped read-only, a buffer)."""
    if data.flags.writeable:
        return data
    owner = data
    while isinstance(owner.base, np.ndarray):
        owner = owner.base
    if owner.base is not None or not owner.flags.writeable:
        return data
    view = data.view()
    view.flags.writeable = True
    return view


def fuse_recording(
    recording: Recording,
    options: FusionOptions | None = None,
    terms: Sequence[NoiseTerms | GyroTermsUsed] | None = None,
    progress: ProgressCallback | None = None,
    *,
    samples: int | None = None,
    segment: str = "all",
    despike: bool = False,
) -> FusionResult:
    """Fuse a ``Recording``: :func:`fusion_input` then :func:`fuse_input` -> ``FusionResult``."""
    return fuse_input(
        fusion_input(recording, samples, segment=segment, despike=despike), options, terms, progress
    )
