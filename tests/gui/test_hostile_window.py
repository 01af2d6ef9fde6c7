"""The window's error paths walked as a hostile user would (issue 31): session files that are devices,
FIFOs, deeply nested, of the wrong types or huge; a one-column file; a clock that jumps to the Unix
epoch; a ROS bag that is a FIFO; recordings whose fusion cannot be computed. Each ends in one dialog
naming the file and the problem, in the user's terms: never "internal error", never a traceback on
stderr, never a hang (each waits at most :data:`LIMIT_MS`). Each case is tallied in
``fuzzing.OUTCOMES`` (``-p fuzzing`` prints the counts)."""

from __future__ import annotations

import copy
import json
import os
import stat

import numpy as np
import pytest
from fusion_helpers import RUN_TIMEOUT_MS
from fuzzing import OUTCOMES
from pytestqt.exceptions import TimeoutError
from test_session_fuzz import valid_session

from vgyro_gui.io.writer import write_recording

#: the longest any of these cases may take before its dialog, ms (a hang fails the test)
LIMIT_MS = 20_000
#: wrong values put at every key of a valid session, one at a time
WRONG_VALUES = ("text", [1, [2]], None)


def dialog_after(qtbot, w, open_it) -> str:
    """Run ``open_it()`` and return the text of the error dialog it ends in (fails on a hang)."""
    w.error_dialog = None
    open_it()
    try:
        qtbot.waitUntil(lambda: w.error_dialog is not None, timeout=LIMIT_MS)
    except TimeoutError:
        OUTCOMES["hang"] += 1
        raise
    text = w.error_dialog.text()
    OUTCOMES["clean error" if "\n" not in text and "internal error" not in text.lower() else "traceback"] += 1
    w.error_dialog.accept()
    return text


def refused_on_open(qtbot, w, path, capfd, *words: str) -> None:
    """Opening ``path`` ends in one dialog naming it and ``words``, with nothing on stderr."""
    text = dialog_after(qtbot, w, lambda: w.open_file(str(path)))
    assert_user_terms(text, str(path), *words)
    assert_quiet(capfd)


def assert_user_terms(text: str, *names: str) -> None:
    """One line, in the user's terms, naming each of ``names``."""
    assert "\n" not in text and "internal error" not in text.lower() and "Traceback" not in text, text
    for name in names:
        assert name in text, text


def assert_quiet(capfd) -> None:
    """Nothing of a traceback on stderr."""
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Error:" not in err, err


def node(folder, name: str, major: int, minor: int):
    """A character device ``folder/name`` (major, minor) made with mknod: never the machine's own."""
    path = folder / name
    try:
        os.mknod(path, 0o444 | stat.S_IFCHR, os.makedev(major, minor))
    except PermissionError:
        pytest.skip("mknod needs root")
    return path


@pytest.mark.parametrize("device", [(1, 5), (1, 9)], ids=["zero", "urandom"])
def test_a_session_that_is_a_device_behind_a_symlink_is_refused(qtbot, main_window, tmp_path, capfd, device):
    link = tmp_path / "old.vgyro"
    link.symlink_to(node(tmp_path, "dev", *device))
    refused_on_open(qtbot, main_window, link, capfd, "character device")


@pytest.mark.parametrize("name", ["pipe.vgyro", "x.bag", "x.csv"])
def test_a_session_bag_or_recording_that_is_a_fifo_is_refused_at_once(
    qtbot, main_window, tmp_path, capfd, name
):
    fifo = tmp_path / name
    os.mkfifo(fifo)
    refused_on_open(qtbot, main_window, fifo, capfd, "FIFO")


