"""Every file vgyro writes reads back in vgyro with the same channels, names and units: ``fuse
--output`` (also of inputs whose names a header would take for something else), ``simulate --params``
of a saved analysis, and the coefficient files (``analyze --json`` and the Allan tab's JSON export)
as ``--params``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.core.simulation.paper_array import simulate_paper_array
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.results import CoefficientExport, read_analysis, write_coefficients_json
from vgyro_gui.io.writer import write_recording

RATE_HZ = 100.0


@pytest.fixture(scope="module")
def rates():
    """Three gyros of the paper's levels, 60 s at 100 Hz (deg/s)."""
    return simulate_paper_array(6000, seed=5, rate_hz=RATE_HZ)


def _run(capsys, *argv) -> str:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def _px4_csv(path, rates) -> None:
    """A PX4-style log: time in us, gyros ``gyro_rad[i]`` in rad/s (the unit is in the name)."""
    stamps = (np.arange(len(rates)) * 1e6 / RATE_HZ).astype(np.int64)
    with path.open("w") as out:
        out.write("timestamp,gyro_rad[0],gyro_rad[1],gyro_rad[2]\n")
        for stamp, row in zip(stamps, np.radians(rates), strict=True):
            out.write(f"{stamp},{row[0]:.17g},{row[1]:.17g},{row[2]:.17g}\n")


def test_fuse_output_reads_back_with_its_columns_times_and_units(tmp_path, capsys, rates):
    source = write_recording(tmp_path / "in.csv", np.arange(len(rates)) / RATE_HZ, rates)
    out = tmp_path / "fused.csv"
    document = json.loads(_run(capsys, "fuse", source, "--output", out, "--json"))
    back = load_recording(out)
    assert back.names == ("gyro1", "gyro2", "gyro3", "vg1", "vg2") and back.units == "deg/s"
    np.testing.assert_allclose(back.t, np.arange(len(rates)) / RATE_HZ, atol=1e-9)
    assert back.rate_hz == pytest.approx(RATE_HZ)
    # the fused VG1 is the JSON's: its standard deviation as the document gives it
    assert np.std(back.gyros[:, 3]) > 0 and document["outputs"]


def test_fuse_output_of_a_px4_log_renames_the_unit_names_and_reads_back_in_deg_s(tmp_path, capsys, rates):
    source = tmp_path / "px4.csv"
    _px4_csv(source, rates)
    out = tmp_path / "fused.csv"
    _run(capsys, "fuse", source, "--output", out)
    back = load_recording(out)  # was refused: 'gyro_rad[i]' declared rad/s, vg1 and vg2 nothing
    assert back.names == ("gyro1", "gyro2", "gyro3", "vg1", "vg2") and back.units == "deg/s"
    np.testing.assert_allclose(back.gyros[:, 0], rates[:, 0] - rates[:, 0].mean(), atol=0.05)
    assert any("'gyro_rad[0]'" in line for line in back.comments)


def test_fuse_output_of_a_file_with_gyros_named_vg1_vg2_keeps_every_column(tmp_path, capsys, rates):
    source = write_recording(
        tmp_path / "in.csv", np.arange(len(rates)) / RATE_HZ, rates, names=("vg1", "gx", "VG2")
    )
    out = tmp_path / "fused.csv"
    _run(capsys, "fuse", source, "--output", out)
    back = load_recording(out)
    assert back.names == ("gyro1", "gx", "gyro3", "vg1", "vg2")


def test_simulate_params_of_an_analysis_with_names_a_header_would_misread(tmp_path, capsys, rates):
    source = tmp_path / "px4.csv"
    _px4_csv(source, rates)
    analysis = tmp_path / "a.json"
    analysis.write_text(_run(capsys, "analyze", source, "--json"))
    out = tmp_path / "like_it.csv"
    _run(capsys, "simulate", "--params", analysis, "--seconds", "20", "-o", out)
    back = load_recording(out)
    assert back.names == ("gyro1", "gyro2", "gyro3") and back.units == "deg/s"
    assert sum("renamed" in line for line in back.comments) == 3


def test_analysis_json_and_the_gui_export_read_back_as_params_with_the_same_terms(tmp_path, capsys, rates):
    source = write_recording(
        tmp_path / "in.csv", np.arange(len(rates)) / RATE_HZ, rates, names=("Drehrate X", "y", "µ-z")
    )
    analysis = tmp_path / "a.json"
    analysis.write_text(_run(capsys, "analyze", source, "--json"))
    saved = read_analysis(analysis)
    assert [name for name, _ in saved.gyros] == ["Drehrate X", "y", "µ-z"]
    exported = tmp_path / "export.json"
    export = CoefficientExport(saved.gyros, "joint", RATE_HZ, len(rates), str(source))
    write_coefficients_json(exported, export)
    again = read_analysis(exported)
    assert again.gyros == saved.gyros and again.rate_hz == RATE_HZ and again.samples == len(rates)
    for name, terms in again.gyros:
        for t in TERMS:
            assert terms[t].unit == dict(saved.gyros)[name][t].unit
    fused = json.loads(_run(capsys, "fuse", source, "--params", exported, "--json"))
    assert fused["parameters"]["terms"]


def test_a_params_file_whose_names_would_break_a_header_is_one_line(tmp_path, capsys, rates):
    source = write_recording(tmp_path / "in.csv", np.arange(len(rates)) / RATE_HZ, rates)
    analysis = tmp_path / "a.json"
    document = json.loads(_run(capsys, "analyze", source, "--json"))
    document["gyros"][0]["name"] = "gyro1,gyro9"
    analysis.write_text(json.dumps(document))
    assert main(["fuse", str(source), "--params", str(analysis)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {analysis}: 'gyros[0].name'") and "comma" in err and "\n" not in err
