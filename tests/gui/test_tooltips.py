"""Every control of the Allan and Fusion tabs says what it does in a tooltip, and the Allan terms say
how IEEE Std 952 reads them (B off the floor, 0.664 B)."""

from __future__ import annotations

import pytest
from PySide6.QtWidgets import QAbstractButton, QAbstractSpinBox, QComboBox, QLineEdit, QSlider, QTabBar

from vgyro_gui.core.noise.terms import TERMS

INPUTS = (QAbstractButton, QAbstractSpinBox, QComboBox, QLineEdit, QSlider)


def _is_qt_internal(widget) -> bool:
    """Parts Qt adds itself: a table's corner button, a tab bar's scroll arrows, a spin box's or combo
    box's own line edit."""
    parent = widget.parent()
    return (
        widget.objectName().startswith("qt_")
        or isinstance(parent, QTabBar)
        or (isinstance(widget, QLineEdit) and isinstance(parent, (QAbstractSpinBox, QComboBox)))
    )


def controls_without_tooltip(panel) -> list[str]:
    missing = []
    for cls in INPUTS:
        for widget in panel.findChildren(cls):
            if not _is_qt_internal(widget) and not widget.toolTip().strip():
                text = widget.text() if hasattr(widget, "text") else ""
                missing.append(f"{type(widget).__name__} {text!r} in {type(widget.parent()).__name__}")
    return sorted(set(missing))


@pytest.mark.parametrize("tab", ["allan_tab", "fusion_tab"])
def test_every_control_has_a_tooltip(main_window, tab):
    panel = getattr(main_window, tab)
    assert len([w for cls in INPUTS for w in panel.findChildren(cls)]) > 20  # the panels are all there
    assert controls_without_tooltip(panel) == []


def test_the_term_tooltips_say_how_each_coefficient_is_read(main_window):
    fit = main_window.allan_tab.fit_panel
    b = TERMS.index("bias_instability")
    header = fit.table.horizontalHeaderItem(b).toolTip()
    assert "0.664" in header and "floor" in header and "IEEE Std 952" in header
    assert "τ = 3 s" in fit.table.horizontalHeaderItem(TERMS.index("rate_random_walk")).toolTip()
    assert fit.checks["bias_instability"].toolTip() == header
