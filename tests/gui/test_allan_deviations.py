"""The Allan tab's other deviations (drawn beside ADEV) and the Allan-curve and Kalibr exports."""

from __future__ import annotations

import csv
from dataclasses import replace

import numpy as np
import yaml
from allan_helpers import ANALYSIS_TIMEOUT_MS, analyse, sample_recording, shown_tab

from vgyro_gui.core.allan.deviations import deviation


def test_the_selected_deviation_is_drawn_beside_the_allan_deviation(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        panel = tab.deviations
        with qtbot.waitSignal(panel.runner.finished, timeout=ANALYSIS_TIMEOUT_MS):
            panel.kind.setCurrentIndex(panel.kind.findData("mdev"))
        names = tab.plot.curve_names()
        assert {"gyro1", "gyro1 MDEV", "gyro3 MDEV"} <= set(names)
        expected = deviation(sample_recording().gyro("gyro2"), 100.0, "mdev")
        item = tab.plot.curve_item("gyro2 MDEV")
        x, y = item.xData, item.yData  # as given (getData is in the log axes)
        np.testing.assert_allclose(x, expected.tau)
        np.testing.assert_allclose(y / tab.plot.scale, expected.adev, rtol=1e-12)
        panel.kind.setCurrentIndex(panel.kind.findData("adev"))
        assert not any(n.endswith("MDEV") for n in tab.plot.curve_names())


def test_the_allan_curves_export_every_deviation(qtbot, tmp_path):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
            tab.export_to(tmp_path / "curves.allan.csv")  # in a worker: the window stays responsive
            assert tab.status.text().startswith("Exporting")
        rows = list(csv.DictReader(line for line in open(tmp_path / "curves.allan.csv") if line[0] != "#"))
    assert tab.status.text() == f"Exported {tmp_path / 'curves.allan.csv'}."
    assert {(r["gyro"], r["deviation"]) for r in rows} == {
        (g, d) for g in ("gyro1", "gyro2", "gyro3") for d in ("adev", "mdev", "hdev", "totdev")
    }
    totdev = [r for r in rows if r["gyro"] == "gyro1" and r["deviation"] == "totdev"]
    expected = deviation(sample_recording().gyro("gyro1"), 100.0, "totdev")
    np.testing.assert_allclose([float(r["lo"]) for r in totdev], expected.lo, rtol=1e-9)
    assert [int(r["n"]) for r in totdev] == expected.n.tolist()


def test_kalibr_from_a_recording_with_accelerometer_columns_fills_the_dialog_from_their_fit(qtbot, tmp_path):
    from dialogs import when_shown

    from vgyro_gui.gui.allan.kalibr_export import PENDING, AccelerometerDialog

    base = sample_recording()
    rng = np.random.default_rng(0)
    aux = {f"acc_{a}": rng.normal(0.0, 0.02, base.samples) for a in "xyz"}
    seen = {}

    def accept_as_filled(dialog):
        seen.update(nd=dialog.noise_density.text(), note=dialog.note.text())
        dialog.buttons.accepted.emit()

    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, replace(base, aux=aux))
        when_shown(AccelerometerDialog, accept_as_filled)
        with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
            from vgyro_gui.gui.allan.export import export_file

            assert export_file(tmp_path / "imu.yaml", tab) == PENDING  # their analysis runs first
        text = (tmp_path / "imu.yaml").read_text()
        data = yaml.safe_load(text)
    # white noise 0.02 m/s^2 at 100 Hz: 0.002 m/s^2/sqrt(Hz)
    assert abs(data["accelerometer_noise_density"] / 2e-3 - 1) < 0.1
    assert float(seen["nd"]) == float(f"{data['accelerometer_noise_density']:.6g}")
    assert "velocity_random_walk N = " in seen["note"] and "of accelerometer acc_" in seen["note"]
    assert "accelerometer_random_walk: " in seen["note"]
    assert "velocity_random_walk N = " in text and "of accelerometer acc_" in text  # as the CLI says it
    assert isinstance(data["accelerometer_random_walk"], float) and data["accelerometer_random_walk"] > 0


def test_a_gapped_recording_says_where_totdev_comes_from_and_exports_the_samples_used(qtbot, tmp_path):
    from vgyro_gui.io.loader import load_recording
    from vgyro_gui.io.writer import write_recording

    base = sample_recording()
    keep = np.r_[0:6000, 6500 : base.samples]  # 5 s lost: TOTDEV is not defined across a gap
    path = write_recording(tmp_path / "gap.csv", base.t[keep], base.gyros[keep], names=base.names)
    recording = load_recording(path)
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, recording)
        panel = tab.deviations
        with qtbot.waitSignal(panel.runner.finished, timeout=ANALYSIS_TIMEOUT_MS):
            panel.select("totdev")
        assert "gyro1: total deviation of the longest gap-free stretch only" in panel.note.text()
        with qtbot.waitSignal(panel.runner.finished, timeout=ANALYSIS_TIMEOUT_MS):
            panel.select("mdev")  # gap-tolerant: no note
        assert "longest" not in panel.note.text()
        with qtbot.waitSignal(tab.exported, timeout=ANALYSIS_TIMEOUT_MS):
            tab.export_to(tmp_path / "gap.allan.csv")
        header = (tmp_path / "gap.allan.csv").read_text().splitlines()[2]
    assert f"; {len(keep)} samples at 100 Hz" in header  # the samples used, not the span (18,000 rows)
