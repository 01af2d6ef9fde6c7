"""What the Fusion tab's plots need of a run, computed in the fusion's worker: nothing of the record's
length is left for the GUI thread.

Measured before (``tests/benchmarks/bench_open_to_results.py --hours 8`` with the GUI thread under
cProfile): the first partial drew the raw drift of 3 x 2.88e6 samples and read three running 1-sigmas
(1.8 s), the finished run drew the outputs full-length, the ARMA prediction and the mean's 1-sigma (1.1
s), all on the GUI thread, which holds the GIL the filters need. Now :class:`RunDrawing`, fed each
``PartialFusion`` in the worker (the thread that calls ``on_partial``), builds:

- at the first partial, each gyro's drift (:class:`~vgyro_gui.gui.fusion.peak_levels.PeakLevels`, read
  once: the data do not change) and its running 1-sigma (:class:`RunStart`);
- at every partial, VG1's and VG2's :class:`~vgyro_gui.gui.fusion.preview.OutputPreview` from the samples
  new since the last, and a :class:`PreviewFrame`: their levels (which the GUI thread may read while the
  worker extends them, see :mod:`~vgyro_gui.gui.fusion.peak_levels`), and new small arrays of the rest;
- at the end (:meth:`RunDrawing.finish`), VG1's ARMA one-step prediction, the mean's running 1-sigma (row
  by row of the data, :data:`~vgyro_gui.gui.fusion.peak_levels.CHUNK` rows at a time), the outputs'
  frequency responses (:func:`response_curves`: 0.15 s of the GUI thread before), and a
  :class:`FinishedDrawing`: every level, read by the plots only for the bins in view.

So the run needs no output kept in the ``FusionResult`` (the tab fuses with ``keep_outputs=False``: the
workspace holds no record-length series of it, see :func:`slim_result`), and the GUI thread only slices
levels. A result with its outputs kept (a board's axes, ``fuse_board``) is drawn by :func:`drawing_of`, in
its worker too.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from vgyro_gui.core.fusion.comparison import frequency_responses
from vgyro_gui.core.fusion.options import FusionResult, PartialFusion
from vgyro_gui.core.fusion.tradeoff import SWEEP_MAX_SAMPLES
from vgyro_gui.gui.fusion.peak_levels import CHUNK, PeakLevels
from vgyro_gui.gui.fusion.preview import OutputPreview, RunningSums

#: the ARMA page shows this long after the warm-up, s (its samples are kept as they are: arma_detail)
ARMA_WINDOW_S = 30.0
#: points of the frequency-response curves
RESPONSE_POINTS = 400


@dataclass(frozen=True, eq=False)
class RunStart:
    """The part of a run known at its first partial: the record's length, rate and warm-up, each gyro's
    drift levels and running 1-sigma ``(k, std [deg/s])``."""

    samples: int
    rate_hz: float
    warmup: int
    drift: tuple[PeakLevels, ...]
    gyro_running: tuple[tuple[np.ndarray, np.ndarray], ...]


@dataclass(frozen=True, eq=False)
class PreviewFrame:
    """The outputs so far, to draw now: ``stage`` the filter running ("vg1", "vg2"), ``start`` (the same
    object for every frame of a run), and for "vg1" and "vg2" (those begun) the samples read ``seen``, the
    levels (the same objects for every frame, growing) and running 1-sigma ``(k, deg/s)``;
    ``compare_range`` the outputs' (min, max) after the warm-up, deg/s, None before any."""

    stage: str
    start: RunStart
    seen: dict[str, int]
    levels: dict[str, PeakLevels]
    running: dict[str, tuple[np.ndarray, np.ndarray]]
    compare_range: tuple[float, float] | None


@dataclass(frozen=True, eq=False)
class FinishedDrawing:
    """A finished run's drawing: ``start``; ``levels`` of "vg1", "vg2" and "arma" (VG1's one-step ARMA
    prediction); ``arma_detail`` the samples of VG1 and the prediction around the ARMA page's window, as
    levels of base 1; ``running`` of "mean", "vg1", "vg2"; ``compare_range`` as in :class:`PreviewFrame`;
    ``responses`` the outputs' :func:`response_curves`."""

    start: RunStart
    levels: dict[str, PeakLevels]
    arma_detail: dict[str, PeakLevels]
    running: dict[str, tuple[np.ndarray, np.ndarray]]
    compare_range: tuple[float, float] | None
    responses: tuple[np.ndarray, dict[str, np.ndarray]]


class RowMeans:
    """The plain mean of the gyros, row by row of ``fused`` (N, n), for :meth:`RunningSums.extend`: a
    slice is averaged when it is read (the (N,) mean is never held)."""

    def __init__(self, fused: np.ndarray) -> None:
        self.fused = fused

    def __len__(self) -> int:
        return self.fused.shape[0]

    def __getitem__(self, rows: slice) -> np.ndarray:
        return self.fused[rows].mean(axis=1)


