"""Every flag travels with the numbers: `vgyro analyze`'s text, --json, the coefficient CSV's `flags`
column and the Kalibr comments (core.flags)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.flags import BOUND, STUCK
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.results import CSV_COLUMNS
from vgyro_gui.io.writer import write_recording

RATE = 100.0
SAMPLES = 20_000


@pytest.fixture(scope="module")
def stuck_recording(tmp_path_factory):
    """Three simulated gyros, gyro2 stuck at one value for 300 samples."""
    gyros = simulate_array(PAPER_PRESET, SAMPLES, RATE, seed=4)
    gyros[5000:5300, 1] = gyros[5000, 1]
    path = tmp_path_factory.mktemp("flags") / "stuck.csv"
    write_recording(path, np.arange(SAMPLES) / RATE, gyros)
    return path


def test_the_flags_reach_the_text_the_json_the_csv_and_the_kalibr_comments(tmp_path, capsys, stuck_recording):
    table, imu = tmp_path / "c.csv", tmp_path / "imu.yaml"
    extra = ["--accel-noise-density", "2e-3", "--accel-random-walk", "3e-4"]
    args = ["analyze", str(stuck_recording), "--csv", str(table), "--kalibr", str(imu), "--gyro", "gyro2"]
    assert main([*args, *extra, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert main(["analyze", str(stuck_recording)]) == 0
    text = capsys.readouterr().out

    rows = list(csv.DictReader(line for line in table.read_text().splitlines() if not line.startswith("#")))
    assert tuple(rows[0]) == CSV_COLUMNS and CSV_COLUMNS[-1] == "flags"
    assert CSV_COLUMNS[:-1] == (
        *("gyro", "term", "symbol", "value", "sigma", "upper_bound", "unit", "method", "tau_min_s"),
        "tau_max_s",
    )
    bounds = 0
    for row, gyro in zip(rows, [g for g in doc["gyros"] for _ in range(5)]):
        flags = row["flags"].split("; ") if row["flags"] else []
        assert flags == gyro["flags"][row["term"]]  # the CSV and the JSON say the same
        coefficient = gyro["coefficients"][row["term"]]
        is_bound = coefficient["value"] is None and coefficient["upper_bound"] is not None
        assert (BOUND in flags) == is_bound
        bounds += is_bound
        assert (STUCK in flags) == (row["gyro"] == "gyro2")
    assert bounds  # 200 s: some term of some gyro has only its bound
    comments = [line for line in imu.read_text().splitlines() if line.startswith("#   gyroscope")]
    assert comments and all(f"[flags: {STUCK}" in line or f"; {STUCK}" in line for line in comments)
    gyro2 = text[text.index("== gyro2") :]
    assert f"[{STUCK}]" in gyro2 and f"[{STUCK}]" not in text[: text.index("== gyro2")]
    assert "(2σ bound)" in text
