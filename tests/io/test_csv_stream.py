"""Reading a CSV in blocks: the same table whatever the block size, line and memory limits, progress."""

from __future__ import annotations

import subprocess
import sys
import time
import tracemalloc

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vgyro_gui.core.progress import Cancelled
from vgyro_gui.errors import DataError
from vgyro_gui.io import csv_stream
from vgyro_gui.io.csv_stream import read_table
from vgyro_gui.io.loader import load_recording


def refused(path, **kwargs) -> str:
    with pytest.raises(DataError) as info:
        load_recording(path, **kwargs)
    message = str(info.value)
    assert str(path) in message and "\n" not in message
    return message


def recording_text(rows: int) -> str:
    body = "".join(f"{k / 100:.2f},{k % 7},{-(k % 5)}.5\n" for k in range(rows))
    return "# units: deg/s\nt,gyro1,gyro2\n" + body


def test_a_line_over_1_mb_is_refused_where_it_is(tmp_path):
    path = tmp_path / "long.csv"
    path.write_text(recording_text(3) + "0.03," + "1" * 1_500_000 + ",2\n" + "0.04,1,2\n")
    assert f"{path} line 6: longer than 1 MB; not a recording" in refused(path)


def test_a_file_without_line_ends_is_refused_after_reading_1_mb(tmp_path):
    path = tmp_path / "no_newline.csv"
    path.write_bytes(b"1," * 15_000_000)  # 30 MB, one line
    tracemalloc.start()
    start = time.perf_counter()
    try:
        message = refused(path)
        elapsed = time.perf_counter() - start
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert f"{path} line 1: longer than 1 MB; not a recording" in message
    assert peak < 8e6, f"{peak / 1e6:.1f} MB held to refuse it"  # a few blocks, not the 30 MB file
    assert elapsed < 2.0


def test_a_line_of_just_under_1_mb_is_read(tmp_path):
    path = tmp_path / "wide.csv"
    header = ",".join(f"g{i}" for i in range(1000))  # more columns are refused at the header
    row = ",".join(["1.5" + "0" * 996] * 1000)  # 1 MB lines of 1000 long cells
    path.write_text(f"{header}\n{row}\n{row}\n")
    table = read_table(path)
    assert table.values.shape == (2, 1000) and np.all(table.values == 1.5)


@st.composite
def messy_files(draw):
    """Recording text with comments and blank lines among the rows, LF, CRLF or classic Mac CR, and a
    partial last line."""
    lines = ["# units: deg/s", "t;gyro1;gyro2"]
    for k in range(draw(st.integers(1, 60))):
        kind = draw(st.sampled_from(["row", "row", "row", "comment", "blank", "spaces"]))
        if kind == "row":
            value = draw(st.floats(-1e3, 1e3, allow_nan=False))
            lines.append(f"{k * 0.01:.2f};{value!r};{k}")
        elif kind == "comment":
            lines.append(f"# note {k}: x")
        else:
            lines.append("" if kind == "blank" else "   ")
    newline = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    text = newline.join(lines) + newline
    if draw(st.booleans()):
        text += "9.99;1"  # a partial last line, dropped with a warning
    return text


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=messy_files(), block=st.integers(1, 200))
def test_the_table_does_not_depend_on_the_block_size(tmp_path, monkeypatch, text, block):
    path = tmp_path / "messy.csv"
    path.write_bytes(text.encode("ascii"))
    try:
        whole = read_table(path)
    except DataError as exc:
        whole = str(exc)
    with monkeypatch.context() as patch:  # undone before the next example reads its whole file
        patch.setattr(csv_stream, "BLOCK_BYTES", block)
        try:
            blocks = read_table(path)
        except DataError as exc:
            assert str(exc) == whole
            return
    assert np.array_equal(blocks.values, whole.values)
    assert [blocks.lines[i] for i in range(len(blocks.lines))] == [
        whole.lines[i] for i in range(len(whole.lines))
    ]
    assert (blocks.comments, blocks.metadata, blocks.warnings) == (
        whole.comments,
        whole.metadata,
        whole.warnings,
    )
    assert blocks.unterminated_last == whole.unterminated_last


def test_a_bad_cell_in_a_later_block_is_named(tmp_path, monkeypatch):
    monkeypatch.setattr(csv_stream, "BLOCK_BYTES", 4096)
    path = tmp_path / "bad.csv"
    path.write_text(recording_text(2000) + "20.00,1,x\n")
    assert f"{path} line 2003, column 'gyro2': 'x' is not a number" in refused(path)


def test_a_file_too_large_for_the_memory_is_refused_up_front(tmp_path, monkeypatch):
    path = tmp_path / "big.csv"
    path.write_text(recording_text(100_000))  # 1.4 MB text, 2.4 MB of numbers
    monkeypatch.setattr(csv_stream, "available_memory", lambda: 3_000_000)
    calls = []
    with pytest.raises(DataError) as info:
        read_table(path, progress=calls.append)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and "\n" not in message
    assert "rows x 3 columns needs about" in message and "3 MB is available" in message
    assert calls == []  # refused at the first block, before any progress
    monkeypatch.setattr(csv_stream, "available_memory", lambda: 6_000_000)
    assert read_table(path).values.shape == (100_000, 3)


def test_available_memory_honours_ulimit_v():
    script = (
        "import resource\n"
        "from vgyro_gui.io.files import _status_bytes, available_memory\n"
        "limit = _status_bytes('VmSize') + 200_000_000\n"
        "resource.setrlimit(resource.RLIMIT_AS, (limit, resource.RLIM_INFINITY))\n"
        "print(available_memory())\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert 100_000_000 < int(result.stdout) <= 200_000_000


def test_progress_counts_the_bytes_and_can_cancel(tmp_path, monkeypatch):
    monkeypatch.setattr(csv_stream, "BLOCK_BYTES", 64 * 1024)
    path = tmp_path / "rec.csv"
    path.write_text(recording_text(50_000))
    fractions = []
    load_recording(path, progress=fractions.append)
    assert len(fractions) >= path.stat().st_size // (64 * 1024)
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    seen = []

    def stop_after_two(fraction):
        seen.append(fraction)
        return len(seen) < 2

    with pytest.raises(Cancelled):
        load_recording(path, progress=stop_after_two)
    assert len(seen) == 2

    def cancel(fraction):
        raise Cancelled()

    with pytest.raises(Cancelled):
        load_recording(path, progress=cancel)


def test_the_recording_holds_the_table_not_copies(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_text(recording_text(1000))
    recording = load_recording(path)

    def owner(array):
        while array.base is not None:
            array = array.base
        return array

    # the parsed array itself, its gyro columns compacted (io.readers._own_memory); t a copy of its own
    assert owner(recording.gyros).nbytes == recording.gyros.nbytes == 1000 * 2 * 8
    assert owner(recording.t) is not owner(recording.gyros)
