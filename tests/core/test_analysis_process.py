"""The analysis in a process of its own: the caller's numbers, its failures as the caller's, a Cancel
ending the child (the next analysis starts another), the child at low priority."""

from __future__ import annotations

import os
import time

import numpy as np
import psutil
import pytest

from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.core.analysis_process import IDLE_POLICY, NICENESS, AnalysisProcess
from vgyro_gui.core.progress import Cancelled
from vgyro_gui.core.recording import Recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.errors import DataError

RATE_HZ = 100.0


@pytest.fixture(scope="module")
def recording() -> Recording:
    gyros = simulate_array(PAPER_PRESET, 6000, RATE_HZ, seed=31)
    return Recording(None, np.arange(6000) / RATE_HZ, gyros, ("g1", "g2", "g3"), RATE_HZ)


@pytest.fixture
def child():
    process = AnalysisProcess()
    yield process
    process.shutdown()


def test_the_child_gives_the_caller_s_numbers_at_low_priority_and_reports_progress(child, recording):
    seen: list[float] = []
    there = child.analyse(recording, AnalysisSettings(), seen.append, 1)
    here = analyze_recording(recording, AnalysisSettings())
    for a, b in zip(there.gyros, here.gyros):
        np.testing.assert_array_equal(a.allan.adev, b.allan.adev)
        assert a.joint.terms.to_dict() == b.joint.terms.to_dict()
    assert there.notes == here.notes
    assert seen and max(seen) <= 1.0
    assert child.pid is not None and child.pid != os.getpid()
    assert psutil.Process(child.pid).nice() >= min(19, psutil.Process().nice() + NICENESS)
    assert os.sched_getscheduler(child.pid) == IDLE_POLICY
    first = child.pid
    child.analyse(recording, AnalysisSettings(), None, 1)
    assert child.pid == first  # kept for the next analysis


def test_a_data_error_in_the_child_is_the_caller_s_data_error_and_the_child_goes_on(child, recording):
    short = Recording(None, recording.t[:20], recording.gyros[:20], recording.names, RATE_HZ)
    with pytest.raises(DataError, match="at least"):
        child.analyse(short, AnalysisSettings())
    first = child.pid
    assert child.analyse(recording, AnalysisSettings()).samples == 6000
    assert child.pid == first


def test_a_cancel_ends_the_child_and_the_next_analysis_starts_another(child, recording):
    child.analyse(recording, AnalysisSettings())  # started
    first = child.pid

    def cancel(_fraction: float) -> None:
        raise Cancelled

    with pytest.raises(Cancelled):
        child.analyse(recording, AnalysisSettings(), cancel)
    assert child.pid is None and not psutil.pid_exists(first)
    assert child.analyse(recording, AnalysisSettings()).samples == 6000
    assert child.pid not in (None, first)


def test_a_child_that_dies_mid_analysis_is_a_one_line_error_and_the_next_one_works(child, recording):
    child.analyse(recording, AnalysisSettings())
    longer = simulate_array(PAPER_PRESET, 200_000, RATE_HZ, seed=32)  # seconds of work: still running
    long_recording = Recording(None, np.arange(200_000) / RATE_HZ, longer, recording.names, RATE_HZ)

    def killed(_fraction: float) -> None:  # at the first report, before the child can finish
        if child.pid is not None:
            process = psutil.Process(child.pid)
            process.kill()
            while process.status() != psutil.STATUS_ZOMBIE:  # dead, not reaped (its exit code kept)
                time.sleep(0.01)

    with pytest.raises(RuntimeError, match="analysis process ended mid-analysis .killed by signal 9"):
        child.analyse(long_recording, AnalysisSettings(), killed)
    assert child.analyse(recording, AnalysisSettings()).samples == 6000
