"""Live fusion: the Acquisition tab's stream through both virtual gyroscopes, drawn at ~20 Hz.

Blocks arrive on the GUI thread (:meth:`LiveFusion.feed`, new frames only) and go into a queue; a filter
thread runs them, those of each redraw period together, through two
:class:`~vgyro_gui.core.kalman.filter.StreamingFilter` (the models of the latest fusion run: the current
parameters) and writes the outputs into a preallocated window; a ``QTimer``
snapshots the window and redraws, so the display never runs per frame and a slow display never holds up
the filters. The plot and the 1-sigma line show the Fusion tab's display unit (:meth:`LiveFusion.set_units`).

While the page is hidden (another tab or page shown) the filters go on but nothing is drawn: three
curves of 60,000 points and their 1-sigma at 20 Hz took GUI-thread time from the Acquisition tab's
plots, which an operator watching them was waiting for; showing the page draws the newest outputs at once.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Sequence
from types import MappingProxyType

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QTimer, Signal
from PySide6.QtWidgets import QLabel, QVBoxLayout, QWidget

from vgyro_gui.core.kalman.filter import LinearGaussianModel, StreamingFilter
from vgyro_gui.gui.fusion.plots import MEAN_COLOR, VG1_COLOR, VG2_COLOR, curve, styled_plot
from vgyro_gui.gui.fusion.units import ShownRates
from vgyro_gui.io.gaps import fill_missing_rows

#: seconds of live output kept and drawn
WINDOW_S = 60.0
#: redraw period of the live plot, ms (20 Hz); the filter thread also takes the blocks that came in one
#: such period at once: a filter's cost per call is mostly fixed (the exact engine's calls on n x n
#: matrices until the gain has converged), so the reader's 10-sample blocks at 1 kHz x 24 gyros cost
#: 42-46 % of a core a filter, 50-sample ones 10-11 % (measured), and outputs faster than they are drawn
#: buy nothing
REDRAW_MS = 50
#: seconds after (re)starting the filters left out of the live 1-sigma (their start-up transient)
LIVE_WARMUP_S = 5.0
#: the rate of the stream may differ from the models' by this fraction
RATE_TOLERANCE = 0.01


class _Window:
    """The last ``capacity`` samples of t, mean, VG1, VG2 (single writer, readers copy under a lock)."""

    def __init__(self, capacity: int) -> None:
        self.capacity = capacity
        self.data = np.zeros((4, capacity))
        self.total = 0
        self.lock = threading.Lock()

    def write(self, rows: np.ndarray) -> None:
        """Append rows (4, k): t, mean, vg1, vg2."""
        rows = rows[:, -self.capacity :]
        k = rows.shape[1]
        with self.lock:
            start = self.total % self.capacity
            first = min(k, self.capacity - start)
            self.data[:, start : start + first] = rows[:, :first]
            self.data[:, : k - first] = rows[:, first:]
            self.total += k

    def snapshot(self) -> tuple[np.ndarray, int]:
        """(4, held) oldest first, and the total written."""
        with self.lock:
            held = min(self.total, self.capacity)
            start = (self.total - held) % self.capacity
            out = np.roll(self.data, -start, axis=1)[:, :held].copy()
            return out, self.total


class LiveFusion(QWidget):
    """The live page: mean, VG1 and VG2 of the last minute and their 1-sigma, fused as the data arrive.

    Signals
    -------
    status(str) : a one-line description of the live state (shown by the tab).
    """

    status = Signal(str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._models: tuple[LinearGaussianModel, LinearGaussianModel] | None = None
        self._columns: list[int] = []  # the stream's gyros the models fuse
        self._stream_gyros = 0  # gyros of the stream the models were picked from
        self._rate_hz = 0.0
        self._enabled = False
        self._queue: queue.Queue[tuple[np.ndarray, np.ndarray] | None] = queue.Queue()
        self._thread: threading.Thread | None = None
        self._window = _Window(1)
        self._drawn_total = 0
        self._last_t: float | None = None  # the last frame fed, to see a drop between blocks
        self._redraws = 0
        widget = pg.PlotWidget(background="w")
        self.plot = styled_plot(widget.getPlotItem(), "Live fusion (last minute)", "rate (deg/s)")
        self._shown = ShownRates()
        self._shown.label(self.plot, "left", "rate ({unit})")
        self._curves = {
            "mean": curve(self.plot, MEAN_COLOR, "plain mean", 1.0),
            "vg1": curve(self.plot, VG1_COLOR, "VG1", 1.6),
            "vg2": curve(self.plot, VG2_COLOR, "VG2", 1.6),
        }
        self.stats = QLabel("Live fusion is off. Turn on 'Live fusion' while the Acquisition tab streams.")
        self.stats.setWordWrap(True)
        layout = QVBoxLayout(self)
        layout.addWidget(widget, 1)
        layout.addWidget(self.stats)
        self._timer = QTimer(self)
        self._timer.setInterval(REDRAW_MS)
        self._timer.timeout.connect(self._redraw)

    @property
    def redraws(self) -> int:
        """Redraws of the live plot so far (the timer redraws only when new outputs arrived)."""
        return self._redraws

    @property
    def curves(self) -> MappingProxyType[str, pg.PlotDataItem]:
        """The live curves by key: "mean", "vg1", "vg2" (read-only mapping)."""
        return MappingProxyType(self._curves)

    @property
    def samples_fused(self) -> int:
        """Samples through both filters since the last (re)start."""
        return self._window.total

    def set_models(
        self,
        vg1: LinearGaussianModel,
        vg2: LinearGaussianModel,
        rate_hz: float,
        columns: Sequence[int] | None = None,
        of: int | None = None,
    ) -> None:
        """Use these models (the latest run's parameters); restarts the live filters if on.

        Parameters
        ----------
        vg1, vg2 : LinearGaussianModel
            The two virtual gyroscopes, of ``n`` gyros each.
        rate_hz : float
            The rate they were built for, Hz.
        columns : sequence of int, optional
            The stream's gyros (0-based) the models fuse, in the models' order: the channels picked
            for the run (default: the first ``n``, all of a stream of ``n``).
        of : int, optional
            Gyros of the recording the run picked them from; a stream of that many gyros is fused
            on ``columns`` (default: ``n``).
        """
        n = vg1.n_obs
        columns = list(range(n)) if columns is None else [int(i) for i in columns]
        if len(columns) != n:
            raise ValueError(f"{len(columns)} columns given for models of {n} gyros")
        self._models, self._rate_hz = (vg1, vg2), float(rate_hz)
        self._columns, self._stream_gyros = columns, int(of if of is not None else n)
        if self._enabled:
            self._restart()

    def set_units(self, units: str) -> None:
        """Show the live curves and 1-sigma in the display unit ``units``."""
        self._shown.set_units(units)
        if self._drawn_total:
            self._drawn_total = -1  # the 1-sigma line again, in the new unit
            self._redraw()

    def set_enabled(self, on: bool) -> None:
        """Start or stop live fusion."""
        if on == self._enabled:
            return
        self._enabled = on
        if on:
            self._restart()
        else:
            self._stop_thread()
            self._timer.stop()
            self.status.emit("Live fusion off")

    def feed(self, t: np.ndarray, block: np.ndarray, rate_hz: float) -> None:
        """New frames: ``t`` (k,) in s, ``block`` (k, n) in deg/s at ``rate_hz``."""
        if not self._enabled or self._models is None:
            return
        block = np.asarray(block, dtype=float)
        if block.ndim != 2 or block.shape[1] != self._stream_gyros:
            self.status.emit(
                f"Live fusion paused: the stream has {block.shape[-1]} gyros, the fusion run was on a "
                f"recording of {self._stream_gyros} (run the fusion on a recording of this device)"
            )
            return
        block = block[:, self._columns]  # the gyros picked for the run, in its order
        if abs(rate_hz - self._rate_hz) > RATE_TOLERANCE * self._rate_hz:
            self.status.emit(
                f"Live fusion paused: the stream runs at {rate_hz:g} Hz but the models were built for "
                f"{self._rate_hz:g} Hz (run the fusion on data at this rate)"
            )
            return
        if block.shape[0]:  # dropped frames become NaN rows: the filters predict over them
            grid_t, grid = fill_missing_rows(t, block, self._rate_hz, self._last_t)
            self._last_t = float(np.asarray(t)[-1])
            self._queue.put((grid_t, grid))

    def shutdown(self) -> None:
        """Stop the filter thread (and wait for it)."""
        self._timer.stop()
        self._stop_thread()

    # ------------------------------------------------------------ internals
    def _restart(self) -> None:
        self._stop_thread()
        if self._models is None:
            self.status.emit("Live fusion waits for models: run the fusion once on a static recording")
            self.stats.setText("No models yet: run the fusion on a static recording, then stream.")
            return
        self._window = _Window(max(2, int(WINDOW_S * self._rate_hz)))
        self._drawn_total = 0
        self._last_t = None
        self._queue = queue.Queue()
        filters = (StreamingFilter(self._models[0]), StreamingFilter(self._models[1]))
        self._thread = threading.Thread(
            target=self._run, args=(self._queue, filters, self._window), name="vgyro-live-fusion", daemon=True
        )
        self._thread.start()
        self._timer.start()
        picked = (
            ""
            if self._columns == list(range(self._stream_gyros))
            else (f" on the {len(self._columns)} gyros of the run (of {self._stream_gyros})")
        )
        self.status.emit(f"Live fusion on: fusing the stream{picked} with the latest run's parameters")

    def _stop_thread(self) -> None:
        if self._thread is not None:
            self._queue.put(None)
            self._thread.join(timeout=10)
            self._thread = None

    @staticmethod
    def _run(jobs: queue.Queue, filters: tuple[StreamingFilter, StreamingFilter], window: _Window) -> None:
        """Filter thread: take every pending block, filter them together, write the outputs; then wait
        out the rest of a redraw period (:data:`REDRAW_MS`) so that the next pass takes a period's blocks."""
        while True:
            item = jobs.get()
            started = time.monotonic()
            items = [item]
            while item is not None:
                try:
                    item = jobs.get_nowait()
                except queue.Empty:
                    break
                items.append(item)
            blocks = [i for i in items if i is not None]
            if blocks:
                t = np.concatenate([b[0] for b in blocks])
                z = np.concatenate([b[1] for b in blocks])
                vg1 = filters[0].update(z)[:, -1]
                vg2 = filters[1].update(z)[:, -1]
                window.write(np.vstack([t, z.mean(axis=1), vg1, vg2]))
            if items[-1] is None:
                return
            time.sleep(max(0.0, REDRAW_MS / 1000 - (time.monotonic() - started)))

    def showEvent(self, event) -> None:  # noqa: N802 - Qt API
        """Shown again: the outputs fused while hidden, drawn now."""
        super().showEvent(event)
        self._redraw()

    def _redraw(self) -> None:
        if not self.isVisible():
            return  # drawn when shown (showEvent): the filters go on meanwhile
        data, total = self._window.snapshot()
        if total == self._drawn_total:
            return
        self._drawn_total = total
        self._redraws += 1
        t, outputs = data[0], dict(zip(("mean", "vg1", "vg2"), data[1:]))
        for key, item in self._curves.items():
            self._shown.set_data(item, t, outputs[key])
        skip = max(0, int(LIVE_WARMUP_S * self._rate_hz) - (total - data.shape[1]))
        if data.shape[1] - skip < 10:
            self.stats.setText(f"{total:,} samples fused; 1σ after the first {LIVE_WARMUP_S:g} s")
            return
        std = {key: float(np.nanstd(x[skip:])) for key, x in outputs.items()}  # NaN: dropped frames
        ratio = std["vg1"] / std["vg2"] if std["vg2"] > 0 else float("nan")
        std = {key: value * self._shown.scale for key, value in std.items()}
        self.stats.setText(
            f"{total:,} samples fused. 1σ over the window ({self._shown.units}): "
            f"plain mean {std['mean']:.4g}, "
            f"VG1 {std['vg1']:.4g}, VG2 {std['vg2']:.4g};  VG1 / VG2 = {ratio:.3g}"
        )
