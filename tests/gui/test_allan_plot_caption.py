"""The exported Allan plot carries a title, the record and the coefficients (1-sigma, bounds, flags,
the table's warnings): drawn into the PNG above and under the plot, written as the SVG's text."""

from __future__ import annotations

from dataclasses import replace

import pytest
from allan_helpers import analyse, sample_recording, shown_tab
from PySide6.QtGui import QImage

from vgyro_gui.core.noise.terms import Coefficient
from vgyro_gui.gui.allan.export import _caption_heights, export_plot, tab_caption
from vgyro_gui.gui.allan.plot_caption import plot_caption

K = "rate_random_walk"


@pytest.fixture
def loaded(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        yield tab


def _dark_rows(image: QImage, rows: range) -> int:
    """Rows of ``image`` in ``rows`` with a pixel darker than light grey (text, lines)."""
    step = max(1, image.width() // 400)
    return sum(
        any(image.pixelColor(x, y).lightness() < 160 for x in range(0, image.width(), step)) for y in rows
    )


def test_the_png_and_svg_carry_title_record_and_coefficients(tmp_path, loaded):
    loaded.export_to(tmp_path / "allan.png")
    loaded.export_to(tmp_path / "allan.svg")
    export_plot(loaded.plot.graphics.ci, tmp_path / "bare.png")  # the plot alone, to compare
    image, bare = QImage(str(tmp_path / "allan.png")), QImage(str(tmp_path / "bare.png"))
    caption = tab_caption(loaded)
    top, bottom = (round(h) for h in _caption_heights(caption, image.width()))
    assert image.width() == bare.width() == 1600
    assert image.height() == pytest.approx(bare.height() + top + bottom, abs=2)
    assert top > 40 and bottom > 3 * 18  # title + record; three gyros' lines
    assert _dark_rows(image, range(0, top)) > 20  # the title and record are drawn, not a blank band
    assert _dark_rows(image, range(image.height() - bottom, image.height())) > 30
    svg = (tmp_path / "allan.svg").read_text()
    assert caption.title in svg and "IEEE Std 952" in caption.title
    assert "sample_recording.csv: 18,000 samples x 3 gyros at 100 Hz (180 s)" in svg
    assert "analysed: whole recording" in svg
    n = loaded.fit_panel.table.text("gyro1", "angle_random_walk")
    assert f"N {n} deg/h^0.5" in svg and "±" in n  # the table's digits, with their 1-sigma


def test_a_bound_a_flag_and_a_warning_are_said_in_words(loaded):
    payload = loaded.fit_panel.payload()
    name, terms = payload[0]
    bounded = replace(terms, **{K: Coefficient(None, None, 691.0, "deg/h^1.5")})
    warned = {(name, "quantization"): "only 2 points in this range"}
    caption = plot_caption(
        loaded.recording,
        loaded.analysis,
        "joint",
        ((name, bounded),),
        lambda gyro, term: warned.get((gyro, term)),
        "whole recording",
        "Allan deviation and MDEV",
    )
    line = caption.coefficients[0]
    assert "K ≤ 691 (2σ bound) deg/h^1.5 [bound]" in line and "Q " in line and " ⚠" in line
    assert caption.warnings == (f"⚠ {name} Q: only 2 points in this range",)
    assert "Allan deviation and MDEV of 1 gyro;" in caption.title and "joint fit" in caption.title
