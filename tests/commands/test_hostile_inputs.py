"""Every case of issue 19 through the CLI, in process: one ``error:`` line (exit 2) naming the file,
the place and the problem, or a result; never a traceback, never a numpy warning; nothing lost."""

from __future__ import annotations

import json
import os
import socket
import time

import numpy as np
import pytest
from fuzzing import run_cli

from vgyro_gui.cli import main
from vgyro_gui.io.writer import write_recording

ROWS = 400


@pytest.fixture
def rec(tmp_path):
    """A clean 3-gyro recording: 400 rows at 100 Hz."""
    rng = np.random.default_rng(2)
    return write_recording(
        tmp_path / "rec.csv", np.arange(ROWS) / 100.0, rng.standard_normal((ROWS, 3)) * 0.01
    )


def edited(rec, name: str, edit) -> str:
    """A copy of ``rec`` with ``edit(data lines)`` applied (the header and comments kept)."""
    lines = rec.read_text().splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("t,"))
    body = edit([line.split(",") for line in lines[header + 1 :]])
    out = rec.with_name(name)
    out.write_text("\n".join([*lines[: header + 1], *(",".join(row) for row in body)]) + "\n")
    return str(out)


def cell(row: int, col: int, value: str):
    def edit(rows):
        rows[row][col] = value
        return rows

    return edit


def scaled(factor: float, col: int | None = None):
    def edit(rows):
        for row in rows:
            for c in range(1, len(row)) if col is None else (col,):
                row[c] = repr(float(row[c]) * factor)
        return rows

    return edit


CASES = [
    ("cell 1e308", cell(100, 1, "1e308"), "line 105, column 'gyro1': 1e+308 is outside physical sense"),
    ("column 1e304", scaled(1e304, 1), "column 'gyro1'"),
    ("scaled 1e100", scaled(1e100), "deg/s is outside physical sense (|rate| up to 1e+06 deg/s"),
    ("scaled 1e-100", scaled(1e-100), "every rate is below 1e-30 deg/s in magnitude"),
    ("spike 1e100", cell(7, 2, "1e100"), "line 12, column 'gyro2': 1e+100 deg/s is outside physical sense"),
    ("spike 3.4e38", cell(7, 2, "3.4028235e38"), "float32's largest value"),
    ("t 1e300", lambda rows: [[repr(1e300 * (1 + i)), *r[1:]] for i, r in enumerate(rows)], "column 't'"),
    ("full-width digits", cell(3, 1, "１２"), "line 8, column 'gyro1': '１２' is not a number (non-ASCII"),
]


@pytest.mark.parametrize(("case", "edit", "message"), CASES, ids=[c[0] for c in CASES])
def test_values_outside_physical_sense_are_one_line_errors(rec, capsys, case, edit, message):
    path = edited(rec, "bad.csv", edit)
    for command in ("analyze", "fuse"):
        assert main([command, path]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"error: {path}") and message in err and err.count("\n") == 1, err


@pytest.mark.parametrize("rate", ["1e300", "1e-300"])
def test_a_rate_outside_physical_sense_is_an_error(rec, capsys, rate):
    assert main(["analyze", str(rec), "--rate", rate]) == 2
    assert "is outside physical sense (0.001 to 1e+06 Hz expected)" in capsys.readouterr().err


def test_duplicate_names_in_any_case_are_an_error(rec, capsys):
    path = rec.with_name("dup.csv")
    path.write_text(rec.read_text().replace("t,gyro1,gyro2,gyro3", "t,gyro1,GYRO1,gyro3"))
    assert main(["analyze", str(path)]) == 2
    assert "the column name 'GYRO1' appears twice (as 'gyro1': case is ignored)" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("arrays", "message"),
    [
        ({"gyros": np.ones((300, 2)) * (1 + 1j)}, "'gyros' holds complex numbers"),
        ({"gyros": np.ones((300, 2)), "seq": np.arange(300) + 2**62}, "is beyond 2^53"),
        ({"gyros": np.ones((300, 2)), "seq": np.arange(300) * 1.0 + 1e20}, "is beyond 2^53"),
        ({"gyros": np.ones((300, 2)), "seq": np.arange(300) // 2}, "repeats the sequence number of row 1"),
    ],
)
def test_npz_arrays_that_cannot_be_a_recording_are_errors(tmp_path, capsys, arrays, message):
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    assert run_cli(["analyze", str(path)], capsys) == 2  # no ComplexWarning, no cast warning


def test_a_fifo_a_device_and_a_socket_end_at_once_with_one_line(tmp_path, capsys):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(tmp_path / "sock"))
    cases = {"/dev/urandom": "character device", "/dev/zero": "character device", str(fifo): "FIFO"}
    cases[str(tmp_path / "sock")] = "socket"
    for path, kind in cases.items():
        for args in (["analyze", path], ["fuse", path]):
            started = time.monotonic()
            assert main(args) == 2
            elapsed = time.monotonic() - started
            err = capsys.readouterr().err
            kind_text = f"a {kind}{' (named pipe)' if kind == 'FIFO' else ''}"
            expected = f"is {kind_text}, not a recording file (only regular files are read)"
            assert err == f"error: {path}: {expected}\n"
            assert elapsed < 2.0
    sock.close()


