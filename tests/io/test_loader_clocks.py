"""Loaders read irregular clocks by their own spread (a gap is a step well beyond it), and a bag whose
header stamps step back is never spliced."""

from __future__ import annotations

import numpy as np
import pytest

from tests.bags import IMU, _typestore, imu_messages
from vgyro_gui.errors import DataError
from vgyro_gui.io.clock import measure_clock
from vgyro_gui.io.gaps import counter_slot, counter_slots, find_gaps
from vgyro_gui.io.rosbag import read_bag


def test_a_logger_alternating_7_and_13_ms_runs_at_100_hz_with_no_gap():
    t = np.cumsum(np.tile([0.007, 0.013], 5_000))
    clock = measure_clock(t)
    assert clock.rate_hz == pytest.approx(100.0, rel=1e-3) and clock.steps == 9_999
    assert find_gaps(t) == ()
    t[6_000:] += 0.05  # five periods lost: a gap, counted at the mean period
    (gap,) = find_gaps(t)
    assert gap.index == 6_000 and gap.missing == round((0.05 + 0.007) / 0.01) - 1


def test_uniform_jitter_of_3_ms_invents_no_gap():
    t = np.arange(10_000) * 0.01 + np.random.default_rng(7).uniform(-0.003, 0.003, 10_000)
    assert find_gaps(t) == ()
    assert measure_clock(t).rate_hz == pytest.approx(100.0, rel=1e-4)
    t[5_000:] += 0.1
    (gap,) = find_gaps(t)
    assert gap.index == 5_000 and gap.missing == 10


def test_a_regular_clock_still_shows_one_lost_sample():
    t = np.delete(np.arange(1_000) * 0.01, 500)
    (gap,) = find_gaps(t)
    assert gap.index == 500 and gap.missing == 1


def write_bag(path, rates, stamps_ns, received_ns):
    from rosbags.rosbag2 import Writer

    store = _typestore()
    with Writer(path, version=9) as writer:
        conn = writer.add_connection("/imu", IMU, typestore=store)
        for msg, when in zip(imu_messages(store, rates, np.zeros_like(rates), stamps_ns), received_ns):
            writer.write(conn, int(when), store.serialize_cdr(msg, IMU))
    return path


def test_header_stamps_stepping_back_are_timed_on_by_the_receive_stamps_not_spliced(tmp_path):
    n = 1_000
    received = 1_000_000_000 + np.arange(n) * 10_000_000  # 100 Hz, continuous
    stamps = received.copy()
    stamps[600:] -= 3_000_000_000  # the header clock steps back 3 s at message 600
    rates = np.column_stack([np.arange(n) * 1e-3, np.zeros(n), np.zeros(n)])
    recording = read_bag(write_bag(tmp_path / "back", rates, stamps, received))
    assert recording.samples == n  # nothing dropped
    np.testing.assert_allclose(np.radians(recording.gyros[:, 0]), rates[:, 0], atol=1e-12)
    np.testing.assert_allclose(recording.t, np.arange(n) * 0.01, atol=1e-9)
    assert recording.gaps == () and any("step back 2.99 s at message 601" in w for w in recording.warnings), (
        recording.warnings
    )


def test_header_stamps_stepping_back_across_a_pause_are_a_gap(tmp_path):
    n = 1_000
    received = 1_000_000_000 + np.arange(n) * 10_000_000
    received[600:] += 2_000_000_000  # 2 s with no message
    stamps = received.copy()
    stamps[600:] -= 10_000_000_000
    rates = np.zeros((n, 3))
    recording = read_bag(write_bag(tmp_path / "pause", rates, stamps, received))
    assert recording.samples == n
    (gap,) = recording.gaps
    assert gap.index == 600 and gap.t_after - gap.t_before == pytest.approx(2.01)


def test_a_topic_given_twice_is_a_one_line_error(tmp_path):
    n = 50
    received = 1_000_000_000 + np.arange(n) * 10_000_000
    path = write_bag(tmp_path / "twice", np.zeros((n, 3)), received, received)
    with pytest.raises(DataError, match="topic /imu given twice") as error:
        read_bag(path, ["/imu", "/imu"])
    assert "\n" not in str(error.value)


def test_one_counter_step_is_read_by_the_same_rule_as_an_array_of_them():
    """The reader's per-frame :func:`counter_slot` and the loaders' :func:`counter_slots` agree on
    every step: duplicates, advances up to the largest gap, steps back and jumps beyond it."""
    max_gap = 100
    steps = np.arange(-3, 2 * max_gap)
    assert [counter_slot(int(d), max_gap) for d in steps] == counter_slots(steps, max_gap).tolist()
    assert [counter_slot(d, max_gap) for d in (0, 1, 101, 102, -1)] == [0, 1, 101, -1, -1]
