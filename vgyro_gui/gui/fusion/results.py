"""The Fusion tab's results: the headline ratio VG1/VG2, the 1-sigma table and the ARMA model (of
one fusion: with an array board, of the board axis chosen), and a board's axes side by side
(:mod:`~vgyro_gui.gui.fusion.board_table`).

It shows what a :class:`~vgyro_gui.core.fusion.pipeline.FusionResult` holds: each 1-sigma to two
significant digits of its own standard error (:func:`std_text`, :mod:`~vgyro_gui.gui.fusion.digits`),
the other numbers by :func:`fmt` (which the tests and the report use too, so what is shown is exactly
what the core computed, to the digits shown); the ratio in words ("1.43× lower", "1 % lower").
Rates show in the display unit of :meth:`FusionResults.set_units` (the result stays in deg/s;
the report's texts are in deg/s, the functions' default).
"""

from __future__ import annotations

import math

from PySide6.QtCore import Qt
from PySide6.QtGui import QFont
from PySide6.QtWidgets import (
    QFrame,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QScrollArea,
    QTableWidget,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from vgyro_gui.core.display_units import rate_scale
from vgyro_gui.core.fusion.diagnosis import why_text
from vgyro_gui.core.fusion.pipeline import FusionResult
from vgyro_gui.gui.fusion.board_table import BoardTable
from vgyro_gui.gui.fusion.cell_warnings import doubt_warning, lag_warning, table_item
from vgyro_gui.gui.fusion.comparison_table import ComparisonTable
from vgyro_gui.gui.fusion.digits import UNKNOWN_DIGITS, ratio_words, with_uncertainty
from vgyro_gui.gui.widgets.table_copy import install_copy

#: the paper's ratios VG1/VG2 on 6,000, 60,000 and 90,000 samples (Section 5)
PAPER_RATIOS = {6_000: 1.4311, 60_000: 1.4230, 90_000: 1.5223}
SELECTION_TEXT = {"fixed": "fixed order", "aic": "order chosen by AIC", "bic": "order chosen by BIC"}
#: the table's headers in deg/s (:func:`columns` for another display unit)
COLUMNS = ("output", "1σ (deg/s)", "1σ / mean's", "turntable RMS (deg/s)")


def fmt(value: float | None, digits: int = 5) -> str:
    """A number as the tab shows it (``digits`` significant digits), "—" for None."""
    return "—" if value is None else f"{value:.{digits}g}"


def columns(units: str = "deg/s") -> tuple[str, ...]:
    """The table's headers with the display unit ``units``."""
    return tuple(c.replace("deg/s", units) for c in COLUMNS)


def result_rows(r: FusionResult) -> list[tuple[str, float, float | None]]:
    """(label, 1-sigma, dynamic RMS) per row: each gyro, the plain mean, VG1, VG2."""
    d = r.dynamic
    rms = [None] * (len(r.names) + 3) if d is None else [*d.single_rms, d.mean_rms, d.vg1_rms, d.vg2_rms]
    labels = [*r.names, "plain mean", "VG1 (conventional)", "VG2 (ARMA)"]
    stds = [*r.single_std, r.mean_std, r.vg1_std, r.vg2_std]
    return list(zip(labels, stds, rms))


def std_errors(r: FusionResult) -> list[float]:
    """The relative standard error of each :func:`result_rows` row's 1-sigma: the unfiltered rows
    (each gyro, the plain mean) rest on every sample after the warm-up (the plain mean's
    ``std_rel_error``), VG1 and VG2 on their bandwidth's independent samples; NaN when not known."""

    def error(key: str) -> float:
        m = r.metrics.get(key)
        return math.nan if m is None else m.std_rel_error

    return [error("mean")] * (len(r.names) + 1) + [error("vg1"), error("vg2")]


def std_text(std: float, rel_error: float, scale: float = 1.0) -> str:
    """A 1-sigma as the tables show it: to two significant digits of its standard error."""
    return with_uncertainty(std * scale, rel_error)


def arma_text(r: FusionResult, units: str = "deg/s") -> str:
    """The ARMA model in the paper's notation, with its checks and criteria (σ² in ``units`` squared)."""
    a = r.arma
    ar = ", ".join(f"m{i + 1} = {v:.5f}" for i, v in enumerate(a.ar))
    ma = ", ".join(f"r{i + 1} = {v:.5f}" for i, v in enumerate(a.ma))
    how = SELECTION_TEXT[r.arma_selection]
    fallback = "instead" in a.message
    checks = f"stationary {'✔' if a.stationary else '✘'}   invertible {'✔' if a.invertible else '✘'}"
    return (
        f"<b>ARMA({a.order[0]}, {a.order[1]})</b> of VG1's output ({how}, {a.method.upper()}):"
        f" {', '.join(x for x in (ar, ma) if x)}, σ² = {a.sigma2 * rate_scale(units) ** 2:.5g} ({units})²<br>"
        f"{checks}   AIC {a.aic:.1f}   BIC {a.bic:.1f}" + (f"<br><i>{a.message}</i>" if fallback else "")
    )


#: the core's names for where the omega step came from, as the tab says them
OMEGA_SOURCE_TEXT = {
    "K_min sqrt(T) (default)": "default: the quietest gyro's rate random walk per step, K_min √T",
    "given": "typed in",
}


def setup_text(r: FusionResult, units: str = "deg/s") -> str:
    """Samples, warm-up, omega step (in ``units``), bandwidths and where the correlation came from."""
    rho = "edited by you" if r.correlation_given else "computed from the data"
    source = OMEGA_SOURCE_TEXT.get(r.omega_std_source, r.omega_std_source)
    return (
        f"{r.samples:,} samples at {r.rate_hz:g} Hz; 1σ after the first {r.warmup_samples:,} (warm-up). "
        f"ω step σ' = {r.omega_std * rate_scale(units):.4g} {units} ({source}); bandwidth VG1 "
        f"{r.vg1_bandwidth_hz:.3g} Hz, VG2 {r.vg2_bandwidth_hz:.3g} Hz; correlation {rho}."
    )


NO_RATIO = "VG1 / VG2 = —"
NO_RUN = "Run the fusion to compare the two virtual gyroscopes."


class FusionResults(QWidget):
    """Headline ratio, the results table and the ARMA parameters."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.units = "deg/s"
        self._result: FusionResult | None = None
        self.ratio_label = QLabel(NO_RATIO)
        font = QFont(self.ratio_label.font())
        font.setPointSizeF(font.pointSizeF() * 1.9)
        font.setBold(True)
        self.ratio_label.setFont(font)
        self.ratio_note = QLabel(NO_RUN)
        self.ratio_note.setWordWrap(True)
        headline = QFrame()
        headline.setFrameShape(QFrame.StyledPanel)
        headline.setStyleSheet("QFrame { background: #f3f6fa; border-radius: 4px; }")
        h = QVBoxLayout(headline)
        h.addWidget(self.ratio_label)
        h.addWidget(self.ratio_note)
        self.arma_label = QLabel("")
        self.arma_label.setWordWrap(True)
        self.arma_label.setTextFormat(Qt.RichText)
        self.why_label = QLabel("")
        self.why_label.setWordWrap(True)
        texts = QWidget()
        left = QVBoxLayout(texts)
        left.setContentsMargins(0, 0, 0, 0)
        left.addWidget(headline)
        left.addWidget(self.arma_label)
        left.addWidget(self.why_label)
        left.addStretch(1)
        # a short pane (a 700 px screen) scrolls the text instead of drawing its lines over each other
        text_area = QScrollArea()
        text_area.setWidget(texts)
        text_area.setWidgetResizable(True)
        text_area.setFrameShape(QFrame.NoFrame)
        text_area.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.table = QTableWidget(0, len(COLUMNS))
        self.table.setHorizontalHeaderLabels([c.replace(" (", "\n(") for c in COLUMNS])  # units below
        self.table.verticalHeader().setVisible(False)
        self.table.verticalHeader().setDefaultSectionSize(24)
        self.table.setEditTriggers(QTableWidget.NoEditTriggers)
        # columns as wide as their numbers (a scroll bar when the pane is narrow), never elided
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.table.horizontalHeader().setStretchLastSection(True)
        self.comparison = ComparisonTable()
        self.board = BoardTable()
        for table in (self.table, self.comparison, self.board):
            install_copy(table)
        # two pages, so that each table gets the whole height: squeezed one above the other, the VG
        # rows of the 1-sigma table fell behind a scroll bar and the comparison's numbers were elided
        self.tables = QTabWidget()
        self.tables.addTab(self.table, "1σ per output")
        self.tables.addTab(self.comparison, "At equal bandwidth")
        self.tables.setTabToolTip(1, "Every method at the run's bandwidth (see docs/fusion.md)")
        self.tables.addTab(self.board, "Board axes")
        self.tables.setTabToolTip(2, "An array board fused per board axis: x, y and z side by side")
        self.tables.setTabVisible(2, False)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(text_area, 5)
        layout.addWidget(self.tables, 6)

    def clear(self) -> None:
        """Forget the last run (a new recording): no ratio, no rows, no model."""
        self._result = None
        self.ratio_label.setText(NO_RATIO)
        self.ratio_label.setStyleSheet("")
        self.ratio_note.setText(NO_RUN)
        self.table.setRowCount(0)
        self.comparison.setRowCount(0)
        self.show_board(())
        self.arma_label.setText("")
        self.why_label.setText("")

    def show_running(self, message: str) -> None:
        """While a run goes: keep the last numbers, say what is happening."""
        self.ratio_note.setText(message)

    def show_stopped(self, what: str) -> None:
        """A run failed or was cancelled: say ``what`` (not "Running…"), and whose the numbers shown are."""
        kept = " The numbers shown are the run before's." if self._result is not None else ""
        self.ratio_note.setText(what + kept)

    def set_units(self, units: str) -> None:
        """Show the rates (headers, cells, texts) of the last run, and of the next ones, in ``units``."""
        self.units = units
        self.table.setHorizontalHeaderLabels([c.replace(" (", "\n(") for c in columns(units)])
        self.comparison.set_units(units)
        self.board.set_units(units)
        if self._result is not None:
            self.show_result(self._result)

    def show_result(self, r: FusionResult) -> None:
        """Fill the headline, the table and the ARMA parameters from a finished run."""
        self._result, units, scale = r, self.units, rate_scale(self.units)
        self.ratio_label.setText(f"VG1 / VG2 = {fmt(r.ratio, 4)}")
        self.ratio_label.setStyleSheet(f"color: {'#1d6b2f' if r.ratio > 1.05 else '#8a5a00'};")
        paper = PAPER_RATIOS.get(r.samples)
        reference = (
            f"the paper reports {paper:.2f} on {r.samples:,} samples"
            if paper
            else "the paper reports 1.43, 1.42 and 1.52 on 6,000, 60,000 and 90,000 samples"
        )
        errors = std_errors(r)
        doubt = max(
            (m.std_rel_error for key, m in r.metrics.items() if key in ("vg1", "vg2") and m.doubtful),
            default=None,
        )
        words = ratio_words(r.ratio)
        self.ratio_note.setText(
            ("VG2's 1σ equals VG1's" if words == "equal" else f"VG2's 1σ is {words} than VG1's")
            + f" ({std_text(r.vg2_std, errors[-1], scale)} vs {std_text(r.vg1_std, errors[-2], scale)}"
            f" {units}); {reference}."
            + (f" ⚠ Each 1σ is uncertain by up to ±{doubt:.0%} on this record (see Why)." if doubt else "")
        )
        rows = result_rows(r)
        self.table.setRowCount(len(rows))
        for row, ((label, std, rms), error) in enumerate(zip(rows, errors)):
            vg = label.startswith("VG")
            doubt = doubt_warning(r.metrics.get(label[:3].lower())) if vg else None
            cells = (
                (label, None),
                (std_text(std, error, scale), doubt),
                (f"{std / r.mean_std:.3g}" if r.mean_std > 0 else "—", None),
                (
                    fmt(None if rms is None else rms * scale, UNKNOWN_DIGITS),
                    lag_warning(r, rms, units) if vg else None,
                ),
            )
            for col, (text, warning) in enumerate(cells):
                item = table_item(text, warning)
                item.setTextAlignment((Qt.AlignLeft if col == 0 else Qt.AlignRight) | Qt.AlignVCenter)
                if vg:
                    bold = item.font()
                    bold.setBold(True)
                    item.setFont(bold)
                self.table.setItem(row, col, item)
        self.arma_label.setText(arma_text(r, units))
        self.why_label.setText(why_text(r, units))
        self.comparison.show_result(r)

    def show_board(self, axes) -> None:
        """Show an array board's axes (``AxisFusion`` each) side by side, that page in front; none:
        the page is hidden."""
        self.board.show_axes(axes)
        self.tables.setTabVisible(2, bool(axes))
        if axes:
            self.tables.setCurrentIndex(2)

    def shown_table(self) -> list[list[str]]:
        """The table's text, row by row, as the user reads it."""
        return [
            [self.table.item(row, col).text() for col in range(self.table.columnCount())]
            for row in range(self.table.rowCount())
        ]