class RunDrawing:
    """Builds a run's drawing in its worker (see the module docstring)."""

    def __init__(self) -> None:
        self.start: RunStart | None = None
        self._fused: np.ndarray | None = None
        self._previews: dict[str, OutputPreview] = {}
        self._vg1: np.ndarray | None = None  # VG1's whole output, while VG2 runs (the pipeline's own)

    def take(self, partial: PartialFusion) -> PreviewFrame:
        """Read the samples of ``partial`` new since the last one; the frame to draw now."""
        if self.start is None:
            self.start = run_start(partial.fused, partial.rate_hz, partial.warmup_samples)
            self._fused = partial.fused
        levels, running, seen = {}, {}, {}
        for key, x in (("vg1", partial.vg1), ("vg2", partial.vg2)):
            if x is None:
                continue
            if key not in self._previews:  # made once (setdefault made one every partial, to drop it)
                self._previews[key] = OutputPreview(self.start.samples, self.start.rate_hz, self.start.warmup)
            preview = self._previews[key]
            preview.extend(x)
            levels[key], running[key] = preview.levels, preview.running.curve()
            seen[key] = preview.levels.seen
        if partial.vg2 is not None:
            self._vg1 = partial.vg1
        return PreviewFrame(partial.stage, self.start, seen, levels, running, self._range())

    def finish(self, r: FusionResult) -> FinishedDrawing:
        """The finished drawing of ``r`` (with its outputs kept or not: :func:`slim_result`), the run whose
        partials this has taken (every sample of both outputs: the filters' last blocks end at the
        record's end). The mean's 1-sigma is read first, then the data are let go, then VG1's prediction
        is computed (its temporaries, 2 x N float64, never beside the data)."""
        assert self.start is not None and self._vg1 is not None and self._fused is not None
        start, vg1 = self.start, self._vg1
        for key in ("vg1", "vg2"):
            seen = self._previews[key].levels.seen if key in self._previews else 0
            if seen < start.samples:
                raise ValueError(f"the run's {key} partials end at sample {seen} of {start.samples}")
        mean = RunningSums(start.samples, start.warmup)
        mean.extend(RowMeans(self._fused))
        self._fused = self._vg1 = None
        prediction = r.arma.one_step_prediction(vg1)
        arma = PeakLevels(start.samples, start.rate_hz)
        arma.extend(prediction)
        detail = _arma_detail(start, {"vg1": vg1, "arma": prediction})
        running = {"mean": mean.curve(), **{k: p.running.curve() for k, p in self._previews.items()}}
        levels = {"vg1": self._previews["vg1"].levels, "vg2": self._previews["vg2"].levels, "arma": arma}
        return FinishedDrawing(start, levels, detail, running, self._range(), response_curves(r))

    def _range(self) -> tuple[float, float] | None:
        ranges = [p.range_after() for p in self._previews.values()]
        ranges = [x for x in ranges if x is not None]
        return (min(x[0] for x in ranges), max(x[1] for x in ranges)) if ranges else None


def response_curves(r: FusionResult) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """``(f [Hz], {output: |H(f)| / |H(0)|})`` of ``r``'s outputs from a common rate, from a hundredth of
    the lowest bandwidth up to Nyquist, :data:`RESPONSE_POINTS` frequencies."""
    low = min(r.vg1_bandwidth_hz, r.vg2_bandwidth_hz, r.bandwidth_hz) / 100
    freqs = np.geomspace(max(low, r.rate_hz * 1e-9), r.rate_hz / 2, RESPONSE_POINTS)
    dc = frequency_responses(r, np.array([0.0]))
    return freqs, {key: gain / dc[key][0] for key, gain in frequency_responses(r, freqs).items()}


def run_start(fused: np.ndarray, rate_hz: float, warmup: int) -> RunStart:
    """Each gyro's drift levels and running 1-sigma of ``fused`` (N, n) [deg/s]."""
    samples = fused.shape[0]
    drift, running = [], []
    for i in range(fused.shape[1]):
        levels = PeakLevels(samples, rate_hz)
        levels.extend(fused[:, i])
        sums = RunningSums(samples, warmup)
        sums.extend(fused[:, i])
        drift.append(levels)
        running.append(sums.curve())
    return RunStart(samples, float(rate_hz), warmup, tuple(drift), tuple(running))


def _arma_detail(start: RunStart, series: dict[str, np.ndarray]) -> dict[str, PeakLevels]:
    """The samples of ``series`` from half an ARMA window before the warm-up's end to one and a half
    after, as levels of base 1 (the ARMA page shows one window; a little panning keeps the samples)."""
    rate = start.rate_hz
    a = max(0, start.warmup - int(0.5 * ARMA_WINDOW_S * rate))
    b = min(start.samples, start.warmup + int(1.5 * ARMA_WINDOW_S * rate))
    detail = {}
    for key, x in series.items():
        levels = PeakLevels(b - a, rate, t0=a / rate, fine_bins=max(1, b - a))
        levels.extend(x[a:b])
        detail[key] = levels
    return detail


def drawing_of(r: FusionResult) -> FinishedDrawing:
    """The drawing of a result whose outputs were kept (``keep_outputs``: a board axis)."""
    drawing = RunDrawing()
    for stop in range(CHUNK, r.samples + CHUNK, CHUNK):  # in blocks, as the filters hand them over
        drawing.take(PartialFusion("vg1", r.fused, r.vg1[:stop], None, r.warmup_samples, r.rate_hz))
    drawing.take(PartialFusion("vg2", r.fused, r.vg1, r.vg2, r.warmup_samples, r.rate_hz))
    return drawing.finish(r)


def slim_result(r: FusionResult) -> FusionResult:
    """``r`` without its record-length arrays, for the workspace: no outputs, and of the data fused only
    the first rows the trade-off sweep reads (``tradeoff_sweep``: ``SWEEP_MAX_SAMPLES``; ``fused`` is then
    shorter than ``samples``). 12 h x 3 at 1 kHz: 1.04 GB fewer held after the run."""
    return replace(r, fused=np.array(r.fused[:SWEEP_MAX_SAMPLES]), mean=np.empty(0), vg1=np.empty(0),
                   vg2=np.empty(0))  # fmt: skip
