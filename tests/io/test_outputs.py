"""io.outputs: the kind of the final target decides how an output is written; nothing is destroyed.

Device nodes are made with ``os.mknod`` in the test's own directory (a copy of /dev/null's 1,3) when
root; the machine's own /dev nodes are never opened for writing.
"""

from __future__ import annotations

import contextlib
import os
import stat
import sys
import threading

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io.outputs import (
    FILE,
    NEW,
    STREAM,
    OutputFile,
    check_output,
    check_outputs,
    check_recording_target,
    output_kind,
    own_descriptor,
    write_output,
)
from vgyro_gui.io.writer import write_recording

needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="mknod of a character device needs root")


def write_text(text: str):
    return lambda stream: stream.write(text)


def read_fifo(path, into: list) -> threading.Thread:
    """A reader of the FIFO ``path`` on a thread of its own (the writer blocks until it opens)."""

    def read() -> None:
        with open(path, "rb") as fifo:
            into.append(fifo.read())

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    return reader


@pytest.fixture
def devnull(tmp_path):
    """A character device like /dev/null (1, 3), made in the test's directory."""
    node = tmp_path / "devnull"
    os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    return node


def test_a_new_path_and_a_plain_file_are_replaced_atomically_and_keep_the_mode(tmp_path):
    target = tmp_path / "out.csv"
    assert output_kind(target) == NEW
    write_output(target, write_text("one\n"))
    assert output_kind(target) == FILE and target.read_text() == "one\n"
    target.chmod(0o640)
    inode = target.stat().st_ino
    write_output(target, write_text("two\n"))
    assert target.read_text() == "two\n" and target.stat().st_ino != inode
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_a_symlink_is_kept_and_its_target_replaced_in_the_targets_directory(tmp_path):
    (tmp_path / "real").mkdir()
    real = tmp_path / "real" / "coeffs.csv"
    real.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    with pytest.raises(DataError, match="the file exists .use --force"):
        check_output(link)
    assert check_output(link, force=True) == link
    seen = []
    write_output(link, lambda stream: (seen.append(os.listdir(tmp_path / "real")), stream.write("new\n")))
    assert any(name.startswith(".coeffs.csv.") for name in seen[0])  # the temporary beside the target
    assert link.is_symlink() and real.read_text() == "new\n"
    dangling = tmp_path / "dangling.csv"
    dangling.symlink_to(tmp_path / "real" / "later.csv")
    write_output(dangling, write_text("made\n"))
    assert dangling.is_symlink() and (tmp_path / "real" / "later.csv").read_text() == "made\n"


