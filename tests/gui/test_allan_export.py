"""Allan tab export: coefficient CSV/JSON, the Kalibr imu.yaml, plot PNG/SVG; all read back."""

from __future__ import annotations

import csv
import json
import math

import pytest
from allan_helpers import analyse, sample_recording, shown_tab
from dialogs import when_shown
from PySide6.QtGui import QImage

from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.gui.allan.kalibr_export import AccelerometerDialog

N, K = "angle_random_walk", "rate_random_walk"


@pytest.fixture
def loaded(qtbot):
    with shown_tab(qtbot) as tab:
        analyse(qtbot, tab, sample_recording())
        yield tab


def _yaml_values(text: str) -> dict[str, str]:
    """``key: value`` of the non-comment lines, inline comments stripped."""
    values = {}
    for line in text.splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            key, value = line.split(":", 1)
            values[key.strip()] = value.split("#", 1)[0].strip()
    return values


def answer_accelerometer(values: tuple[str, str] | None) -> None:
    """Fill in (or cancel) the accelerometer dialog the Kalibr export opens."""

    def act(dialog):
        if values is None:
            dialog.reject()
            return
        dialog.noise_density.setText(values[0])
        dialog.random_walk.setText(values[1])
        dialog.buttons.accepted.emit()

    when_shown(AccelerometerDialog, act)


def test_csv_json_and_yaml_load_back_with_the_table_values(tmp_path, qtbot, loaded):
    for suffix in ("csv", "json", "yaml"):
        if suffix == "yaml":
            answer_accelerometer(("2.5e-3", "4e-4"))
        with qtbot.waitSignal(loaded.exported, timeout=10_000):  # the yaml: from a worker
            loaded.export_to(tmp_path / f"allan.{suffix}")
    shown = dict(loaded.fit_panel.payload())

    with open(tmp_path / "allan.csv", newline="") as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    assert len(rows) == 3 * len(TERMS)
    row = next(r for r in rows if r["gyro"] == "gyro1" and r["term"] == N)
    assert float(row["value"]) == pytest.approx(shown["gyro1"].angle_random_walk.value, rel=1e-12)
    assert float(row["tau_min_s"]) == pytest.approx(loaded.fit_panel.tau_range(N, "gyro1").tau_min)
    assert row["method"] == "slope fit"

    document = json.loads((tmp_path / "allan.json").read_text())
    assert document["mode"] == "range" and document["samples"] == 18000 and document["rate_hz"] == 100.0
    gyro2 = next(g for g in document["gyros"] if g["name"] == "gyro2")
    assert gyro2["terms"]["bias_instability"] == shown["gyro2"].bias_instability.to_dict()

    values = _yaml_values((tmp_path / "allan.yaml").read_text())
    n = shown["gyro1"].angle_random_walk.value
    assert float(values["gyroscope_noise_density"]) == pytest.approx(n * math.pi / 180 / 60, rel=1e-9)
    k = loaded.analysis.gyros[0].joint.terms.rate_random_walk  # K has no slope fit: the joint fit's
    assert float(values["gyroscope_random_walk"]) == pytest.approx(
        (k.value if k.identified else k.upper_bound) * math.pi / 180 / 3600**1.5, rel=1e-9
    )
    assert float(values["update_rate"]) == 100.0
    assert float(values["accelerometer_noise_density"]) == 2.5e-3
    assert float(values["accelerometer_random_walk"]) == 4e-4


def test_the_joint_yaml_uses_k_or_its_bound(tmp_path, qtbot, loaded):
    loaded.fit_panel.set_mode("joint")
    loaded.fit_panel.set_active_gyro("gyro2")
    answer_accelerometer(("1e-3", "1e-4"))
    with qtbot.waitSignal(loaded.exported, timeout=10_000):
        loaded.export_to(tmp_path / "imu.yaml")
    text = (tmp_path / "imu.yaml").read_text()
    k = loaded.analysis.gyros[1].joint.terms.rate_random_walk
    assert k.identified
    values = _yaml_values(text)
    assert float(values["gyroscope_random_walk"]) == pytest.approx(
        k.value * math.pi / 180 / 3600**1.5, rel=1e-6
    )
    assert "1 deg/h^1.5 =" in text and "of gyro2 (joint fit)" in text  # the conversion and the origin
    answer_accelerometer(None)
    (tmp_path / "imu.yaml").unlink()
    loaded.export_to(tmp_path / "imu.yaml")
    assert loaded.status.text() == "Export cancelled" and not (tmp_path / "imu.yaml").exists()


def test_the_plot_exports_as_png_and_svg(tmp_path, loaded):
    loaded.export_to(tmp_path / "allan.png")
    loaded.export_to(tmp_path / "allan.svg")
    image = QImage(str(tmp_path / "allan.png"))
    assert not image.isNull() and image.width() == 1600
    svg = (tmp_path / "allan.svg").read_text()
    assert "<svg" in svg and "gyro3" in svg  # the legend is in the drawing


def test_an_unwritable_path_is_reported(tmp_path, qtbot, loaded):
    with qtbot.waitSignal(loaded.error, timeout=2000) as blocker:
        loaded.export_to(tmp_path / "missing" / "allan.csv")
    assert "allan.csv" in blocker.args[0]
    with qtbot.waitSignal(loaded.error, timeout=2000) as blocker:
        loaded.export_to(tmp_path / "missing" / "allan.png")
    assert "allan.png" in blocker.args[0]
