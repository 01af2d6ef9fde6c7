"""Allan tab export: coefficient CSV/JSON, the Kalibr imu.yaml conversion, plot PNG/SVG; all read back."""

from __future__ import annotations

import csv
import json
import math

import pytest
from allan_helpers import analyse, sample_recording, shown_tab
from PySide6.QtGui import QImage

from vgyro_gui.core.noise.terms import TERMS, Coefficient
from vgyro_gui.io.results import (
    KALIBR_NOISE_DENSITY_FACTOR,
    KALIBR_RANDOM_WALK_FACTOR,
    kalibr_yaml,
)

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


def test_the_kalibr_factors_are_the_unit_conversions():
    # 1 deg/h^0.5 = (pi/180 rad) / sqrt(3600 s) = pi/180/60 rad/s^0.5
    assert KALIBR_NOISE_DENSITY_FACTOR == pytest.approx(math.radians(1.0) / math.sqrt(3600.0), rel=1e-15)
    # 1 deg/h^1.5 = (pi/180 rad) / 3600^1.5 s^1.5
    assert KALIBR_RANDOM_WALK_FACTOR == pytest.approx(math.radians(1.0) / 3600.0**1.5, rel=1e-15)


def test_csv_json_and_yaml_load_back_with_the_table_values(tmp_path, loaded):
    for suffix in ("csv", "json", "yaml"):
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
    assert float(values["gyroscope_noise_density"]) == pytest.approx(n * math.pi / 180 / 60, rel=1e-6)
    assert values["gyroscope_random_walk"] == "null"  # K is not fitted in the suggested slope fits
    assert float(values["update_rate"]) == 100.0


def test_the_joint_yaml_uses_k_or_its_bound(tmp_path, qtbot, loaded):
    loaded.fit_panel.set_mode("joint")
    loaded.fit_panel.set_active_gyro("gyro2")
    loaded.export_to(tmp_path / "imu.yaml")
    text = (tmp_path / "imu.yaml").read_text()
    k = loaded.analysis.gyros[1].joint.terms.rate_random_walk
    assert k.identified
    values = _yaml_values(text)
    assert float(values["gyroscope_random_walk"]) == pytest.approx(
        k.value * math.pi / 180 / 3600**1.5, rel=1e-6
    )
    assert "K [deg/h^1.5] * pi/180 / 3600^1.5" in text  # the conversion is written out
    assert "gyro2" in text.splitlines()[0]


def test_an_unidentified_term_is_written_as_its_upper_bound():
    from vgyro_gui.core.noise.terms import NoiseTerms

    empty = {t: Coefficient(None, None, None, "u") for t in TERMS}
    terms = NoiseTerms(
        **{
            **empty,
            N: Coefficient(0.3, 0.01, None, "deg/h^0.5"),
            K: Coefficient(None, None, 40.0, "deg/h^1.5"),
        }
    )
    values = _yaml_values(kalibr_yaml("g", terms, 200.0, "joint"))
    assert float(values["gyroscope_random_walk"]) == pytest.approx(40.0 * KALIBR_RANDOM_WALK_FACTOR, rel=1e-6)
    assert float(values["gyroscope_noise_density"]) == pytest.approx(
        0.3 * KALIBR_NOISE_DENSITY_FACTOR, rel=1e-6
    )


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
