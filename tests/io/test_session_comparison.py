"""The comparison set in a session file: kept with each member's settings, found after a move, a
missing member said in one line while the session opens, broken members refused by key."""

from __future__ import annotations

import json
import shutil

import pytest

from tests.io.test_session_file import make_recording, make_state
from vgyro_gui.errors import DataError
from vgyro_gui.io.session import load_session, save_session

SETTINGS = {
    "taus": "octave",
    "detrend_order": None,
    "rate_hz": 100.0,
    "units": "deg/h",
    "sample_range": None,
    "despike": True,
    "deviation": "adev",
    "segment": "static",
}


@pytest.fixture
def project(tmp_path):
    """A session in tmp/project naming rec.csv and comparing b.csv and c.csv (in data/)."""
    data = tmp_path / "project" / "data"
    data.mkdir(parents=True)
    state = make_state(make_recording(data / "rec.csv"))
    state["comparison"] = [
        {"path": str(make_recording(data / name)), "units": "deg/s", "data_type": "rate", "allan": SETTINGS}
        for name in ("b.csv", "c.csv")
    ]
    return save_session(tmp_path / "project" / "run.vgyro", state), state


def test_the_set_round_trips_and_follows_a_moved_folder(project, tmp_path):
    path, state = project
    loaded = load_session(path)
    assert [m["allan"] for m in loaded["comparison"]] == [SETTINGS, SETTINGS]
    assert [m["relative_path"] for m in loaded["comparison"]] == ["data/b.csv", "data/c.csv"]
    moved = tmp_path / "elsewhere"
    shutil.move(tmp_path / "project", moved)
    again = load_session(moved / "run.vgyro")
    assert [m["resolved_path"] for m in again["comparison"]] == [
        str((moved / "data" / n).resolve()) for n in ("b.csv", "c.csv")
    ]


def test_an_older_session_has_no_set(tmp_path):
    recording = make_recording(tmp_path / "rec.csv")
    path = save_session(tmp_path / "old.vgyro", make_state(recording))
    document = json.loads(path.read_text())
    assert "comparison" not in document
    document["vgyro_session"] = 1
    path.write_text(json.dumps(document))
    assert load_session(path)["comparison"] == []


def test_a_missing_member_is_named_and_the_session_opens(project):
    path, _ = project
    (path.parent / "data" / "b.csv").unlink()
    loaded = load_session(path)
    gone, there = loaded["comparison"]
    assert gone["resolved_path"] is None and "b.csv" in gone["problem"] and "missing" in gone["problem"]
    assert there["resolved_path"].endswith("c.csv") and "problem" not in there


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda m: m["allan"].update(rate_hz="fast"),
            r"key 'comparison\[1\]\.allan\.rate_hz' should be a number",
        ),
        (lambda m: m["allan"].pop("taus"), r"key 'comparison\[1\]\.allan\.taus' is missing"),
        (lambda m: m.update(units="furlongs"), r"key 'comparison\[1\]\.units' should be one of"),
        (
            lambda m: m["allan"].update(sample_range={"t_start_s": 2.0, "t_stop_s": 1.0}),
            r"key 'comparison\[1\]\.allan\.sample_range' should start before it stops",
        ),
    ],
)
def test_a_broken_member_is_refused_by_its_key(project, change, message):
    path, _ = project
    document = json.loads(path.read_text())
    change(document["comparison"][1])
    path.write_text(json.dumps(document))
    with pytest.raises(DataError, match=rf"run\.vgyro: {message}"):
        load_session(path)


def test_a_session_is_never_written_over_a_member(project):
    path, state = project
    with pytest.raises(DataError, match="b.csv"):
        save_session(state["comparison"][0]["path"], state)
