"""TaskRunner: the latest request wins, cancellation stops a job, failures reach the caller."""

import threading
import time

from vgyro_gui.errors import DataError
from vgyro_gui.gui.workers import PROGRESS_REPORTS_PER_S, TaskRunner


def counting_job(steps: int, gate: threading.Event | None = None):
    def job(progress):
        if gate is not None:
            gate.wait(10)
        for i in range(steps):
            progress(i / steps)
        return steps

    return job


def test_result_of_the_current_job_is_delivered(qtbot):
    runner = TaskRunner()
    with qtbot.waitSignal(runner.finished, timeout=5000) as blocker:
        runner.submit(counting_job(10))
    assert blocker.args == [10]
    assert not runner.running
    assert runner.wait(5)


def test_a_job_s_many_reports_reach_the_gui_thread_paced_with_its_first_and_its_last(qtbot):
    """A job reporting every few microseconds (an analysis of 24 gyros: ~600 reports in 3 s) sends
    the GUI thread at most PROGRESS_REPORTS_PER_S a second, its first and its 1.0 among them; its
    cancel is still seen at every report."""
    runner = TaskRunner()
    fractions = []
    runner.progress.connect(fractions.append)
    steps = 200_000

    def busy(progress):
        start = time.monotonic()
        for i in range(steps + 1):
            progress(i / steps)
        return time.monotonic() - start

    with qtbot.waitSignal(runner.finished, timeout=20000) as blocker:
        runner.submit(busy)
    qtbot.wait(50)  # the queued reports are all in before finished
    took = blocker.args[0]
    assert fractions[0] == 0.0 and fractions[-1] == 1.0 and fractions == sorted(fractions)
    assert len(fractions) <= took * PROGRESS_REPORTS_PER_S + 2, (len(fractions), took)
    assert len(fractions) >= 3 or took < 2 / PROGRESS_REPORTS_PER_S  # paced, not muted

    gate = threading.Event()
    reports = []

    def cancelled_between_sent_reports(progress):
        for i in range(steps):
            progress(0.5)  # the first is sent; the next ones, 50 ms apart, are not
            reports.append(i)
            if i == 10:
                gate.set()
                time.sleep(0.02)
        return "not cancelled"

    results = []
    runner.finished.connect(results.append)
    with qtbot.waitSignal(runner.cancelled, timeout=10000):
        runner.submit(cancelled_between_sent_reports)
        assert gate.wait(10)
        runner.cancel()
    assert results == [] and len(reports) < steps


def test_a_superseded_job_is_cancelled_and_its_result_dropped(qtbot):
    runner = TaskRunner()
    gate = threading.Event()
    results = []
    runner.finished.connect(results.append)
    runner.submit(counting_job(1000, gate))  # blocked until the gate opens, then cancelled
    with qtbot.waitSignal(runner.finished, timeout=5000):
        runner.submit(counting_job(3))
        gate.set()
    assert runner.wait(5)
    qtbot.wait(50)  # let any queued signal of the first job arrive (it must not be delivered)
    assert results == [3]


def test_cancel_stops_a_running_job(qtbot):
    runner = TaskRunner()
    started = threading.Event()

    def endless(progress):
        started.set()
        while True:
            progress(0.5)

    with qtbot.waitSignal(runner.cancelled, timeout=5000):
        runner.submit(endless)
        assert started.wait(5)
        runner.cancel()
    assert runner.wait(5)
    assert not runner.running


def test_a_job_cancelled_after_its_last_progress_report_is_still_cancelled(qtbot):
    runner = TaskRunner()
    results = []
    runner.finished.connect(results.append)
    started, gate = threading.Event(), threading.Event()

    def last_step_without_a_report(progress):  # e.g. the checks after a file's last byte
        progress(1.0)
        started.set()
        gate.wait(10)
        return "result"

    with qtbot.waitSignal(runner.cancelled, timeout=5000):
        runner.submit(last_step_without_a_report)
        assert started.wait(5)
        runner.cancel()
        gate.set()
    assert runner.wait(5)
    qtbot.wait(50)
    assert results == [] and not runner.running


def test_user_errors_arrive_as_failed_with_their_message(qtbot):
    runner = TaskRunner()

    def bad(progress):
        raise DataError("rec.csv, line 3: column gyro2: 'abc' is not a number")

    with qtbot.waitSignal(runner.failed, timeout=5000) as blocker:
        runner.submit(bad)
    assert blocker.args == ["rec.csv, line 3: column gyro2: 'abc' is not a number"]
    assert runner.wait(5)


def test_numeric_failures_are_not_shown_as_internal_errors(qtbot):
    import numpy as np

    def singular(progress):
        return np.linalg.inv(np.zeros((2, 2)))

    runner = TaskRunner()
    for job in (singular, lambda progress: 1 / 0):
        with qtbot.waitSignal(runner.failed, timeout=5000) as blocker:
            runner.submit(job)
        message = blocker.args[0]
        assert message.startswith("the computation failed on these numbers (") and "internal" not in message
