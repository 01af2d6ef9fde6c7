"""`vgyro analyze A B ... --summary`: the rows against each file's own `analyze --json`, bad files,
folders and patterns, and the single-file output left as it was."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from tests.faulty_recording import faulty_rates
from vgyro_gui.cli import main
from vgyro_gui.commands.analyze_batch import expand_inputs
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.summary import SUMMARY_COLUMNS

RATE = 100.0


def write_csv(path, values, t):
    names = ",".join(f"gyro{i + 1}" for i in range(values.shape[1]))
    np.savetxt(
        path, np.column_stack([t, values]), delimiter=",", header=f"t,{names}", comments="", fmt="%.17g"
    )
    return str(path)


def odd_recording(path):
    return write_csv(path, *reversed(faulty_rates()))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("batch")
    plain = write_csv(
        folder / "plain.csv", simulate_array(PAPER_PRESET, 6000, RATE, seed=6), np.arange(6000) / RATE
    )
    return {"odd": odd_recording(folder / "odd.csv"), "plain": plain, "folder": folder}


def read_summary(path):
    with open(path, encoding="utf-8") as handle:
        lines = [line for line in handle if not line.startswith("#")]
    return list(csv.DictReader(lines))


def json_of(capsys, path):
    assert main(["analyze", path, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def number(cell: str):
    return None if cell == "" else float(cell)


def test_summary_rows_are_the_numbers_of_each_files_json(files, tmp_path, capsys):
    summary = tmp_path / "summary.csv"
    assert main(["analyze", files["odd"], files["plain"], "--summary", str(summary)]) == 0
    err = capsys.readouterr().err
    assert f"[1/2] {files['odd']}: 3 gyros, 7,900 samples used" in err
    assert f"[2/2] {files['plain']}: 3 gyros, 6,000 samples used" in err
    rows = read_summary(summary)
    assert list(rows[0]) == list(SUMMARY_COLUMNS)
    assert [(r["file"], r["gyro"]) for r in rows] == [
        (files[k], f"gyro{i}") for k in ("odd", "plain") for i in (1, 2, 3)
    ]
    for key in ("odd", "plain"):
        doc = json_of(capsys, files[key])
        q = doc["data_quality"]
        mine = [r for r in rows if r["file"] == files[key]]
        for i, (g, row) in enumerate(zip(doc["gyros"], mine)):
            assert float(row["rate_hz"]) == doc["rate_hz"] and int(row["samples_used"]) == doc["samples"]
            assert int(row["span_samples"]) == q["span_samples"] and int(row["gaps"]) == q["gaps"]
            assert int(row["missing_samples"]) == q["missing_samples"]
            assert float(row["longest_gap_s"]) == q["longest_gap_s"]
            assert int(row["spikes_record"]) == q["spikes"]
            assert int(row["spikes"]) == q["spike_gyros"].count(i)
            assert int(row["stuck_samples"]) == sum(r["length"] for r in q["stuck_runs"] if r["gyro"] == i)
            assert int(row["motion_stretches"]) == len(q["motion"])
            assert float(row["motion_s"]) == pytest.approx(
                sum(m["t_end_s"] - m["t_start_s"] for m in q["motion"])
            )
            coefficients = g["coefficients"]
            for symbol, name in [(TERM_INFO[t].symbol, t) for t in TERMS] + [
                ("Tc", "output_filter_time_constant")
            ]:
                c = coefficients[name]
                assert number(row[symbol]) == c["value"], (key, g["name"], symbol)
                assert number(row[f"{symbol}_sigma"]) == c["sigma"]
                assert number(row[f"{symbol}_bound"]) == c["upper_bound"]
                assert row[f"{symbol}_unit"] == c["unit"]
            joint = g["joint_fit"]
            assert float(row["fit_tau_min_s"]) == joint["tau_s"][0]
            assert float(row["fit_tau_max_s"]) == joint["tau_s"][-1]
            assert float(row["chi2"]) == joint["chi2"] and int(row["dof"]) == joint["dof"]
            assert (
                float(row["p_value"]) == joint["p_value"]
                and float(row["sigma_scale"]) == joint["sigma_scale"]
            )
            assert row["fit_rejected"] == str(joint["rejected"])
            assert row["outside_band"] == str(not all(joint["in_band"]))
            bounds = [
                TERM_INFO[t].symbol
                for t in TERMS
                if coefficients[t]["value"] is None and coefficients[t]["upper_bound"] is not None
            ]
            assert row["bounds"].split() == bounds
            assert row["left_out"].split() == [TERM_INFO[t].symbol for t in joint["terms_left_out"]]
            assert row["error"] == ""
    odd = [r for r in rows if r["file"] == files["odd"]]
    # the odd record's faults land on the right gyros, and make them doubtful
    assert [r["stuck_clipped"] for r in odd] == ["False", "False", "True"]
    assert [int(r["spikes"]) for r in odd] == [0, 1, 0]
    assert all(r["doubtful"] == "True" for r in odd) and odd[0]["gaps"] == "1"


def test_a_bad_file_is_one_error_line_and_the_others_go_on(files, tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,gyro1\n0,1\noops\n")
    summary = tmp_path / "s.csv"
    report = tmp_path / "r.html"
    code = main(
        [
            "analyze",
            str(bad),
            files["plain"],
            str(tmp_path / "none.csv"),
            "--summary",
            str(summary),
            "--report",
            str(report),
        ]
    )
    err = capsys.readouterr().err.splitlines()
    assert code == 2
    errors = [line for line in err if line.startswith("error:")]
    assert len(errors) == 2 and f"{bad} line 3" in errors[0] and "none.csv" in errors[1]
    assert "Traceback" not in "\n".join(err)
    rows = read_summary(summary)
    assert [r["file"] for r in rows] == [str(bad), *[files["plain"]] * 3, str(tmp_path / "none.csv")]
    assert rows[0]["error"] == errors[0].removeprefix("error: ") and rows[0]["gyro"] == ""
    assert rows[1]["error"] == "" and rows[1]["N"] != ""
    html = report.read_text(encoding="utf-8")  # the recordings analysed, compared: here the one
    assert "<title>Noise characterisation</title>" in html and "bad.csv" not in html


def test_a_folder_and_a_pattern_expand_sorted(files, tmp_path, capsys):
    folder = files["folder"]
    (folder / "notes.json").write_text("{}")  # not a recording: left alone
    (folder / "summary.csv").write_text("# vgyro analyze summary: one row per ...\nfile,gyro\n")  # a result
    (folder / ".hidden.csv").write_text("t,g\n")
    (folder / "bag").mkdir()
    (folder / "bag" / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")  # a ROS 2 bag
    expected = [str(folder / "bag"), files["odd"], files["plain"]]
    assert expand_inputs([str(folder)]) == [(s, None) for s in expected]
    assert expand_inputs([str(folder / "p*.csv"), files["odd"]]) == [
        (files["plain"], None),
        (files["odd"], None),
    ]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert expand_inputs([str(empty)])[0][1].startswith(f"{empty}: no recordings in the folder")
    assert main(["analyze", str(tmp_path / "zz*.csv"), "--summary", str(tmp_path / "s.csv")]) == 2
    assert "error: " + str(tmp_path / "zz*.csv") + ": the pattern matches no file" in capsys.readouterr().err


def test_several_files_refuse_per_file_outputs_before_any_analysis(files, capsys):
    assert main(["analyze", files["odd"], files["plain"], "--json", "--summary", "s.csv"]) == 2
    assert "--json" in capsys.readouterr().err
    assert main(["analyze", files["odd"], files["plain"]]) == 2
    assert "--summary" in capsys.readouterr().err
    assert main(["analyze", files["odd"], files["plain"], "--summary", files["plain"]]) == 2
    assert "is this command's input" in capsys.readouterr().err


def test_one_file_keeps_its_output_and_writes_the_summary_beside(files, tmp_path, capsys):
    assert main(["analyze", files["plain"], "--json"]) == 0
    before = capsys.readouterr()
    summary, report = tmp_path / "one.csv", tmp_path / "one.html"
    assert (
        main(["analyze", files["plain"], "--json", "--summary", str(summary), "--report", str(report)]) == 0
    )
    after = capsys.readouterr()
    assert after.out == before.out
    assert after.err == before.err + f"note: wrote {summary}\nnote: wrote {report}\n"
    assert len(read_summary(summary)) == 3
    html = report.read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>") and f"{files['plain']} &middot; vgyro" in html


def test_accelerometer_rows_are_the_numbers_of_the_files_json(tmp_path, capsys):
    """An IMU's accelerometer axes get rows after its gyros (``sensor`` "accelerometer"), their
    coefficients in IEEE Std 1293 names' units exactly as ``analyze --json``'s ``accelerometers``."""
    from vgyro_gui.core.channel_kinds import ACCELEROMETER
    from vgyro_gui.core.simulation.gyro_array import GyroNoise
    from vgyro_gui.io.writer import write_recording

    n = 6000
    gyros = simulate_array(PAPER_PRESET, n, RATE, seed=8)
    accel = simulate_array((GyroNoise(N=0.12, K=60.0), GyroNoise(N=0.2, K=30.0)), n, RATE, seed=9)
    imu = tmp_path / "imu.csv"
    write_recording(imu, np.arange(n) / RATE, np.hstack([gyros, accel]), names=(*GYROS, "acc_x", "acc_y"))
    summary = tmp_path / "summary.csv"
    assert main(["analyze", str(imu), files_plain(tmp_path), "--summary", str(summary)]) == 0
    assert f"[1/2] {imu}: 3 gyros, 2 accelerometers, 6,000 samples used" in capsys.readouterr().err
    rows = [r for r in read_summary(summary) if r["file"] == str(imu)]
    assert [(r["gyro"], r["sensor"]) for r in rows] == [(g, "gyro") for g in GYROS] + [
        ("acc_x", "accelerometer"),
        ("acc_y", "accelerometer"),
    ]
    doc = json_of(capsys, str(imu))
    for a, row in zip(doc["accelerometers"], rows[3:]):
        for t, name in zip(TERMS, ACCELEROMETER.terms):
            c, symbol = a["coefficients"][name], TERM_INFO[t].symbol
            assert number(row[symbol]) == c["value"] and row[f"{symbol}_unit"] == c["unit"]
            assert number(row[f"{symbol}_sigma"]) == c["sigma"]
            assert number(row[f"{symbol}_bound"]) == c["upper_bound"]
        assert row["N_unit"] == "m/s/h^0.5" and row["B_unit"] == "mg"
        assert float(row["chi2"]) == a["joint_fit"]["chi2"] and int(row["samples_used"]) == doc["samples"]
    assert (
        main(
            [
                "analyze",
                str(imu),
                files_plain(tmp_path),
                "--summary",
                str(summary),
                "--force",
                "--channels",
                "gyro",
            ]
        )
        == 0
    )
    assert {r["sensor"] for r in read_summary(summary)} == {"gyro"}


GYROS = ("gyro1", "gyro2", "gyro3")


def files_plain(folder):
    return write_csv(
        folder / "plain.csv", simulate_array(PAPER_PRESET, 3000, RATE, seed=6), np.arange(3000) / RATE
    )
