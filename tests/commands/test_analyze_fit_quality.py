"""``vgyro analyze`` on recordings the model does not describe: notes, ``--tau-range``, and the
``vgyro simulate --params`` check (issue 12)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.core.simulation.sensor_effects import SensorEffects
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording

RATE = 100.0


@pytest.fixture(scope="module")
def filtered(tmp_path_factory):
    """A 20-minute band-limited, quantized gyro and a white-noise gyro with a slow sinusoid no term has."""
    white = simulate_array([GyroNoise(N=0.3, B=5.0)] * 2, 120_000, RATE, seed=3)
    band = simulate_array(
        [GyroNoise(N=0.3, B=5.0)], 120_000, RATE, seed=4, effects=SensorEffects(lowpass_hz=8.0, lsb=0.02)
    )
    t = np.arange(120_000) / RATE
    wave = white[:, 1] + 0.05 * np.sin(2 * np.pi * t / 40.0)
    path = tmp_path_factory.mktemp("rec") / "real_effects.csv"
    write_recording(path, t, np.column_stack([band[:, 0], wave]), names=["filtered", "wavy"], rate_hz=RATE)
    return path


def analyse_json(capsys, *args):
    assert main(["analyze", *map(str, args), "--json"]) == 0
    out = capsys.readouterr()
    return json.loads(out.out), out.err


def test_bandwidth_cut_and_poor_fit_are_in_the_notes_text_and_json(filtered, capsys):
    doc, err = analyse_json(capsys, filtered)
    band, wavy = doc["gyros"]
    assert band["joint_fit"]["bandwidth_cut_tau_s"] is not None and band["joint_fit"]["tau_s"][0] > 0.01
    assert any(n.startswith("filtered: sensor bandwidth") for n in doc["notes"])
    assert wavy["joint_fit"]["rejected"] and wavy["joint_fit"]["p_value"] < 1e-3
    poor = [n for n in doc["notes"] if n.startswith("wavy: poor fit")]
    assert poor and "wavy: poor fit" in err
    for g in doc["gyros"]:
        model, tau = g["joint_fit"]["model_adev"], g["joint_fit"]["tau_s"]
        assert len(model) == len(tau) and all(v > 0 for v in model)
        assert set(g["coefficients"]["output_filter_time_constant"]) == {
            "value",
            "sigma",
            "upper_bound",
            "unit",
        }
    assert main(["analyze", str(filtered)]) == 0
    text = capsys.readouterr().out
    assert "note: wavy: poor fit" in text and "(rejected)" in text


def test_tau_range_by_hand(filtered, capsys):
    doc, _ = analyse_json(capsys, filtered, "--tau-range", "0.5:200")
    for g in doc["gyros"]:
        tau = g["joint_fit"]["tau_s"]
        assert tau[0] >= 0.5 and tau[-1] <= 200 and g["joint_fit"]["tau_range_set_s"] == [0.5, 200.0]
        assert g["joint_fit"]["bandwidth_cut_tau_s"] is None
    assert doc["settings"]["fit_tau_range_s"] == [0.5, 200.0]
    assert any("set by hand" in n for n in doc["notes"])


@pytest.mark.parametrize("bad", ["5:1", "0:10", "a:b", "10"])
def test_bad_tau_range_is_a_one_line_error(filtered, capsys, bad):
    assert main(["analyze", str(filtered), "--tau-range", bad]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --tau-range") and err.count("\n") == 1


def test_simulate_from_the_analysis_terms(filtered, tmp_path, capsys):
    doc, _ = analyse_json(capsys, filtered)
    analysis = tmp_path / "analysis.json"
    analysis.write_text(json.dumps(doc))
    out = tmp_path / "from_terms.csv"
    assert main(["simulate", "--params", str(analysis), "--seed", "1", "-o", str(out)]) == 0
    assert "120000 samples x 2 gyros at 100 Hz" in capsys.readouterr().out
    rec = load_recording(out)
    assert rec.names == ("filtered", "wavy") and rec.samples == 120_000 and rec.rate_hz == pytest.approx(RATE)
    n = doc["gyros"][0]["coefficients"]["angle_random_walk"]["value"]
    assert any(f"N={n!r}" in c for c in rec.comments)
    # the simulated gyro's own analysis gives the terms back
    again, _ = analyse_json(capsys, out)
    assert again["gyros"][0]["coefficients"]["angle_random_walk"]["value"] == pytest.approx(n, rel=0.05)
    assert main(["simulate", "--params", str(tmp_path / "missing.json"), "-o", str(tmp_path / "x.csv")]) == 2
    assert "missing.json: no such file" in capsys.readouterr().err