@pytest.mark.parametrize("kind", ["fifo", "deep"])
def test_a_ros2_bag_whose_metadata_is_hostile_is_refused_naming_it(qtbot, main_window, tmp_path, capfd, kind):
    folder = tmp_path / "bag"
    folder.mkdir()
    metadata = folder / "metadata.yaml"
    if kind == "fifo":
        os.mkfifo(metadata)
    else:
        metadata.write_text("a: " + "[" * 50_000 + "]" * 50_000 + "\n")
    refused_on_open(
        qtbot, main_window, folder, capfd, "metadata.yaml", "FIFO" if kind == "fifo" else "nested"
    )


@pytest.mark.parametrize("brackets", ["[" * 100_000, '{"a":' * 100_000])
def test_a_deeply_nested_session_is_refused(qtbot, main_window, tmp_path, capfd, brackets):
    path = tmp_path / "deep.vgyro"
    path.write_text(brackets)
    refused_on_open(qtbot, main_window, path, capfd, "nested")


def test_a_huge_session_is_refused_before_it_is_read(qtbot, main_window, tmp_path, capfd):
    path = tmp_path / "huge.vgyro"
    with open(path, "wb") as sparse:
        sparse.truncate(3 * 1024**3)  # 3 GB of holes: no disk used
    refused_on_open(qtbot, main_window, path, capfd, "MB")


def _keys(document, where=()):
    """Every key path of ``document`` (tables and lists walked)."""
    items = document.items() if isinstance(document, dict) else enumerate(document)
    for key, value in items:
        yield (*where, key)
        if isinstance(value, (dict, list)) and value:
            yield from _keys(value, (*where, key))


def _replaced(document, path, value):
    changed = copy.deepcopy(document)
    target = changed
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    return changed


def test_wrong_types_at_every_key_of_a_session_end_restored_or_in_a_dialog(
    qtbot, main_window, tmp_path, capfd
):
    w = main_window
    valid = valid_session(tmp_path)
    restored = []
    w.sessions.restored.connect(restored.append)
    cases = 0
    for path in _keys(valid):
        for value in WRONG_VALUES:
            file = tmp_path / "case.vgyro"
            file.write_text(json.dumps(_replaced(valid, path, value)))
            restored.clear()
            w.error_dialog = None
            w.open_file(str(file), remember=False)
            try:
                qtbot.waitUntil(lambda: bool(restored) or w.error_dialog is not None, timeout=LIMIT_MS)
            except TimeoutError:
                OUTCOMES["hang"] += 1
                status = w.statusBar().currentMessage()
                pytest.fail(f"{'.'.join(map(str, path))} = {value!r}: no dialog, no session ({status})")
            OUTCOMES["ok" if restored else "clean error"] += 1
            if w.error_dialog is not None:
                assert_user_terms(w.error_dialog.text(), str(file))
                w.error_dialog.accept()
            cases += 1
    assert cases > 60
    assert_quiet(capfd)


def test_a_one_column_file_is_refused_naming_the_file(qtbot, main_window, tmp_path, capfd):
    path = tmp_path / "one.csv"
    path.write_text("t\n" + "\n".join(f"{i / 100:.2f}" for i in range(200)) + "\n")
    refused_on_open(qtbot, main_window, path, capfd)


def test_a_clock_that_jumps_to_the_epoch_is_refused_naming_the_line(qtbot, main_window, tmp_path, capfd):
    t = np.arange(400) / 100.0
    t[200:] += 1.7e9
    path = write_recording(tmp_path / "epoch.csv", t, np.random.default_rng(3).standard_normal((400, 2)))
    refused_on_open(qtbot, main_window, path, capfd, "line")


def _fusion_dialog(qtbot, w, path) -> str:
    """Open ``path``, wait for its noise terms, run the fusion: the dialog it ends in."""
    w.open_file(str(path))
    qtbot.waitUntil(
        lambda: w.error_dialog is not None or w.fusion_tab.params.has_terms(), timeout=RUN_TIMEOUT_MS
    )
    if w.error_dialog is not None:
        text = w.error_dialog.text()
        w.error_dialog.accept()
        return text
    return dialog_after(qtbot, w, w.run_fusion)