def test_a_fifo_is_written_through_without_force(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert output_kind(fifo) == STREAM and check_output(fifo) == fifo
    got: list[bytes] = []
    reader = read_fifo(fifo, got)
    write_output(fifo, write_text("through\n"))
    reader.join(5)
    assert got == [b"through\n"] and stat.S_ISFIFO(os.stat(fifo).st_mode)
    link = tmp_path / "to-pipe"
    link.symlink_to(fifo)
    reader = read_fifo(fifo, got)
    write_output(link, write_text("via link\n"))
    reader.join(5)
    assert got[1] == b"via link\n" and link.is_symlink()


@needs_root
def test_a_character_device_is_written_through_and_survives(devnull, tmp_path):
    assert check_output(devnull) == devnull  # no --force needed
    write_output(devnull, write_text("gone\n"))
    link = tmp_path / "stdout-like"
    link.symlink_to(devnull)
    write_output(link, write_text("gone\n"), binary=False)
    assert stat.S_ISCHR(os.stat(devnull).st_mode) and os.stat(devnull).st_rdev == os.makedev(1, 3)
    assert link.is_symlink() and sorted(p.name for p in tmp_path.iterdir()) == ["devnull", "stdout-like"]


@needs_root
def test_a_recording_to_a_device_node_is_refused_and_the_node_kept(devnull, tmp_path):
    with pytest.raises(DataError, match="is a stream .* a recording is written to a regular file"):
        check_recording_target(devnull, force=True)
    link = tmp_path / "rec.csv"
    link.symlink_to(devnull)
    with pytest.raises(DataError, match="a recording is written to a regular file"):
        check_recording_target(link, force=True)
    assert stat.S_ISCHR(os.stat(devnull).st_mode)


def test_dash_is_stdout(capsys):
    assert own_descriptor("-") == 1 and output_kind("-") == STREAM and check_output("-") is not None
    print("table")
    write_output("-", write_text("a,b\n"))
    assert capsys.readouterr().out == "table\na,b\n"
    with pytest.raises(DataError, match="a recording is written to a regular file"):
        check_recording_target("-")


def test_a_link_to_one_of_our_descriptors_writes_it_without_reopening(tmp_path):
    read_end, write_end = os.pipe()
    try:
        link = tmp_path / "fd-link"
        link.symlink_to(f"/proc/self/fd/{write_end}")
        assert own_descriptor(link) == write_end and own_descriptor(f"/dev/fd/{write_end}") == write_end
        write_output(link, write_text("piped\n"))
        assert os.read(read_end, 100) == b"piped\n"
    finally:
        os.close(read_end)
        os.close(write_end)
    assert own_descriptor("/dev/stdout") == 1 and own_descriptor(tmp_path / "x") is None
    assert sys.stdout is not None  # the real stdout was never reopened


def test_a_directory_and_a_socket_are_refused_in_one_line(tmp_path):
    with pytest.raises(DataError, match="is a directory; --csv names the file to write"):
        check_output(tmp_path, force=True, option="--csv")
    import socket

    path = tmp_path / "s"
    with socket.socket(socket.AF_UNIX) as server:
        server.bind(str(path))
        with pytest.raises(DataError, match="is a socket, which vgyro does not write to"):
            write_output(path, write_text("x"))


def test_an_input_and_its_sidecars_are_refused_even_with_force(tmp_path):
    source = tmp_path / "REC.csv"
    source.write_text("t,gyro1\n")
    for name in ("REC.csv.json", "REC.json"):
        with pytest.raises(DataError, match="is the sidecar of the input"):
            check_output(tmp_path / name, force=True, inputs=(source,))
    (tmp_path / "REC.csv.json").write_text("{}")
    link = tmp_path / "side-link.json"
    link.symlink_to(tmp_path / "REC.csv.json")
    with pytest.raises(DataError, match="is the sidecar of the input"):
        check_output(link, force=True, inputs=(source,))
    with pytest.raises(DataError, match="is this command's input"):
        check_output(source, force=True, inputs=(None, source))
    with pytest.raises(DataError, match="named by both --csv and --kalibr"):
        check_outputs({"--csv": tmp_path / "a", "--kalibr": tmp_path / "a"}, inputs=(source,))


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old\n")
    output = OutputFile(target, what="export")
    output.stream.write("half")
    output.discard()
    assert target.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_a_recording_and_its_sidecar_to_stdout(capsysbinary):
    write_recording("-", np.arange(2) / 10.0, np.zeros((2, 1)), sidecar={"note": 1})
    out = capsysbinary.readouterr().out.decode()
    assert out.startswith("# vgyro recording") and out.endswith("0.100000000,0\n")


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_a_streamed_recording_goes_through_a_fifo(tmp_path, suffix):
    import io

    from vgyro_gui.io.recording_stream import RecordingStream

    fifo = tmp_path / f"fused{suffix}"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = read_fifo(fifo, got)
    stream = RecordingStream(fifo, ["gyro1", "VG1"], ["fused"], 100.0)
    stream.write(np.arange(3) / 100.0, np.ones((3, 2)))
    stream.close()
    reader.join(5)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and sorted(p.name for p in tmp_path.iterdir()) == [fifo.name]
    if suffix == ".csv":
        assert got[0].decode().splitlines()[-1] == "0.020000000,1,1"
    else:
        with np.load(io.BytesIO(got[0])) as archive:
            assert archive["gyros"].shape == (3, 2) and list(archive["t"]) == [0.0, 0.01, 0.02]


def test_replace_text_rewrites_in_place_only_on_a_full_disk_and_only_when_asked(full_filesystem):
    from vgyro_gui.io.outputs import DiskFull, replace_text

    side, filler = full_filesystem / "rec.csv.json", full_filesystem / "filler"
    os.truncate(filler, filler.stat().st_size - 16384)  # room for the sidecar and its temporary file
    replace_text(side, '{"frames": 1}\n', in_place_when_full=True)  # room: the atomic replace
    assert side.read_text() == '{"frames": 1}\n'
    with contextlib.suppress(OSError), open(filler, "ab") as more:  # full again: what fits is written
        more.write(b"\0" * 65536)
    with pytest.raises(DiskFull, match="rec.csv.json: cannot write the sidecar: No space left"):
        replace_text(side, '{"frames": 2}\n', what="sidecar")
    assert side.read_text() == '{"frames": 1}\n'  # left as it was
    replace_text(side, '{"frames": 3}\n', what="sidecar", in_place_when_full=True)
    assert side.read_text() == '{"frames": 3}\n'
    with pytest.raises(DiskFull):  # nothing to rewrite in place: a new path stays a failure
        replace_text(full_filesystem / "new.json", "{}\n", in_place_when_full=True)
    assert sorted(p.name for p in full_filesystem.iterdir()) == ["filler", "rec.csv.json"]  # no temporary
