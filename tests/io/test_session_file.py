"""Session files: round trip, the recording found after a move, and one-line errors for broken files."""

from __future__ import annotations

import copy
import json
import re
import shutil

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io.session import SESSION_VERSION, load_session, save_session
from vgyro_gui.io.writer import write_recording


def make_recording(path):
    t = np.arange(200) / 100.0
    return write_recording(path, t, np.zeros((200, 2)), rate_hz=100.0)


def make_state(recording) -> dict:
    """A state as the GUI collects it (the keys load_session checks, plus a results record)."""
    region = {"tau_min": 0.05, "tau_max": 2.0, "enabled": True}
    return {
        "recording": {"path": str(recording)},
        "allan": {
            "taus": "log:10",
            "detrend_order": None,
            "rate_hz": 100.0,
            "units": "deg/h",
            "sample_range": {"t_start_s": 0.5, "t_stop_s": 1.5},
            "mode": "range",
            "active_gyro": "gyro1",
            "regions": {"gyro1": {"angle_random_walk": region}, "gyro2": {}},
            "despike": False,
            "deviation": "adev",
        },
        "fusion": {
            "terms": [
                {
                    "name": "gyro1",
                    "N_deg_rh": 0.3,
                    "K_deg_h15": 0.0,
                    "Q_deg": None,
                    "sources": {"N": "edited"},
                },
            ],
            "correlation": [[1.0, 0.25], [0.25, 1.0]],
            "omega_std": None,
            "arma_selection": "fixed",
            "arma_p": 2,
            "arma_q": 1,
            "arma_method": "ls",
            "samples": 6000,
            "warmup_percent": 20,
            "detrend_order": 3,
            "quantization_in_r": True,
            "dynamic": False,
            "bandwidth_hz": None,
        },
        "results": {"coefficients": {"gyro1": {"angle_random_walk": {"value": 0.3, "text": "0.30 ± 0.01"}}}},
    }


@pytest.fixture
def saved(tmp_path):
    """(session path, state) saved in tmp/project with its recording in tmp/project/data."""
    (tmp_path / "project" / "data").mkdir(parents=True)
    recording = make_recording(tmp_path / "project" / "data" / "rec.csv")
    state = make_state(recording)
    path = save_session(tmp_path / "project" / "run.vgyro", state)
    return path, state


def test_round_trip_keeps_every_value(saved):
    path, state = saved
    loaded = load_session(path)
    assert loaded["vgyro_session"] == SESSION_VERSION
    for key in ("allan", "fusion", "results"):
        assert loaded[key] == state[key]
    assert loaded["recording"]["relative_path"] == "data/rec.csv"
    assert loaded["recording"]["resolved_path"] == str((path.parent / "data" / "rec.csv").resolve())
    assert sorted(p.name for p in path.parent.iterdir()) == ["data", "run.vgyro"]  # no temporary file


def test_the_file_is_plain_json_with_nan_as_null_and_numpy_as_numbers(tmp_path):
    recording = make_recording(tmp_path / "rec.csv")
    state = make_state(recording)
    state["results"]["fusion"] = {"ratio": np.float64(1.5), "std": np.array([np.nan, 2.0])}
    state["allan"]["rate_hz"] = np.float64(100.0)
    path = save_session(tmp_path / "s.vgyro", state)
    document = json.loads(path.read_text())
    assert document["results"]["fusion"] == {"ratio": 1.5, "std": [None, 2.0]}
    assert document["allan"]["rate_hz"] == 100.0


def test_a_folder_moved_as_a_whole_still_opens(saved, tmp_path):
    path, _ = saved
    moved = shutil.move(str(path.parent), str(tmp_path / "elsewhere"))
    loaded = load_session(f"{moved}/run.vgyro")
    assert loaded["recording"]["resolved_path"] == str(
        (tmp_path / "elsewhere" / "data" / "rec.csv").resolve()
    )


