"""``vgyro record --frame-spec`` and ``vgyro serve-sim --frame-spec`` as real processes on
pseudo-terminals: the sample board's stream replayed, a simulated 24-gyro board, bad descriptions."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import tty

import numpy as np
import pytest
from mimu_decode import DATA, SPEC, independent_decode
from test_record import start_record

from vgyro_gui.acquisition.aux_channels import AuxChannels
from vgyro_gui.acquisition.protocol import format_from_spec
from vgyro_gui.acquisition.recorder import sidecar_path
from vgyro_gui.acquisition.simulated_device import SimulatedDevice
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, ArraySimulator


def write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def read_csv(path) -> tuple[list[str], np.ndarray]:
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    return lines[0].split(","), np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def test_the_sample_board_replayed_on_a_pty_records_24_gyro_columns_equal_to_the_decode(tmp_path):
    if not DATA.is_file():
        pytest.skip(f"real data not found at {DATA}")
    stream = DATA.read_bytes()
    truth = independent_decode(stream)
    master, slave = os.openpty()
    tty.setraw(slave)
    out = tmp_path / "board.csv"
    try:
        # 599.01 s at the description's 62.5 Hz: the window ends with the 37,439th packet
        proc = start_record(
            os.ttyname(slave), out, "--json", "--frame-spec", str(SPEC), "--seconds", "599.01"
        )
        writer = threading.Thread(target=write_all, args=(master, stream), daemon=True)
        writer.start()  # as fast as the pty takes it: the reader must keep up
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        os.close(master)
        os.close(slave)
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout)
    assert (summary["frames"], summary["dropped"], summary["checksum_errors"]) == (37439, 0, 0)
    names, rows = read_csv(out)
    gyro_names = [f"gyro{i}_{a}" for i in range(1, 9) for a in "xyz"]
    assert names == ["t", "host_t", "seq", *gyro_names, *(f"acc{i}_{a}" for i in range(1, 9) for a in "xyz")]
    np.testing.assert_array_equal(np.round(rows[:, 3:27] * 16.4), truth["gyro_counts"])  # every count
    np.testing.assert_allclose(rows[:, 3:27], truth["gyro"], rtol=5e-9, atol=0)  # %.9g in the CSV
    np.testing.assert_allclose(rows[:, 27:], truth["acc"], rtol=5e-9, atol=1e-12)
    np.testing.assert_allclose(rows[:, 0], truth["t"] - truth["t"][0], atol=1e-9)  # t: the device clock
    np.testing.assert_array_equal(rows[:, 2] - rows[0, 2], np.arange(37439))
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["time_source"] == "device" and meta["n_gyros"] == 24 and meta["rate_hz"] == 62.5
    assert meta["aux_columns"] == names[27:] and meta["aux_units"]["acc"] == "m/s^2"


def test_a_simulated_24_gyro_board_streams_through_a_pty_into_a_recording(tmp_path):
    fmt = format_from_spec(SPEC)
    out = tmp_path / "sim.csv"
    with SimulatedDevice(fmt, rate_hz=62.5, seed=5) as device:
        proc = start_record(device.port, out, "--json", "--frame-spec", str(SPEC), "--seconds", "2")
        stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 0, stderr
    assert json.loads(stdout)["frames"] == 125
    names, rows = read_csv(out)
    assert len(names) == 3 + 24 + 24
    seq = rows[:, 2].astype(int)
    noises = [PAPER_PRESET[i % 3] for i in range(24)]
    sent = ArraySimulator(noises, 62.5, seed=5).next_block(int(seq[-1]) + 1)[seq]
    counts = np.clip(np.round(sent * 16.4), -32768, 32767)  # what int16 at 1/16.4 deg/s carries
    np.testing.assert_array_equal(np.round(rows[:, 3:27] * 16.4), counts)
    aux = AuxChannels(fmt.aux_names, ArraySimulator(noises, 62.5, seed=5).seed)
    sent_aux = np.array([aux.next() for _ in range(int(seq[-1]) + 1)])[seq]
    np.testing.assert_allclose(
        rows[:, 27:], np.round(sent_aux / (9.80665 / 2048)) * (9.80665 / 2048), rtol=1e-8
    )
    np.testing.assert_allclose(rows[:, 0], (seq - seq[0]) / 62.5, atol=1e-6)  # from the device clock


@pytest.mark.parametrize("command", ["record", "serve-sim"])
def test_a_bad_description_is_one_error_line_naming_the_file_and_key(tmp_path, command):
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.read_text().replace('type = "uint32"', 'type = "uint24"'))
    args = (
        ["--port", "/dev/null", "--seconds", "1", "-o", str(tmp_path / "x.csv")]
        if command == "record"
        else []
    )
    proc = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", command, "--frame-spec", str(bad), *args],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2
    assert (
        proc.stderr.startswith(f"error: {bad}: fields[2].type: 'uint24' is not one of")
        and proc.stderr.count("\n") == 1
    )
    assert not (tmp_path / "x.csv").exists()
