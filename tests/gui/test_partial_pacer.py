"""The Fusion tab's pacing of partial previews (gui/fusion/partial_pacer.py)."""

from __future__ import annotations

import time

from vgyro_gui.gui.fusion.partial_pacer import PREVIEW_SHARE, PartialPacer


def test_slow_draws_take_a_bounded_share_and_the_newest_partial_is_drawn(qtbot):
    drawn, busy = [], []

    def draw(partial):
        start = time.perf_counter()
        time.sleep(0.02)  # a 20 ms preview
        drawn.append(partial)
        busy.append(time.perf_counter() - start)

    pacer = PartialPacer(draw, lambda: True)
    start = time.perf_counter()
    for k in range(40):  # a partial every 5 ms, for 0.2 s
        pacer.offer(k)
        qtbot.wait(5)
    qtbot.waitUntil(lambda: drawn[-1] == 39, timeout=2000)
    elapsed = time.perf_counter() - start
    assert drawn == sorted(drawn) and drawn[0] == 0 and len(drawn) < 40
    assert sum(busy) <= PREVIEW_SHARE * elapsed + 0.03  # the share, and the last draw's own time


def test_a_kept_partial_is_dropped_when_no_longer_wanted(qtbot):
    drawn, wanted = [], [True]
    pacer = PartialPacer(lambda p: (drawn.append(p), time.sleep(0.02)), lambda: wanted[0])
    pacer.offer("first")
    pacer.offer("kept")  # resting: kept
    wanted[0] = False
    qtbot.wait(300)
    assert drawn == ["first"]
    wanted[0] = True
    pacer.offer("next")  # not resting: drawn at once
    pacer.offer("later")  # resting: kept, then dropped (a new run)
    pacer.drop()
    qtbot.wait(300)
    assert drawn == ["first", "next"]
