"""The accelerometers' part of the result documents (io.channel_results, io.results)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.core.analysis import analyze_channels
from vgyro_gui.core.channel_kinds import ACCELEROMETER, STANDARD_GRAVITY
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.io.channel_results import accelerometer_json
from vgyro_gui.io.loader import Recording
from vgyro_gui.io.results import coefficient_export, coefficient_rows, write_coefficients_json

RATE = 100.0


@pytest.fixture(scope="module")
def accels():
    """Two accelerometer axes (B = 0.2 mg flicker on the second) analysed as the CLI does."""
    n = 8000
    b = 0.2e-3 * STANDARD_GRAVITY * 3600  # 0.2 mg as the fit's m/s/h
    acc = simulate_array([GyroNoise(N=0.1), GyroNoise(N=0.1, B=b)], n, RATE, seed=7)
    gyros = simulate_array([GyroNoise(N=0.3)], n, RATE, seed=8)
    aux = {"acc_x": acc[:, 0], "acc_z": acc[:, 1] + STANDARD_GRAVITY}
    rec = Recording(None, np.arange(n) / RATE, gyros, ("g",), RATE, aux=aux)
    return analyze_channels(rec, ("acc_x", "acc_z"))


def test_json_entries_have_the_gyros_shape_in_accelerometer_names(accels):
    doc = accelerometer_json(accels)
    assert [a["name"] for a in doc["accelerometers"]] == ["acc_x", "acc_z"]
    assert np.shape(doc["accelerometer_correlation"]) == (2, 2)
    assert doc["accelerometer_data_quality"]["samples_used"] == 8000
    assert any("gravity" in note for note in doc["accelerometer_notes"])
    for entry, g in zip(doc["accelerometers"], accels.gyros):
        assert list(entry["coefficients"])[:5] == list(ACCELEROMETER.terms)
        assert (
            entry["coefficients"]["velocity_random_walk"]["value"] == g.joint.terms["angle_random_walk"].value
        )
        assert all(item["term"] in ACCELEROMETER.terms for item in entry["segments"] + entry["range_fits"])
        for fit, item in zip(g.range_fits, entry["range_fits"]):
            assert item["coefficient"]["unit"] == ACCELEROMETER.coefficient(fit.term, fit.coefficient).unit
        assert entry["allan"]["adev"] == pytest.approx(list(g.allan.adev), rel=1e-12)
    json.dumps(doc, allow_nan=False)


def test_coefficient_csv_and_json_rows_in_accelerometer_units(tmp_path, accels):
    export = coefficient_export(accels, None, accels)
    rows = coefficient_rows(export)[10:]  # the accels' own rows after the "gyros" (here the same fits)
    assert [r["term"] for r in rows[:5]] == list(ACCELEROMETER.terms) and rows[2]["unit"] == "mg"
    b = rows[7]  # acc_z's bias instability: the simulated 0.2 mg
    assert b["gyro"] == "acc_z" and b["term"] == "bias_instability"
    assert (b["value"] or b["upper_bound"]) == pytest.approx(0.2, rel=0.5)
    path = tmp_path / "c.json"
    write_coefficients_json(path, export)
    saved = json.loads(path.read_text())["accelerometers"]
    assert saved[1]["terms"]["bias_instability"]["unit"] == "mg"