def test_params_that_are_a_fifo_or_dev_zero_end_at_once(rec, tmp_path, capsys):
    fifo = tmp_path / "params.fifo"
    os.mkfifo(fifo)
    for params in (str(fifo), "/dev/zero"):
        started = time.monotonic()
        assert main(["fuse", str(rec), "--params", params]) == 2
        assert time.monotonic() - started < 2.0
        assert "not a --params file (only regular files are read)" in capsys.readouterr().err


def params_document(rec, capsys, tmp_path, edit=None) -> str:
    assert main(["analyze", str(rec), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    if edit is not None:
        edit(doc)
    path = tmp_path / "params.json"
    path.write_text(json.dumps(doc))
    return str(path)


def coefficient(name: str, value):
    def edit(doc):
        doc["gyros"][0]["coefficients"][name]["value"] = value

    return edit


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (coefficient("rate_random_walk", 1e300), "must be a number from 0 to 1e+12 or null, got 1e+300"),
        (coefficient("angle_random_walk", 0), "'gyros[0].coefficients.angle_random_walk.value' is 0"),
        (coefficient("angle_random_walk", 1e-300), "is 1e-300 deg/h^0.5"),
        (coefficient("angle_random_walk", True), "got True"),
        (lambda doc: doc["gyros"][0].update(name="other"), "are not the recording's (gyro1, gyro2, gyro3)"),
    ],
)
def test_params_out_of_range_or_for_other_gyros_are_errors(rec, tmp_path, capsys, edit, message):
    params = params_document(rec, capsys, tmp_path, edit)
    assert main(["fuse", str(rec), "--params", params]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {params}") and message in err and err.count("\n") == 1, err


def test_params_names_can_be_paired_by_order_and_a_bom_is_accepted(rec, tmp_path, capsys):
    params = params_document(rec, capsys, tmp_path, lambda doc: doc["gyros"][0].update(name="renamed"))
    text = open(params, encoding="utf-8").read()
    with open(params, "w", encoding="utf-8-sig") as out:
        out.write(text)
    assert main(["fuse", str(rec), "--params", params, "--params-by-order"]) == 0, capsys.readouterr().err


def test_params_nested_100000_levels_is_an_error(rec, tmp_path, capsys):
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    assert main(["fuse", str(rec), "--params", str(path)]) == 2
    assert "nested more than 64 levels deep" in capsys.readouterr().err


def test_omega_std_out_of_range_is_an_error(rec, capsys):
    assert main(["fuse", str(rec), "--omega-std", "1e300"]) == 2
    assert "--omega-std 1e+300: expected a number of deg/s above 0, up to 1e+06" in capsys.readouterr().err


def test_fuse_never_writes_over_its_input_nor_an_existing_file_without_force(rec, tmp_path, capsys):
    before = rec.read_bytes()
    assert main(["fuse", str(rec), "--output", str(rec)]) == 2
    assert "is this command's input; choose another --output" in capsys.readouterr().err
    assert main(["fuse", str(rec), "--output", str(rec), "--force"]) == 2
    capsys.readouterr()
    assert rec.read_bytes() == before
    other = tmp_path / "fused.csv"
    other.write_text("precious\n")
    assert main(["fuse", str(rec), "--output", str(other)]) == 2
    assert "the file exists (use --force to overwrite it)" in capsys.readouterr().err
    assert other.read_text() == "precious\n"
    assert main(["fuse", str(rec), "--output", str(other), "--force"]) == 0
    assert other.read_text().startswith("# vgyro recording") and not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("samples", [256, 300])
def test_a_fusion_that_passes_the_size_check_does_not_fail_in_the_arma_fit(rec, capsys, samples):
    assert main(["fuse", str(rec), "--samples", str(samples)]) == 0, capsys.readouterr().err
    assert main(["fuse", str(rec), "--samples", "255"]) == 2
    assert "--samples 255: must be 256 to 400" in capsys.readouterr().err
