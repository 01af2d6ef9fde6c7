"""The workspace's comparison set: members in, out, refused twice or past the palette; its session
form; a member keeps its own settings."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError
from vgyro_gui.workspace.allan_state import AllanSettings
from vgyro_gui.workspace.comparison import MAX_MEMBERS, Comparison, settings_for
from vgyro_gui.workspace.model import Workspace
from vgyro_gui.workspace.session import restore


def _recording(rate_hz: float = 50.0) -> Recording:
    t = np.arange(100) / rate_hz
    return Recording(None, t, np.zeros((100, 2)), ("g1", "g2"), rate_hz)


def test_members_join_and_leave_with_events(tmp_path):
    c = Comparison()
    seen = []
    c.changed.connect(lambda members: seen.append([m.label for m in members]))
    template = AllanSettings(taus="decade", rate_hz=100.0, sample_range=(1.0, 2.0), despike=True)
    settings = settings_for(_recording(), template)
    assert settings == AllanSettings(taus="decade", rate_hz=50.0, sample_range=None, despike=True)
    c.add(str(tmp_path / "a.csv"), _recording(), settings)
    c.add(str(tmp_path / "b.csv"), _recording(), settings)
    with pytest.raises(DataError, match="a.csv: already in the comparison"):
        c.add(str(tmp_path / "sub" / ".." / "a.csv"), _recording(), settings)
    c.remove(str(tmp_path / "a.csv"))
    assert seen == [["a.csv"], ["a.csv", "b.csv"], ["b.csv"]]
    member = c.members[0]
    analysed = []
    c.analysed.connect(analysed.append)
    c.set_analysis(member, "analysis")
    c.remove(member.path)
    c.set_analysis(member, "late")  # removed meanwhile: dropped
    assert analysed == [member] and member.analysis == "analysis"


def test_the_set_is_bounded_by_the_palette(tmp_path):
    c = Comparison()
    for k in range(MAX_MEMBERS):
        c.add(str(tmp_path / f"{k}.csv"), _recording(), AllanSettings())
    with pytest.raises(DataError, match=f"holds {MAX_MEMBERS} recordings"):
        c.add(str(tmp_path / "one_more.csv"), _recording(), AllanSettings())


def test_session_form_and_restore_empty_the_set_for_the_sessions(tmp_path):
    ws = Workspace()
    settings = AllanSettings(rate_hz=50.0, segment="static")
    ws.comparison.add(str(tmp_path / "a.csv"), _recording(), settings)
    (form,) = ws.comparison.to_session()
    assert form["path"] == str((tmp_path / "a.csv").resolve())
    assert AllanSettings.from_session(form["allan"]) == settings
    assert (form["units"], form["data_type"]) == ("deg/s", "rate")
    restore(ws, {"allan": {}, "fusion": ws.fusion.to_session(), "comparison": [form]})
    assert ws.comparison.members == [] and ws.comparison.restored == [form]
