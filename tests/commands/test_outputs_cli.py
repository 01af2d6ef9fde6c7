"""Every command's outputs through io.outputs: nothing replaced without --force, inputs and their
sidecars never written, streams written through, device nodes never replaced (made with mknod in the
test's directory; the machine's own /dev is never written)."""

from __future__ import annotations

import os
import stat
import threading

import numpy as np
import pytest
from fuzzing import run_cli_output

from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.writer import write_recording

RATE = 100.0


@pytest.fixture
def rec(tmp_path):
    path = tmp_path / "REC.csv"
    write_recording(path, np.arange(3000) / RATE, simulate_array(PAPER_PRESET, 3000, RATE, seed=2))
    return path


def test_analyze_csv_needs_force_over_a_file_and_never_writes_the_sidecar(rec, tmp_path, capsys):
    coeffs = tmp_path / "c.csv"
    coeffs.write_text("mine\n")
    code, err = run_cli_output(["analyze", str(rec), "--csv", str(coeffs)], capsys)
    assert code == 2 and "c.csv: the file exists (use --force" in err and coeffs.read_text() == "mine\n"
    assert run_cli_output(["analyze", str(rec), "--csv", str(coeffs), "--force"], capsys)[0] == 0
    assert coeffs.read_text().startswith("#")
    sidecar = tmp_path / "REC.csv.json"
    sidecar.write_text('{"vgyro_sidecar": 1}')
    for option in ("--kalibr", "--allan-csv", "--csv"):
        code, err = run_cli_output(["analyze", str(rec), option, str(sidecar), "--force"], capsys)
        assert code == 2 and f"is the sidecar of the input {rec}; choose another {option}" in err
    assert sidecar.read_text() == '{"vgyro_sidecar": 1}'


def test_analyze_writes_a_fifo_through(rec, tmp_path, capsys):
    fifo = tmp_path / "coeffs.fifo"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()), daemon=True)
    reader.start()
    assert run_cli_output(["analyze", str(rec), "--csv", str(fifo)], capsys)[0] == 0
    reader.join(5)
    assert got and b"gyro1" in got[0] and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_fuse_output_through_a_symlink_keeps_the_link(rec, tmp_path, capsys):
    real = tmp_path / "fused.csv"
    real.write_text("old\n")
    link = tmp_path / "latest.csv"
    link.symlink_to(real)
    code, err = run_cli_output(["fuse", str(rec), "--output", str(link)], capsys)
    assert code == 2 and "exists" in err
    assert run_cli_output(["fuse", str(rec), "--output", str(link), "--force"], capsys)[0] == 0
    assert link.is_symlink() and real.read_text().startswith("# vgyro recording")
    code, err = run_cli_output(["fuse", str(rec), "--output", str(tmp_path / "REC.json"), "--force"], capsys)
    assert code == 2 and "sidecar of the input" in err


@pytest.mark.skipif(os.geteuid() != 0, reason="mknod of a character device needs root")
def test_record_on_a_device_node_is_refused_and_the_node_kept(tmp_path, capsys):
    node = tmp_path / "ptmx-like"
    os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    for args in (["-o", str(node)], ["-o", str(node), "--force"]):
        code, err = run_cli_output(
            ["record", "--port", str(tmp_path / "none"), "--seconds", "1", *args], capsys
        )
        assert code == 2 and "a recording is written to a regular file" in err
    assert stat.S_ISCHR(os.stat(node).st_mode)
    sidecar_node = tmp_path / "r.csv.json"
    os.mknod(sidecar_node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    code, err = run_cli_output(["record", "--port", str(tmp_path / "none"), "--seconds", "1", "-o",
                                str(tmp_path / "r.csv")], capsys)  # fmt: skip
    assert code == 2 and "r.csv.json: is a stream" in err and stat.S_ISCHR(os.stat(sidecar_node).st_mode)


def test_record_never_writes_over_its_frame_description(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text("kept\n")
    code, err = run_cli_output(["record", "--port", str(tmp_path / "none"), "--seconds", "1", "--frame-spec",
                                str(spec), "-o", str(spec), "--force"], capsys)  # fmt: skip
    assert code == 2 and spec.read_text() == "kept\n"


def test_simulate_to_a_directory_is_one_line(tmp_path, capsys):
    code, err = run_cli_output(["simulate", "-o", str(tmp_path), "--samples", "10"], capsys)
    assert code == 2 and "error:" in err
