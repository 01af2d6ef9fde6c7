"""The Fusion tab's "Units" combo: a switch rescales every plot curve, axis label, table cell and header
of the run shown (and of the next runs) without running again; a switch back shows exactly the same."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fusion_helpers import RUN_TIMEOUT_MS, fused_tab, outputs_of
from PySide6.QtCore import QSettings

from vgyro_gui.gui.fusion.digits import with_uncertainty
from vgyro_gui.gui.fusion.results import std_errors, std_text
from vgyro_gui.gui.fusion.tab import FusionTab
from vgyro_gui.gui.fusion.tables import TERMS_UNITS_TIP
from vgyro_gui.gui.fusion.units import UNITS_KEY

RAD = math.pi / 180


@pytest.fixture
def tab(qtbot):
    tab = fused_tab(qtbot, preset="6,000 (paper Fig. 7)")
    yield tab
    tab.shutdown()


def _headers(table) -> list[str]:
    return [table.horizontalHeaderItem(c).text() for c in range(table.columnCount())]


def _labels(tab) -> list[str]:
    p = tab.plots
    plots = [p.compare, p.arma, p.running, p.dynamic, p.tradeoff.plot, p.allan.plot, tab.live.plot]
    return [plot.getAxis("left").labelText for plot in [*plots, *p._gyro_plots]]


def _curves(tab) -> list:
    p = tab.plots
    items = [*p.compare_curves, *p._arma_curves, *p._running_curves.values(), *p._dynamic_curves.values()]
    items += [item for curves in p._drift_curves for item in curves]
    items += [p.allan.curve_item("VG1"), *p.tradeoff.plot.listDataItems()]
    return items


def number(cell: str) -> str:
    """A table cell's number, without the warning mark a flagged cell carries."""
    return cell.removesuffix(" ⚠")


def _shown(tab) -> dict:
    """Everything the switch changes, as drawn and read."""
    return {
        "table": tab.results.shown_table(),
        "comparison": tab.results.comparison.shown_rows(),
        "headers": _headers(tab.results.table) + _headers(tab.results.comparison),
        "texts": [tab.results.ratio_note.text(), tab.results.arma_label.text(), tab.status.text()],
        "labels": _labels(tab),
        "y": [np.array(item.yData, copy=True) for item in _curves(tab)],
        "compare_range": tab.plots.compare.viewRange()[1],
    }