def test_a_session_moved_alone_uses_the_absolute_path(saved, tmp_path):
    path, _ = saved
    (tmp_path / "other").mkdir()
    alone = shutil.move(str(path), str(tmp_path / "other" / "run.vgyro"))
    loaded = load_session(alone)
    assert loaded["recording"]["resolved_path"] == str((tmp_path / "project" / "data" / "rec.csv").resolve())


def test_a_missing_recording_names_both_paths_tried(saved, tmp_path):
    path, _ = saved
    (tmp_path / "project" / "data" / "rec.csv").unlink()
    with pytest.raises(DataError) as info:
        load_session(path)
    message = str(info.value)
    assert message.startswith(str(path)) and "recording it names is missing" in message
    assert message.count("rec.csv") == 1  # relative and absolute resolve to the same file: named once
    shutil.move(str(path), str(tmp_path / "run.vgyro"))
    with pytest.raises(DataError, match=r"tried .*/data/rec\.csv and .*/project/data/rec\.csv"):
        load_session(tmp_path / "run.vgyro")


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (lambda d: d["allan"].pop("mode"), "key 'allan.mode' is missing"),
        (lambda d: d.pop("fusion"), "key 'fusion' is missing"),
        (
            lambda d: d["allan"].update(rate_hz="fast"),
            "key 'allan.rate_hz' should be a number > 0, not the string",
        ),
        (lambda d: d["fusion"].update(arma_p=True), "key 'fusion.arma_p' should be an integer, not true"),
        (
            lambda d: d["allan"]["regions"]["gyro1"]["angle_random_walk"].update(tau_min=-1),
            "key 'allan.regions.gyro1.angle_random_walk.tau_min' should be a number > 0, not -1",
        ),
        (
            lambda d: d["fusion"]["terms"][0].update(Q_deg="x"),
            r"key 'fusion.terms\[0\].Q_deg' should be a number or null",
        ),
        (lambda d: d["fusion"].update(correlation=[[1, "a"]]), r"'fusion.correlation\[0\]\[1\]'"),
        (lambda d: d.update(results=[]), "key 'results' should be an object, not a list"),
    ],
)
def test_a_bad_key_is_named(saved, change, expected):
    path, _ = saved
    document = json.loads(path.read_text())
    change(document)
    path.write_text(json.dumps(document))
    with pytest.raises(DataError, match=expected) as info:
        load_session(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_not_json_gives_the_line_and_column(tmp_path):
    path = tmp_path / "broken.vgyro"
    path.write_text('{"vgyro_session": 1,\n  "allan": {,}\n}\n')
    with pytest.raises(DataError, match=r"broken\.vgyro line 2 column 13: not JSON"):
        load_session(path)


@pytest.mark.parametrize("content", ["[1, 2]", '{"allan": {}}', "\x89PNG"])
def test_other_files_are_not_sessions(tmp_path, content):
    path = tmp_path / "other.vgyro"
    path.write_text(content, encoding="latin-1")
    with pytest.raises(DataError, match=r"other\.vgyro.*not"):
        load_session(path)


def test_a_version_1_session_without_the_later_keys_opens(saved):
    """Version 1 as the first GUI wrote it: no despike, deviation or bandwidth_hz."""
    path, _ = saved
    document = json.loads(path.read_text())
    document["vgyro_session"] = 1
    for section, key in (("allan", "despike"), ("allan", "deviation"), ("fusion", "bandwidth_hz")):
        del document[section][key]
    path.write_text(json.dumps(document))
    loaded = load_session(path)
    assert loaded["vgyro_session"] == 1 and "bandwidth_hz" not in loaded["fusion"]


def test_a_version_2_session_needs_every_key(saved):
    path, _ = saved
    document = json.loads(path.read_text())
    del document["fusion"]["bandwidth_hz"]
    path.write_text(json.dumps(document))
    with pytest.raises(DataError, match="key 'fusion.bandwidth_hz' is missing"):
        load_session(path)


def test_an_unknown_version_is_refused(saved):
    path, _ = saved
    document = json.loads(path.read_text())
    document["vgyro_session"] = 3
    path.write_text(json.dumps(document))
    with pytest.raises(DataError, match="session version 3 is not readable .* reads versions 1, 2"):
        load_session(path)


def test_a_missing_session_file(tmp_path):
    with pytest.raises(DataError, match=r"nowhere\.vgyro: no such file"):
        load_session(tmp_path / "nowhere.vgyro")


def test_save_refuses_an_incomplete_state_and_an_unwritable_folder(tmp_path):
    recording = make_recording(tmp_path / "rec.csv")
    state = make_state(recording)
    broken = copy.deepcopy(state)
    del broken["fusion"]["dynamic"]
    with pytest.raises(DataError, match="cannot save the session: key 'fusion.dynamic' is missing"):
        save_session(tmp_path / "s.vgyro", broken)
    assert not (tmp_path / "s.vgyro").exists()
    with pytest.raises(DataError, match="cannot write"):
        save_session(tmp_path / "no" / "such" / "s.vgyro", state)


def test_a_session_is_never_saved_over_its_recording(tmp_path):
    recording = make_recording(tmp_path / "rec.csv")
    before = recording.read_bytes()
    with pytest.raises(DataError, match="is this command's input; choose another session file"):
        save_session(recording, make_state(recording))
    assert recording.read_bytes() == before


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["fusion"].update(samples=2**31), "key 'fusion.samples' should be from 0 up to"),
        (lambda d: d["fusion"].update(samples=10**30), "key 'fusion.samples' should be from 0 up to"),
        (lambda d: d["fusion"].update(arma_p=2**40), "key 'fusion.arma_p' should be from 0 up to 10"),
        (
            lambda d: d["allan"]["regions"]["gyro1"]["angle_random_walk"].update(tau_max=1e300),
            "tau_max' should be above 0 up to 1e+10",
        ),
        (lambda d: d["fusion"].update(correlation=[[1.0, 0.2], [0.2]]), "should be 2 x 2 (one row per gyro)"),
        (lambda d: d["fusion"]["terms"][0].update(K_deg_h15=1e300), "should be from 0 up to 1e+12"),
        (lambda d: d["fusion"].update(bandwidth_hz=0), "key 'fusion.bandwidth_hz' should be a number > 0"),
        (lambda d: d["fusion"].update(bandwidth_hz=1e9), "key 'fusion.bandwidth_hz' should be above 0 up to"),
        (lambda d: d["allan"].update(deviation=3), "key 'allan.deviation' should be one of adev, mdev"),
        (lambda d: d["recording"].update(topics="/imu"), "key 'recording.topics' should be a list"),
    ],
)
def test_absurd_numbers_are_named(saved, edit, message):
    path, _ = saved
    document = json.loads(path.read_text())
    edit(document)
    path.write_text(json.dumps(document))
    with pytest.raises(DataError, match=re.escape(message)):
        load_session(path)


def test_a_session_nested_100000_levels_deep_is_one_error(tmp_path):
    path = tmp_path / "deep.vgyro"
    path.write_text('{"vgyro_session": 1, "x": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with pytest.raises(
        DataError, match="deep.vgyro: nested more than 64 levels deep, not a vgyro session file"
    ):
        load_session(path)


def test_the_allan_tabs_sensor_kind_is_kept_and_checked(tmp_path):
    recording = make_recording(tmp_path / "rec.csv")
    state = make_state(recording)
    state["allan"].update(kind="accelerometer", units="mg")
    path = save_session(tmp_path / "imu.vgyro", state)
    assert load_session(path)["allan"]["kind"] == "accelerometer"
    document = json.loads(path.read_text())
    document["allan"]["kind"] = 3
    path.write_text(json.dumps(document))
    with pytest.raises(DataError, match="key 'allan.kind' should be a string"):
        load_session(path)
