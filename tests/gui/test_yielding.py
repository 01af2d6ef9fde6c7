"""gui.yielding: background work in a thread of its own at a lower priority, the live analyses on it."""

from __future__ import annotations

import os
import sys
import threading
from pathlib import Path

import pytest

from vgyro_gui.gui import analysis_service
from vgyro_gui.gui.yielding import BACKGROUND_NICE, run_yielding
from vgyro_gui.io.loader import load_recording
from vgyro_gui.workspace.selection import AnalysisRequest

LINUX = sys.platform.startswith("linux")
SAMPLE = Path(__file__).parents[2] / "resources" / "sample_recording.csv"


def _nice() -> int:
    return os.getpriority(os.PRIO_PROCESS, threading.get_native_id())


def test_the_work_runs_in_another_thread_and_its_result_or_its_error_comes_back():
    caller = threading.get_ident()
    assert run_yielding(lambda: threading.get_ident()) != caller
    with pytest.raises(ZeroDivisionError):
        run_yielding(lambda: 1 / 0)


@pytest.mark.skipif(not LINUX, reason="thread priorities are Linux's")
def test_the_work_and_the_threads_it_starts_run_at_the_background_nice_and_the_caller_stays():
    before = _nice()

    def work() -> tuple[int, int]:
        seen = []
        child = threading.Thread(target=lambda: seen.append(_nice()))
        child.start()
        child.join()
        return _nice(), seen[0]

    own, child = run_yielding(work)
    assert own == child == max(before, BACKGROUND_NICE)
    assert _nice() == before


@pytest.mark.skipif(not LINUX, reason="thread priorities are Linux's")
def test_a_live_analysis_yields_and_a_file_s_does_not(monkeypatch):
    niceness = []
    real = analysis_service.analyze_recording

    def analyze(part, settings, progress):
        niceness.append(_nice())
        return real(part, settings, progress)

    monkeypatch.setattr(analysis_service, "analyze_recording", analyze)
    recording = load_recording(SAMPLE)
    before = _nice()
    for live in (True, False):
        analysis = analysis_service.analysis_job(recording, AnalysisRequest(), live)(None)
        assert len(analysis.gyros) == 3
    assert niceness == [max(before, BACKGROUND_NICE), before]