def test_rad_s_rescales_every_table_and_plot_and_deg_s_comes_back_exactly(qtbot, tab):
    r = tab.last_run
    before = _shown(tab)
    assert all("deg/s" in label for label in before["labels"][:5])

    tab.units.setCurrentText("rad/s")  # as the user picks it
    assert QSettings().value(UNITS_KEY) == "rad/s"
    after = _shown(tab)
    assert tab.last_run is r  # no new run: the same result, shown in another unit
    # tables: each rate cell is the deg/s value x pi/180 (to the digits shown), headers name rad/s
    # (each 1σ to two significant digits of its own standard error, whatever the unit)
    for old, new, error in zip(before["table"], after["table"], std_errors(r)):
        assert float(number(new[1])) == pytest.approx(float(number(old[1])) * RAD, rel=error / 2)
        assert new[2] == old[2]  # 1σ / mean's has no unit
    assert number(after["table"][-1][1]) == std_text(r.vg2_std, std_errors(r)[-1], RAD)
    assert after["headers"][1] == "1σ\n(rad/s)" and after["headers"][3] == "turntable RMS\n(rad/s)"
    for row, m in zip(after["comparison"], r.metrics.values()):
        assert number(row[1]) == with_uncertainty(m.std * RAD, m.std_rel_error)
        assert row[1].endswith(" ⚠") == m.doubtful  # a 1σ on too few independent samples is flagged
        # deg/√h -> rad/s^0.5, deg/h -> rad/s; a level not read (its curve not white, no real minimum:
        # on 60 s of the paper's gyros, most) shows as a dash
        for cell, level, factor in ((row[2], m.arw_deg_rh, RAD / 60), (row[3], m.bi_deg_h, RAD / 3600)):
            assert cell == "—" if level is None else float(cell) == pytest.approx(level * factor, rel=1e-3)
    si = ["1σ (rad/s)", "ARW (rad/s^0.5)", "BI level (rad/s)", "turntable RMS (rad/s)"]
    assert after["headers"][5:9] == si
    ratio_note, arma, status = after["texts"]
    errors = std_errors(r)
    vg2, vg1 = std_text(r.vg2_std, errors[-1], RAD), std_text(r.vg1_std, errors[-2], RAD)
    assert f"{vg2} vs {vg1} rad/s" in ratio_note
    assert f"σ² = {r.arma.sigma2 * RAD**2:.5g} (rad/s)²" in arma
    assert f"ω step σ' = {r.omega_std * RAD:.4g} rad/s" in status
    # plots: every curve's y data x pi/180, every rate axis names rad/s
    for old, new in zip(before["y"], after["y"]):
        np.testing.assert_allclose(new, old * RAD, rtol=1e-12)
    drawn, vg1 = tab.plots.compare_curves[0].yData, outputs_of(tab).vg1  # the whole run: its extremes drawn
    np.testing.assert_allclose([drawn.min(), drawn.max()], [vg1.min() * RAD, vg1.max() * RAD], rtol=1e-6)
    np.testing.assert_allclose(after["compare_range"], np.array(before["compare_range"]) * RAD, rtol=1e-9)
    assert all("rad/s" in label and "deg" not in label for label in after["labels"]), after["labels"]
    # the input table keeps its customary units, and says so
    terms = tab.params.terms_table
    assert _headers(terms)[0].startswith("N  deg/√h")
    assert terms.horizontalHeaderItem(0).toolTip() == TERMS_UNITS_TIP

    tab.units.setCurrentText("deg/s")
    back = _shown(tab)
    for key in ("table", "comparison", "headers", "texts", "labels"):
        assert back[key] == before[key], key
    for old, new in zip(before["y"], back["y"]):
        np.testing.assert_array_equal(new, old)


def test_the_next_run_shows_in_the_chosen_unit(qtbot, tab):
    tab.set_units("deg/h")
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.run()
    r = tab.last_run
    assert number(tab.results.shown_table()[-2][1]) == std_text(r.vg1_std, std_errors(r)[-2], 3600)
    drawn, vg2 = tab.plots.compare_curves[1].yData, outputs_of(tab).vg2
    np.testing.assert_allclose([drawn.min(), drawn.max()], [vg2.min() * 3600, vg2.max() * 3600], rtol=1e-6)
    assert tab.plots.compare.getAxis("left").labelText == "rate (deg/h)"
    with pytest.raises(ValueError, match="unknown display unit"):
        tab.set_units("rpm")


def test_the_choice_is_remembered_and_deg_s_is_the_default(qtbot):
    first = FusionTab()
    qtbot.addWidget(first)
    assert first.units.currentText() == "deg/s" and first.units.toolTip()
    first.units.setCurrentText("rad/s")
    second = FusionTab()
    qtbot.addWidget(second)
    assert second.units.currentText() == "rad/s"
    assert second.plots.compare.getAxis("left").labelText == "rate (rad/s)"
    for tab in (first, second):
        tab.shutdown()


def test_the_report_is_in_deg_s_whatever_the_display_unit(qtbot, tab, tmp_path, monkeypatch):
    from vgyro_gui.gui.fusion import tab as tab_module

    seen = []
    real_export = tab_module.export_run

    def export_run(path, r, figures, source):  # the real export, noting the labels it drew
        seen.append(_labels(tab)[:6])
        real_export(path, r, figures, source)

    monkeypatch.setattr(tab_module, "export_run", export_run)
    tab.set_units("rad/s")
    tab.export_to(tmp_path / "report.html")
    assert seen and all("deg/s" in label for label in seen[0]), seen
    assert "<th>1σ (deg/s)</th>" in (tmp_path / "report.html").read_text(encoding="utf-8")
    assert all("rad/s" in label for label in _labels(tab))  # shown again as chosen
