"""The warnings of the Fusion tab's tables, a cell each: an amber cell with " ⚠" and the reason as its
tooltip (the rules are the "Why:" line's, :mod:`vgyro_gui.core.fusion.diagnosis`).

- A filtered output whose turntable RMS is more than the core's ``LAG_FACTOR`` times the best single
  gyro's follows no real motion (:func:`lag_warning`).
- A 1-sigma resting on too few independent samples for the output's bandwidth is doubtful
  (:func:`doubt_warning`, :mod:`vgyro_gui.core.fusion.metrics`).
"""

from __future__ import annotations

from PySide6.QtGui import QColor
from PySide6.QtWidgets import QTableWidgetItem

from vgyro_gui.core.display_units import rate_scale
from vgyro_gui.core.fusion.diagnosis import LAG_FACTOR
from vgyro_gui.core.fusion.metrics import DOUBTFUL_STD_ERROR, OutputMetrics
from vgyro_gui.core.fusion.pipeline import FusionResult
from vgyro_gui.gui.widgets.coefficient_table import WARNING_MARK

#: background of a flagged cell (amber, as the Allan warnings)
WARNING_BACKGROUND = "#fff1c2"


def lag_warning(r: FusionResult, rms: float | None, units: str = "deg/s") -> str | None:
    """Why a filtered output's turntable RMS [deg/s] is flagged: more than the core's ``LAG_FACTOR``
    times the best single gyro's (the filter smooths by lagging behind the motion), or ``None``; the
    rates said in ``units``."""
    d = r.dynamic
    if d is None or rms is None or not min(d.single_rms) > 0 or not rms > LAG_FACTOR * min(d.single_rms):
        return None
    best, scale = min(d.single_rms), rate_scale(units)
    return (
        f"⚠ {rms * scale:.3g} {units} under motion, {rms / best:.2g}× the best single gyro's"
        f" {best * scale:.3g}: the filter\n"
        "lags behind the turntable (its small ω step buys a low static 1σ with lag).\n"
        "Raise the bandwidth (or the ω step σ') to follow motion, at the cost of static 1σ."
    )


def doubt_warning(m: OutputMetrics | None) -> str | None:
    """Why an output's 1-sigma is flagged as doubtful (its relative standard error beyond the core's
    ``DOUBTFUL_STD_ERROR``), or ``None``."""
    if m is None or not m.doubtful:
        return None
    return (
        f"{WARNING_MARK} ±{m.std_rel_error:.0%}: this 1σ rests on about {m.independent_samples:.0f}"
        " independent samples"
        f" (2π × bandwidth × record).\n"
        f"The record is short for this bandwidth; see the Why line for the length that gives"
        f" ±{DOUBTFUL_STD_ERROR:.0%}."
    )


def table_item(text: str, warning: str | None) -> QTableWidgetItem:
    """A cell of ``text``, flagged (:data:`WARNING_MARK`, amber, the ``warning`` as its tooltip) when
    there is one."""
    item = QTableWidgetItem(text + (f" {WARNING_MARK}" if warning else ""))
    if warning:
        item.setBackground(QColor(WARNING_BACKGROUND))
        item.setToolTip(warning)
    return item