def test_one_sensor_recorded_twice_is_a_dialog_not_a_kalman_error(qtbot, main_window, tmp_path, capfd):
    rng = np.random.default_rng(5)
    one = np.cumsum(rng.standard_normal(4000)) * 1e-3 + rng.standard_normal(4000) * 0.05
    gyros = np.column_stack([one, one, rng.standard_normal(4000) * 0.05])
    path = write_recording(tmp_path / "twice.csv", np.arange(4000) / 100.0, gyros)
    text = _fusion_dialog(qtbot, main_window, path)
    assert_user_terms(text)
    assert "gain" not in text.lower() or "twice" in text.lower()
    assert_quiet(capfd)


def test_constant_channels_are_a_dialog_not_a_numerical_error(qtbot, main_window, tmp_path, capfd):
    gyros = np.column_stack([np.full(4000, 0.25), np.full(4000, -0.5)])
    path = write_recording(tmp_path / "flat.csv", np.arange(4000) / 100.0, gyros)
    text = _fusion_dialog(qtbot, main_window, path)
    assert_user_terms(text)
    assert_quiet(capfd)


@pytest.mark.parametrize(
    "rho", [[[1.0, 1.0], [1.0, 1.0]], [[1.0, -1.0], [1.0, 1.0]]], ids=["singular", "asymmetric"]
)
def test_a_session_whose_correlation_the_filter_cannot_use_ends_in_a_dialog(
    qtbot, main_window, tmp_path, capfd, rho
):
    w = main_window
    session = valid_session(tmp_path)
    session["fusion"]["correlation"] = rho
    session["fusion"]["terms"] = [
        {"name": name, "N_deg_rh": 0.3, "K_deg_h15": 0.5, "Q_deg": None, "sources": {}}
        for name in ("gyro1", "gyro2")
    ]
    path = tmp_path / "rho.vgyro"
    path.write_text(json.dumps(session))
    w.error_dialog = None
    with qtbot.waitSignal(w.sessions.restored, timeout=LIMIT_MS):
        w.open_file(str(path))
    qtbot.waitUntil(lambda: w.fusion_tab.params.has_terms(), timeout=LIMIT_MS)
    text = dialog_after(qtbot, w, w.run_fusion)
    assert_user_terms(text, "rec.csv")
    assert_quiet(capfd)


def _hostile_descriptions(folder) -> list:
    """Description files as a hostile user gives them: (path, words its refusal names)."""
    fifo = folder / "pipe.toml"
    os.mkfifo(fifo)
    zero = folder / "zero.toml"
    zero.symlink_to(node(folder, "zero-node", 1, 5))
    deep = folder / "deep.toml"
    deep.write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
    huge = folder / "huge.json"
    with open(huge, "wb") as sparse:
        sparse.truncate(3 * 1024**3)
    typed = folder / "typed.toml"
    typed.write_text('imus = "everything"\nfields = 7\n')
    return [(fifo, "FIFO"), (zero, "character device"), (deep, "nested"), (huge, "MB"), (typed, "")]


def test_hostile_descriptions_loaded_in_each_tab_end_in_a_dialog(qtbot, main_window, tmp_path, capfd):
    """The Fusion tab's and the Allan tab's array description, the Acquisition tab's frame
    description: every hostile file is one dialog naming it, at once."""
    w = main_window
    loaders = {
        "fusion board": w.fusion_tab.set_board_file,
        "allan board": w.allan_tab.array_panel.load_description,
        "frame description": w.acquisition_tab.source_panel.load_description,
    }
    for path, words in _hostile_descriptions(tmp_path):
        for name, load in loaders.items():
            text = dialog_after(qtbot, w, lambda load=load, path=path: load(str(path)))
            assert_user_terms(f"{name}: {text}", str(path), *([words] if words else []))
    assert w.fusion_tab.state.board is None
    assert_quiet(capfd)
