"""`vgyro analyze`: tables, the JSON shape, notes, delta-angle input, gaps and short files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

RATE = 100.0


def write_csv(path, values, t=None):
    t = np.arange(len(values)) / RATE if t is None else t
    names = ",".join(f"gyro{i + 1}" for i in range(values.shape[1]))
    np.savetxt(
        path, np.column_stack([t, values]), delimiter=",", header=f"t,{names}", comments="", fmt="%.17g"
    )
    return str(path)


@pytest.fixture(scope="module")
def rates():
    return simulate_array(PAPER_PRESET, 6000, RATE, seed=11)


def run_json(capsys, *args):
    assert main(["analyze", *args, "--json"]) == 0
    out = capsys.readouterr()

    def no_nan(token):
        raise AssertionError(f"non-JSON number {token}")

    return json.loads(out.out, parse_constant=no_nan), out.err


def test_json_has_the_issue_shape(tmp_path, capsys, rates):
    doc, err = run_json(capsys, write_csv(tmp_path / "r.csv", rates))
    assert doc["rate_hz"] == pytest.approx(RATE) and doc["samples"] == 6000
    assert [g["name"] for g in doc["gyros"]] == ["gyro1", "gyro2", "gyro3"]
    for g in doc["gyros"]:
        assert set(g["allan"]) >= {"tau_s", "adev", "lo", "hi"}
        assert len(g["allan"]["tau_s"]) == len(g["allan"]["adev"]) == len(g["allan"]["lo"])
        # the five IEEE terms, then the sensor's output-filter time constant (issue 12)
        assert list(g["coefficients"]) == [*TERMS, "output_filter_time_constant"]
        assert g["coefficients"]["output_filter_time_constant"]["unit"] == "s"
        joint = g["joint_fit"]
        assert len(joint["model_adev"]) == len(joint["tau_s"]) and joint["dof"] > 0
        assert 0.0 <= joint["p_value"] <= 1.0 and joint["rejected"] == (joint["p_value"] < joint["p_reject"])
        for c in g["coefficients"].values():
            assert set(c) == {"value", "sigma", "upper_bound", "unit"}
            assert (c["value"] is None) == (c["sigma"] is None)
        assert g["coefficients"]["angle_random_walk"]["unit"] == "deg/h^0.5"
        assert g["coefficients"]["angle_random_walk"]["value"] is not None
    corr = np.array(doc["correlation"])
    assert corr.shape == (3, 3) and np.allclose(np.diag(corr), 1.0)
    assert doc["settings"]["detrend_order"] is None
    # a minute of the paper's gyros (B 8-10, K 52-120): the K its joint fits find (about 400) a floor
    # would describe as well, and the note says so; nothing else reaches stderr
    assert all(line.startswith("note: ") and "slow rise from a floor" in line for line in err.splitlines())


def test_table_by_default(tmp_path, capsys, rates):
    assert main(["analyze", write_csv(tmp_path / "r.csv", rates)]) == 0
    out = capsys.readouterr().out
    assert "angle_random_walk" in out and "deg/h^0.5" in out and "correlation" in out and "tau [s]" in out


def test_delta_angle_gives_the_same_coefficients_as_rate(tmp_path, capsys, rates):
    rate_doc, _ = run_json(capsys, write_csv(tmp_path / "rate.csv", rates))
    delta_doc, _ = run_json(capsys, write_csv(tmp_path / "delta.csv", rates / RATE), "--data", "delta-angle")
    for a, b in zip(rate_doc["gyros"], delta_doc["gyros"]):
        for name in TERMS:
            ca, cb = a["coefficients"][name], b["coefficients"][name]
            for key in ("value", "sigma", "upper_bound"):
                assert (ca[key] is None) == (cb[key] is None)
                if ca[key] is not None:
                    assert cb[key] == pytest.approx(ca[key], rel=1e-9), (name, key)


def test_detrend_is_noted(tmp_path, capsys, rates):
    doc, err = run_json(capsys, write_csv(tmp_path / "r.csv", rates), "--detrend", "3")
    assert "note:" in err and "rate random walk" in err
    assert doc["settings"]["detrend_order"] == 3


def test_ten_second_recording_and_the_100_sample_floor(tmp_path, capsys, rates):
    doc, _ = run_json(capsys, write_csv(tmp_path / "short.csv", rates[:1000]))
    k = doc["gyros"][0]["coefficients"]["rate_random_walk"]
    assert k["value"] is None and k["upper_bound"] is not None
    assert main(["analyze", write_csv(tmp_path / "tiny.csv", rates[:99])]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "tiny.csv" in err and err.count("\n") == 1


def test_all_samples_are_used_across_a_gap_and_said(tmp_path, capsys, rates):
    t = np.arange(len(rates)) / RATE
    t[4000:] += 5.0  # a 5 s gap after 40 s
    path = write_csv(tmp_path / "gap.csv", rates, t)
    doc, err = run_json(capsys, path)
    assert doc["samples"] == 6000
    quality = doc["data_quality"]
    assert (quality["gaps"], quality["missing_samples"], quality["longest_gap_samples"]) == (1, 500, 500)
    assert quality["samples_used"] == 6000 and quality["span_samples"] == 6500
    assert "note: gaps: 6,000 samples used of a 6,500-sample span; 1 gap" in err
    assert main(["analyze", path]) == 0
    assert "6,000 samples used of a 6,500-sample span; 1 gap (500 samples missing), longest 500" in (
        capsys.readouterr().out
    )


def test_segment_longest_keeps_the_gap_free_segment(tmp_path, capsys, rates):
    t = np.arange(len(rates)) / RATE
    t[4000:] += 5.0
    doc, err = run_json(capsys, write_csv(tmp_path / "gap.csv", rates, t), "--segment", "longest")
    assert doc["samples"] == 4000 and doc["data_quality"]["gaps"] == 0
    assert "note:" in err and "longest gap-free segment" in err


def test_more_gap_than_data_is_an_error(tmp_path, capsys, rates):
    t = np.arange(len(rates)) / RATE
    t[3000:] += 70.0  # 7,000 samples missing against 6,000 present
    assert main(["analyze", write_csv(tmp_path / "holey.csv", rates, t)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "holey.csv" in err and "more gap than data" in err


def test_log_grid_keeps_the_joint_fit_on_octaves(tmp_path, capsys, rates):
    doc, _ = run_json(capsys, write_csv(tmp_path / "r.csv", rates), "--taus", "log")
    g = doc["gyros"][0]
    assert len(g["allan"]["tau_s"]) > len(g["joint_fit"]["tau_s"])
    assert doc["settings"]["joint_fit_taus"] == "octave"
