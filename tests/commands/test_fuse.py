"""``vgyro fuse`` end to end on real files: JSON shape, --params, --output, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.fusion.pipeline import estimate_terms
from vgyro_gui.core.simulation.paper_array import simulate_paper_array
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording

RATE = 100.0


@pytest.fixture(scope="module")
def data():
    return simulate_paper_array(6000, seed=31)


@pytest.fixture
def recording(tmp_path, data):
    path = tmp_path / "static.csv"
    write_recording(path, np.arange(len(data)) / RATE, data, rate_hz=RATE)
    return path


def _run(capsys, *argv):
    status = main(["fuse", *map(str, argv)])
    out, err = capsys.readouterr()
    return status, out, err


def test_json_has_the_issue_keys(capsys, recording):
    status, out, err = _run(capsys, recording, "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["samples"] == 6000 and doc["rate_hz"] == pytest.approx(RATE)
    assert [s["name"] for s in doc["single"]] == ["gyro1", "gyro2", "gyro3"]
    assert doc["vg1"]["std"] < doc["mean"]["std"] < min(s["std"] for s in doc["single"])
    arma = doc["vg2"]["arma"]
    assert len(arma["ar"]) == 2 and len(arma["ma"]) == 1 and arma["sigma2"] > 0
    assert doc["ratio"] == pytest.approx(doc["vg1"]["std"] / doc["vg2"]["std"])
    assert doc["warmup"] == {"fraction": 0.1, "samples": 600}
    assert doc["parameters"]["omega_std_source"].endswith("(default)")
    assert doc["dynamic"]["vg1"]["rms"] > 0 and len(doc["dynamic"]["single"]) == 3
    assert {"gyro1", "gyro2", "gyro3", "mean", "vg1", "vg2"} <= set(doc["allan"])  # + the comparison's


def test_options_reach_the_pipeline(capsys, recording):
    status, out, err = _run(
        capsys, recording, "--json", "--samples", 3000, "--arma", "1,1", "--omega-std", 1e-3,
        "--warmup", 0.2, "--detrend", 1,
    )  # fmt: skip
    assert status == 0, err
    doc = json.loads(out)
    assert doc["samples"] == 3000 and doc["warmup"]["samples"] == 600
    assert len(doc["vg2"]["arma"]["ar"]) == 1 and len(doc["vg2"]["arma"]["ma"]) == 1
    assert doc["parameters"]["omega_std"] == 1e-3 and doc["parameters"]["quantization_in_r"]


def test_params_from_a_saved_analysis(capsys, tmp_path, recording, data):
    terms = estimate_terms(data, RATE)
    analysis = {
        "rate_hz": RATE,
        "samples": len(data),
        "gyros": [{"name": f"gyro{i + 1}", "coefficients": t.to_dict()} for i, t in enumerate(terms)],
        "correlation": np.eye(3).tolist(),
    }
    # the saved N of gyro1 doubled: the filter must use it
    analysis["gyros"][0]["coefficients"]["angle_random_walk"]["value"] *= 2
    params = tmp_path / "analysis.json"
    params.write_text(json.dumps(analysis))
    status, out, err = _run(capsys, recording, "--json", "--params", params)
    assert status == 0, err
    used = json.loads(out)["parameters"]["terms"]
    assert used[0]["N"] == pytest.approx(2 * terms[0].angle_random_walk.value)
    assert used[1]["N"] == pytest.approx(terms[1].angle_random_walk.value)

    del analysis["gyros"][1]["coefficients"]["rate_random_walk"]
    params.write_text(json.dumps(analysis))
    status, _, err = _run(capsys, recording, "--params", params)
    assert status == 2
    assert str(params) in err and "gyros[1].coefficients.rate_random_walk" in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_output_writes_t_the_gyros_vg1_and_vg2(capsys, tmp_path, recording):
    fused = tmp_path / "fused.csv"
    status, out, err = _run(capsys, recording, "--output", fused)
    assert status == 0, err
    assert "ratio VG1/VG2" in out
    rec = load_recording(fused)
    assert rec.names == ("gyro1", "gyro2", "gyro3", "vg1", "vg2") and rec.samples == 6000
    assert rec.rate_hz == pytest.approx(RATE)
    assert np.std(rec.gyro("vg1")[600:]) < np.std(rec.gyro("gyro1")[600:]) / 10


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_output_holds_nan_where_a_gyro_is_missing(capsys, tmp_path, data, suffix):
    """A spike removed (--despike) leaves a NaN cell: written as NaN, the VGs have values there; the
    rows of a time gap (outputs NaN) are not written, as in any recording."""
    spiky = data.copy()
    spiky[2000, 1] += 50.0
    keep = np.r_[0:3000, 3005 : len(data)]  # a 5-sample gap in time
    source = tmp_path / "gapped.csv"
    write_recording(source, keep / RATE, spiky[keep], rate_hz=RATE)
    fused = tmp_path / f"fused{suffix}"
    status, _, err = _run(capsys, source, "--despike", "--output", fused)
    assert status == 0, err
    if suffix == ".npz":
        with np.load(fused) as archive:
            t, table = archive["t"], archive["gyros"]
            assert list(archive["names"]) == ["gyro1", "gyro2", "gyro3", "vg1", "vg2"]
    else:
        lines = [line for line in fused.read_text().splitlines() if not line.startswith("#")]
        assert lines[0] == "t,gyro1,gyro2,gyro3,vg1,vg2"
        columns = np.loadtxt(lines[1:], delimiter=",")
        t, table = columns[:, 0], columns[:, 1:]
    rows = np.round(t * RATE).astype(int)
    np.testing.assert_array_equal(rows, keep)
    spike = rows == 2000
    assert np.isnan(table[spike, 1]).all() and np.isfinite(table[spike][:, [0, 2, 3, 4]]).all()
    assert np.isnan(table).sum() == 1
    back = load_recording(fused)  # the file declares its NaN cell: it reads back, and analyses
    assert np.isnan(back.gyros).sum() == 1 and any("1 gyro value not measured" in w for w in back.warnings)
    status = main(["analyze", str(fused)])
    out, err = capsys.readouterr()
    assert status == 0 and "N " in out and "not measured" in err, err


def test_one_gyro_is_an_error(capsys, tmp_path, data):
    path = tmp_path / "one.csv"
    write_recording(path, np.arange(len(data)) / RATE, data[:, :1], rate_hz=RATE)
    status, _, err = _run(capsys, path)
    assert status == 2 and "at least 2 gyro" in err and str(path) in err


def test_too_many_samples_asked_is_an_error(capsys, recording):
    status, _, err = _run(capsys, recording, "--samples", 10**6)
    assert status == 2 and "--samples" in err


def test_r_without_quantization_changes_r(capsys, recording):
    docs = []
    for extra in ((), ("--r-without-quantization",)):
        status, out, err = _run(capsys, recording, "--json", *extra)
        assert status == 0, err
        docs.append(json.loads(out))
    assert docs[0]["parameters"]["quantization_in_r"] and not docs[1]["parameters"]["quantization_in_r"]
    # a smaller R lets the filter follow the data more closely: a larger static 1-sigma
    assert docs[1]["vg1"]["std"] > docs[0]["vg1"]["std"]


def test_segment_longest_fuses_the_longest_gap_free_segment(capsys, tmp_path, data):
    t = np.arange(len(data)) / RATE
    t[4000:] += 5.0  # 5 s of frames lost after row 4000
    path = tmp_path / "gap.csv"
    write_recording(path, t, data, rate_hz=RATE)
    status, out, err = _run(capsys, path, "--json", "--segment", "longest")
    assert status == 0, err
    assert json.loads(out)["samples"] == 4000
    assert "longest gap-free segment" in err


def test_bandwidth_and_smooth_reach_the_json(capsys, recording):
    status, out, err = _run(capsys, recording, "--json", "--bandwidth", 5, "--smooth")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["vg1"]["bandwidth_hz"] == pytest.approx(5.0, rel=1e-4)
    assert doc["vg2"]["bandwidth_hz"] == pytest.approx(5.0, rel=1e-4)
    assert doc["bandwidth_hz"] == 5.0 and doc["comparison"]["full_model"]["bandwidth_hz"] == pytest.approx(
        5.0
    )
    keys = {"mean", "vg1", "vg2", "mean_lowpass", "weighted_mean_lowpass", "full_model", "vg1_smoothed"}
    assert keys <= set(doc["outputs"])
    assert doc["outputs"]["vg1"]["std"] == doc["vg1"]["std"]
    assert doc["outputs"]["mean"]["std"] == doc["mean"]["std"]  # mean.std stays the unfiltered mean
    assert doc["outputs"]["vg1_smoothed"]["std"] < doc["vg1"]["std"]
    assert doc["dynamic"]["full_model"]["rms"] > 0


def test_bandwidth_and_omega_step_together_is_an_error(capsys, recording):
    status, out, err = _run(capsys, recording, "--bandwidth", 5, "--omega-std", 1e-3)
    assert status == 2 and err.startswith("error:") and "--bandwidth" in err
    status, out, err = _run(capsys, recording, "--bandwidth", 80)
    assert status == 2 and "Nyquist" in err


def test_text_output_reports_the_bandwidths_and_the_comparison(capsys, recording):
    status, out, err = _run(capsys, recording)
    assert status == 0, err
    assert "bandwidth (-3 dB, a rate common to all gyros): VG1" in out
    assert "weighted_mean_lowpass" in out and "full_model" in out


def test_a_ros_bag_is_fused(capsys, tmp_path):
    from bags import simulated_imu, write_ros1_bag

    bag = write_ros1_bag(tmp_path / "imu.bag", {"/imu": simulated_imu(3000, 100.0, seed=2)})
    status, out, _ = _run(capsys, bag, "--topic", "/imu", "--json")
    doc = json.loads(out)
    assert (
        status == 0
        and [s["name"] for s in doc["single"]] == ["gyro_x", "gyro_y", "gyro_z"]
        and doc["samples"] == 3000
    )
