"""Exports of a fusion run: an HTML report whose figures decode, JSON with the run's numbers, CSV."""

from __future__ import annotations

import base64
import csv
import json
from html.parser import HTMLParser

import pytest
from fusion_helpers import fused_tab
from PySide6.QtGui import QImage


class _Images(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.sources: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.sources.append(dict(attrs)["src"])


@pytest.fixture
def tab(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    yield tab
    tab.shutdown()


def test_html_report_opens_with_every_figure_as_a_decodable_png(tab, tmp_path):
    path = tmp_path / "report.html"
    tab.export_to(path)
    text = path.read_text(encoding="utf-8")
    parser = _Images()
    parser.feed(text)
    # drift, VG1 vs VG2, ARMA, running 1-sigma, Allan, dynamic, frequency response, trade-off
    assert len(parser.sources) == 8
    for src in parser.sources:
        prefix = "data:image/png;base64,"
        assert src.startswith(prefix)
        image = QImage.fromData(base64.b64decode(src[len(prefix) :]), "PNG")
        assert not image.isNull() and image.width() == 1100 and image.height() > 200
        # a figure is not a blank page: it has many distinct colours (curves, text, grid)
        colours = {image.pixel(x, y) for x in range(0, image.width(), 7) for y in range(0, image.height(), 7)}
        assert len(colours) > 20
    r = tab.last_run
    assert f"VG1 / VG2 = {r.ratio:.4g}" in text and "ARMA(2, 1)" in text


def test_json_and_csv_hold_the_runs_numbers(tab, tmp_path):
    r = tab.last_run
    tab.export_to(tmp_path / "fusion.json")
    doc = json.loads((tmp_path / "fusion.json").read_text())
    assert doc["ratio"] == r.ratio and doc["vg2"]["std"] == r.vg2_std and doc["samples"] == 6000
    assert doc["vg2"]["arma"]["ar"] == list(r.arma.ar) and doc["gui"]["correlation_edited"] is False
    tab.export_to(tmp_path / "fusion.csv")
    rows = list(csv.reader((tmp_path / "fusion.csv").open()))
    by_name = {row[0]: row for row in rows}
    assert float(by_name["VG1 (conventional)"][1]) == r.vg1_std
    assert float(by_name["ratio_vg1_over_vg2"][1]) == r.ratio
    assert by_name["arma_stationary"][1] == str(r.arma.stationary)


def test_an_unknown_format_is_reported_not_written(qtbot, tab, tmp_path):
    with qtbot.waitSignal(tab.error, timeout=2000) as blocker:
        tab.export_to(tmp_path / "fusion.xlsx")
    assert "unknown export format" in blocker.args[0]
    assert not (tmp_path / "fusion.xlsx").exists()
