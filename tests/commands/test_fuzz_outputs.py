"""Fuzzing where the commands write: every kind of target (new, existing file, symlink, dangling
symlink, directory, the input, its sidecars, a character device made with mknod when root, ``-``),
with and without --force, through ``analyze --csv/--allan-csv/--kalibr`` and ``simulate -o``.

Each run ends in exit 0 or one ``error:`` line, and nothing is lost: the input and its sidecar are
unchanged, an existing file changes only with --force and only when it was the target, a symlink
stays a symlink and a device stays a device."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest
from fuzzing import OUTCOMES, fuzz_settings, run_cli_output
from hypothesis import given
from hypothesis import strategies as st

from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.writer import write_recording

FUZZ_OUT = fuzz_settings(15)
KINDS = ["new", "file", "link", "dangling", "directory", "input", "sidecar", "other-sidecar", "stdout"]
KINDS += ["device"] if os.geteuid() == 0 else []


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fuzz-out")
    path = folder / "REC.csv"
    write_recording(path, np.arange(1200) / 100.0, simulate_array(PAPER_PRESET[:2], 1200, 100.0, seed=4))
    (folder / "REC.csv.json").write_text('{"vgyro_sidecar": 1, "units": "deg/s"}')
    return path


def make_target(kind: str, folder, recording):
    """The path of a target of ``kind`` in ``folder`` (made there), and the path it finally names."""
    if kind == "stdout":
        return "-", None
    target = folder / "out.csv"
    if kind == "file":
        target.write_text("precious\n")
    elif kind in ("link", "dangling"):
        real = folder / "real.csv"
        if kind == "link":
            real.write_text("precious\n")
        target.symlink_to(real)
    elif kind == "directory":
        target.mkdir()
    elif kind == "device":
        os.mknod(target, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # a copy of /dev/null
    elif kind == "input":
        return recording, recording
    elif kind in ("sidecar", "other-sidecar"):
        side = recording.with_name("REC.csv.json" if kind == "sidecar" else "REC.json")
        return side, side
    return target, target.resolve()


def snapshot(folder) -> dict:
    """Every entry of ``folder``: its kind and, for regular files, its bytes."""
    entries = {}
    for entry in os.scandir(folder):
        mode = os.lstat(entry.path).st_mode
        body = open(entry.path, "rb").read() if stat.S_ISREG(mode) else None
        entries[entry.name] = (stat.S_IFMT(mode), body)
    return entries


def assert_nothing_lost(before: dict, after: dict, written: set[str], force: bool) -> None:
    for name, (kind, body) in before.items():
        assert name in after, f"{name} removed"
        assert after[name][0] == kind, f"{name} changed kind"
        if after[name][1] != body:
            assert force and name in written, f"{name} overwritten"


@FUZZ_OUT
@given(
    kind=st.sampled_from(KINDS),
    option=st.sampled_from(["--csv", "--allan-csv", "--kalibr", "simulate"]),
    force=st.booleans(),
)
def test_outputs_never_lose_data(tmp_path_factory, recording, capsys, kind, option, force):
    folder = tmp_path_factory.mktemp("case")
    case = folder / "REC.csv"
    case.write_bytes(recording.read_bytes())
    (folder / "REC.csv.json").write_bytes(recording.with_name("REC.csv.json").read_bytes())
    target, final = make_target(kind, folder, case)
    before = snapshot(folder)
    if option == "simulate":
        args = ["simulate", "-o", str(target), "--samples", "200", "--seed", "1"]
    else:
        args = ["analyze", str(case), option, str(target)]
        if option == "--kalibr":
            args += ["--accel-noise-density", "1e-3", "--accel-random-walk", "1e-4"]
    code, err = run_cli_output([*args, *(["--force"] if force else [])], capsys)
    written = {os.path.basename(final)} if final is not None else set()
    inputs = {"REC.csv", "REC.csv.json", "REC.json"} if option != "simulate" else set()  # simulate reads none
    try:
        assert_nothing_lost(before, snapshot(folder), written - inputs, force)
    except AssertionError:
        OUTCOMES["data lost"] += 1
        raise
    if (kind in ("input", "sidecar", "other-sidecar") and inputs) or kind == "directory":
        assert code == 2, (kind, option)
    if kind == "file" and not force:
        assert code == 2 and "use --force" in err
    if kind in ("new", "dangling", "device") and code == 0:
        assert final is None or kind == "device" or final.read_bytes()
