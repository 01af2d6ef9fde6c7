"""The live analyses get at most half of the time: after an analysis of d seconds, the next recording
comes d after its result; none while one is out, unless nobody analysed it for a minute."""

from __future__ import annotations

import time

import numpy as np

from vgyro_gui.acquisition.ring_buffer import RingBuffer
from vgyro_gui.gui.acquisition.analysis_pacer import OUT_LIMIT_S, AnalysisPacer


def test_a_recording_every_interval_while_the_analyses_are_quick():
    pacer = AnalysisPacer(5.0)
    pacer.reset(100.0)
    assert not pacer.due(104.9)
    assert pacer.due(105.0)
    pacer.handed(105.0)
    pacer.analysed(106.0)  # 1 s: the next one after 1 s more, but the interval is longer
    assert not pacer.due(109.9)
    assert pacer.due(110.0)


def test_a_slow_analysis_holds_the_next_recording_back_as_long_as_it_took():
    pacer = AnalysisPacer(5.0)
    pacer.reset(0.0)
    pacer.handed(5.0)
    assert not pacer.due(20.0)  # out: the analysis still runs
    pacer.analysed(30.0)  # took 25 s
    assert not pacer.due(54.9)
    assert pacer.due(55.0)  # 25 s of analysis, then 25 s without: half of the time


def test_a_recording_nobody_analyses_holds_the_next_back_a_minute_at_most():
    pacer = AnalysisPacer(5.0)
    pacer.reset(0.0)
    pacer.handed(5.0)
    assert not pacer.due(5.0 + OUT_LIMIT_S - 0.1)
    assert pacer.due(5.0 + OUT_LIMIT_S)


def test_a_result_not_of_a_handed_recording_changes_nothing():
    pacer = AnalysisPacer(5.0)
    pacer.reset(0.0)
    pacer.analysed(3.0)  # a file's analysis
    assert pacer.due(5.0)


def test_the_tab_hands_no_recording_while_one_is_analysed_then_waits_as_long_as_it_took(qtbot):
    from vgyro_gui.gui.acquisition.tab import AcquisitionTab
    from vgyro_gui.gui.app import make_application

    make_application()
    tab = AcquisitionTab()
    qtbot.addWidget(tab)
    tab.show()
    qtbot.waitExposed(tab)
    handed: list[float] = []
    tab.live.recording_changed.connect(lambda recording: handed.append(time.monotonic()))
    try:
        tab._pacer.interval_s = 0.2  # the tab's 5 s, shortened for the test
        ring = RingBuffer(10_000, 3)  # frames already held: a recording from the first tick on
        index = np.arange(200)
        ring.write(index / 100.0, index / 100.0, index, np.zeros((200, 3)))
        assert tab.connect_simulated(ring=ring)
        qtbot.waitUntil(lambda: len(handed) == 1, timeout=10_000)
        qtbot.wait(800)  # an analysis running: no other recording meanwhile
        assert len(handed) == 1
        tab.workspace.analysis_changed.emit(None)  # its result, 0.8 s after the hand-over
        done = time.monotonic()
        qtbot.waitUntil(lambda: len(handed) == 2, timeout=10_000)
        assert handed[1] - done >= 0.75  # as long as the analysis took (half of the time for it)
    finally:
        tab.shutdown()
