"""The progress line of ``vgyro analyze`` and ``vgyro fuse``: on a terminal's stderr, silent elsewhere."""

from __future__ import annotations

import io

import numpy as np

from vgyro_gui.cli import main
from vgyro_gui.commands.progress_line import ProgressLine
from vgyro_gui.io.writer import write_recording


class Terminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_a_terminal_sees_each_percent_once_and_a_cleared_line():
    out = Terminal()
    line = ProgressLine(out)
    step = line.stage("analysing")
    for fraction in (0.0, 0.001, 0.5, 0.5, 1.0):
        step(fraction)
    line.close()
    text = out.getvalue()
    assert text.count("analysing   0 %") == 1  # 0.0 and 0.001 are the same whole percent
    assert "analysing  50 %" in text and text.count("50 %") == 1
    assert "analysing 100 %" in text
    assert text.endswith("\r") and text.rsplit("\r", 2)[-2].strip() == ""  # cleared before what follows


def test_a_pipe_gets_nothing_and_the_work_no_callback():
    out = io.StringIO()
    line = ProgressLine(out)
    assert line.stage("reading") is None
    line.close()
    assert out.getvalue() == ""


def test_analyze_shows_its_stages_on_a_terminal(tmp_path, monkeypatch, capsys):
    rng = np.random.default_rng(4)
    path = tmp_path / "rec.csv"
    write_recording(path, np.arange(3000) / 100.0, rng.standard_normal((3000, 2)) * 0.01, rate_hz=100.0)
    err = Terminal()
    monkeypatch.setattr("sys.stderr", err)
    assert main(["analyze", str(path), "--json"]) == 0
    text = err.getvalue()
    assert "vgyro: reading" in text and "vgyro: analysing 100 %" in text
    assert capsys.readouterr().out.startswith("{")  # stdout holds the document only
