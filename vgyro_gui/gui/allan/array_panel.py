"""The Allan tab's array summary: for an array board (a frame description's ``[[imus]]``, or an array
description the user loads), N, B and K of every IMU on each board axis in a compact plot, and per
axis their spread (min, median, max) and the mean correlation between the IMUs.

The summary (``core.array.summary.board_summary``) runs in its own
:class:`~vgyro_gui.gui.workers.TaskRunner` after each analysis of the tab, on the part analysed with
the same settings; the board is the workspace's ``AllanState.board`` (a new recording forgets it).
"""

from __future__ import annotations

import math

import pyqtgraph as pg
from PySide6.QtWidgets import QFileDialog, QGroupBox, QHBoxLayout, QLabel, QPushButton, QVBoxLayout

from vgyro_gui.core.array.summary import SPREAD_TERMS, board_summary
from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.errors import DataError
from vgyro_gui.gui.widgets.shown_refresh import ShownRefresh
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.io.array_description import read_array_description
from vgyro_gui.workspace.selection import select_range

#: colour of each board axis' points
AXIS_COLORS = {"x": "#d62728", "y": "#2ca02c", "z": "#1f77b4"}
#: height of each term's plot, px
PLOT_HEIGHT = 95
HINT = "Load an array description ([[imus]], as a frame description has) to summarise the board's IMUs."


def compute(recording, request, analysis, board):
    """The board's ``AxisSummary`` tuple for ``analysis`` of the part of ``recording`` requested."""
    part = select_range(recording, request.t_start, request.t_stop, request.rate_hz)
    return board_summary(part, board, analysis, request.settings())


def spread_text(summaries) -> str:
    """One line per axis: each term's min / median / max (customary units) and the mean correlation."""
    lines = []
    for s in summaries:
        terms = []
        for sp in s.spreads:
            short = TERM_INFO[sp.term].symbol
            if sp.median is None:
                terms.append(f"{short} —")
            else:
                terms.append(f"{short} {sp.minimum:.2g} / {sp.median:.2g} / {sp.maximum:.2g}")
        rho = s.mean_correlation
        corr = "" if math.isnan(rho) else f", ρ̄ {rho:.2f}"
        lines.append(f"{s.axis}: " + ", ".join(terms) + corr)
    return "\n".join(lines)


class ArrayPanel(QGroupBox):
    """The array summary of an ``AllanTab`` (which it watches: ``analysis_ready``, its state's
    ``board_changed``)."""

    def __init__(self, tab) -> None:
        super().__init__("Array summary")
        self.tab = tab
        self.summaries: tuple = ()
        self.load_button = QPushButton("Array description...")
        self.load_button.setToolTip("Read a board's [[imus]] (TOML or JSON) to summarise its IMUs per axis")
        self.load_button.clicked.connect(self.choose_description)
        self.source = QLabel(HINT)
        self.source.setWordWrap(True)
        self.source.setStyleSheet("color: #666666; font-size: 11px;")
        self.plot = pg.GraphicsLayoutWidget()
        self.plot.setBackground("w")
        self.plot.setFixedHeight(PLOT_HEIGHT * len(SPREAD_TERMS))
        self.term_plots = {}
        for row, term in enumerate(SPREAD_TERMS):  # one row per term: the side panel is narrow
            p = self.plot.addPlot(row=row, col=0)
            p.setMouseEnabled(x=False, y=False)
            p.hideButtons()
            p.showGrid(x=False, y=True, alpha=0.2)
            p.getAxis("left").setLabel(f"{TERM_INFO[term].symbol} [{TERM_INFO[term].unit}]", color="#222222")
            p.getAxis("left").setWidth(62)
            for name in ("left", "bottom"):
                p.getAxis(name).setTextPen("#222222")
                p.getAxis(name).enableAutoSIPrefix(False)
            self.term_plots[term] = p
        self.term_plots[SPREAD_TERMS[-1]].getAxis("bottom").setLabel("IMU", color="#222222")
        self.plot.hide()
        self.spread = QLabel("")
        self.spread.setWordWrap(True)
        self.spread.setStyleSheet("font-size: 11px;")
        row = QHBoxLayout()
        row.addWidget(self.source, 1)
        row.addWidget(self.load_button)
        layout = QVBoxLayout(self)
        layout.addLayout(row)
        layout.addWidget(self.plot)
        layout.addWidget(self.spread)
        self.runner = TaskRunner(self)
        self.runner.finished.connect(self._draw)
        self.runner.failed.connect(self._failed)
        self._refresh_shown = ShownRefresh(self, self.refresh)  # hidden (another tab): when shown
        tab.analysis_ready.connect(self._refresh_shown)
        tab.state.board_changed.connect(self._refresh_shown)

    def choose_description(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Array description", "", "TOML or JSON (*.toml *.json)")
        if path:
            self.load_description(path)

    def load_description(self, path) -> None:
        """Read the board of ``path`` into the tab's state (a bad one goes to the tab's ``error``)."""
        try:
            board = read_array_description(path)
        except DataError as exc:
            self.tab.error.emit(str(exc))
            return
        self.tab.state.set_board(board, str(path))

    def refresh(self) -> None:
        """Clear the summary shown and compute the current board's for the tab's current analysis."""
        state, tab = self.tab.state, self.tab
        self.summaries = ()
        for p in self.term_plots.values():
            p.clear()
        self.spread.setText("")
        self.plot.setVisible(state.board is not None)
        if state.board is None:
            self.source.setText(HINT)
            self.runner.cancel()
            return
        self.source.setText(f"{len(state.board.imus)} IMUs from {state.board_source or state.board.source}")
        if tab.recording is None or tab.analysis is None or tab.showing_accelerometers():
            return  # a board of gyros: summarised from the gyros' analysis only
        recording, request, analysis, board = (
            tab.recording,
            state.settings.request(),
            tab.analysis,
            state.board,
        )
        self.runner.submit(lambda _progress: (board, compute(recording, request, analysis, board)))

    def _draw(self, payload) -> None:
        board, summaries = payload
        if board is not self.tab.state.board:
            return
        self.summaries = summaries
        names = [imu.name for imu in board.imus]
        ticks = [[(i + 1, n) for i, n in enumerate(names)]]
        for k, term in enumerate(SPREAD_TERMS):  # a linear axis from 0: IMUs differ by a few times
            p = self.term_plots[term]
            p.getAxis("bottom").setTicks(ticks)
            p.setXRange(0.5, len(names) + 0.5, padding=0)
            top = max((v for s in summaries for v in s.spreads[k].values if v is not None), default=1.0)
            p.setYRange(0.0, 1.15 * top, padding=0)
            for s in summaries:
                points = [(i + 1, v) for i, v in enumerate(s.spreads[k].values) if v is not None]
                if points:
                    x, y = zip(*points)
                    color = AXIS_COLORS.get(s.axis, "#555555")
                    p.plot(
                        x,
                        y,
                        pen=None,
                        symbol="o",
                        symbolSize=6,
                        symbolBrush=color,
                        symbolPen=color,
                        name=s.axis,
                    )
        self.spread.setText(
            "min / median / max per axis (x red, y green, z blue):\n" + spread_text(summaries)
        )

    def _failed(self, message: str) -> None:
        self.spread.setText(f"Array summary: {message}")

    def shutdown(self) -> None:
        self.runner.shutdown()
