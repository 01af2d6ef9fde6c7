"""Interaction state in the Allan tab: no crosshair in exported plots, a read-out in the unit shown,
and an export dialog that starts in the last export folder (or the recording's)."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from allan_helpers import analyse, sample_recording, shown_tab
from PySide6.QtGui import QImage

from vgyro_gui import assets
from vgyro_gui.gui.allan import tab as tab_module
from vgyro_gui.io.loader import load_recording


@pytest.fixture
def loaded(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        yield tab


def _crosshair(tab):
    return tab.plot._vline, tab.plot._hline


def test_the_crosshair_is_not_in_png_or_svg_exports_and_comes_back(tmp_path, loaded):
    loaded.plot.move_crosshair(1.0, 30.0)
    assert all(line.isVisible() for line in _crosshair(loaded))
    for suffix in (".png", ".svg"):
        loaded.export_to(tmp_path / f"with{suffix}")
        assert all(line.isVisible() for line in _crosshair(loaded))  # restored after the export
    for line in _crosshair(loaded):
        line.hide()
    for suffix in (".png", ".svg"):
        loaded.export_to(tmp_path / f"without{suffix}")
    with_png, without_png = QImage(str(tmp_path / "with.png")), QImage(str(tmp_path / "without.png"))
    assert not with_png.isNull() and with_png == without_png
    assert (tmp_path / "with.svg").read_text() == (tmp_path / "without.svg").read_text()


def test_the_read_out_follows_a_unit_switch(qtbot, loaded):
    plot, units = loaded.plot, loaded.controls.units
    assert plot.units == "deg/h"
    plot.move_crosshair(1.0, 36.0)
    assert "σ = 36 deg/h" in plot.readout.text()
    gyro1 = float(plot.readout.text().split("gyro1 ")[1].split()[0])
    units.setCurrentText("deg/s")
    text = plot.readout.text()
    assert "σ = 0.01 deg/s" in text and "deg/h" not in text
    assert float(text.split("gyro1 ")[1].split()[0]) == pytest.approx(gyro1 / 3600, rel=1e-3)
    assert plot._hline.value() == pytest.approx(math.log10(0.01))
    units.setCurrentText("rad/s")
    assert f"σ = {0.01 * math.pi / 180:.4g} rad/s" in plot.readout.text()
    assert plot.plot.getAxis("left").labelText == "Allan deviation σ(τ) [rad/s]"
    item = plot.curve_item("gyro1")
    expected = loaded.analysis.gyros[0].allan.adev * math.pi / 180
    assert np.allclose(item.yData, expected, equal_nan=True)


def test_the_export_dialog_starts_in_the_last_export_folder(qtbot, tmp_path, monkeypatch):
    bench, other = tmp_path / "bench", tmp_path / "reports"
    bench.mkdir()
    other.mkdir()
    source = bench / "run1.csv"
    shutil.copy(assets.resource_path(assets.SAMPLE_RECORDING), source)
    offered = []

    def save_dialog(parent, caption, start, filters):
        offered.append(start)
        return str(other / "coefficients.csv"), ""

    monkeypatch.setattr(tab_module.QFileDialog, "getSaveFileName", save_dialog)
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, load_recording(source))
        tab.export()
        assert (other / "coefficients.csv").is_file()
        tab.export()
        shutil.rmtree(other)  # a remembered folder that is gone: back to the recording's
        tab.export()
    assert offered == [
        str(bench / "run1_allan.csv"),
        str(other / "run1_allan.csv"),
        str(bench / "run1_allan.csv"),
    ]
