"""RingBuffer: order across the wrap, exactly-once consumption, consistent copies under a live writer."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from vgyro_gui.acquisition.ring_buffer import DEFAULT_CAPACITY, RingBuffer


def frames(start: int, count: int, n: int = 3):
    """Frames whose every field is derived from the sequence number, so a torn copy shows."""
    seq = np.arange(start, start + count, dtype=np.int64)
    rates = seq[:, None] * 10.0 + np.arange(n)[None, :]
    return seq * 0.01, seq * 0.01 + 5.0, seq, rates


def assert_consistent(span, n: int = 3) -> None:
    t, host_t, seq, rates = span
    assert len(t) == len(host_t) == len(seq) == len(rates)
    if len(seq):
        np.testing.assert_array_equal(np.diff(seq), 1)
    np.testing.assert_allclose(t, seq * 0.01)
    np.testing.assert_allclose(host_t, seq * 0.01 + 5.0)
    np.testing.assert_array_equal(rates, seq[:, None] * 10.0 + np.arange(n)[None, :])


def test_snapshot_keeps_the_newest_frames_in_order_across_the_wrap():
    ring = RingBuffer(capacity=10, n_channels=3)
    assert len(ring.snapshot().seq) == 0
    ring.write(*frames(0, 7))
    ring.write(*frames(7, 7))  # wraps
    assert ring.total_written == 14 and len(ring) == 10
    span = ring.snapshot()
    np.testing.assert_array_equal(span.seq, np.arange(4, 14))
    assert_consistent(span)
    np.testing.assert_array_equal(ring.snapshot(last=3).seq, [11, 12, 13])
    np.testing.assert_array_equal(ring.snapshot(last=100).seq, np.arange(4, 14))


def test_a_block_longer_than_the_capacity_keeps_its_end():
    ring = RingBuffer(capacity=5, n_channels=3)
    ring.write(*frames(0, 2))
    ring.write(*frames(2, 12))
    assert ring.total_written == 14
    np.testing.assert_array_equal(ring.snapshot().seq, np.arange(9, 14))
    assert_consistent(ring.snapshot())


def test_since_gives_every_frame_exactly_once_and_reports_an_overrun():
    ring = RingBuffer(capacity=8, n_channels=3)
    seen = []
    index = 0
    for start in range(0, 30, 3):
        ring.write(*frames(start, 3))
        chunk = ring.since(index)
        assert chunk.start == index
        seen.extend(chunk.span.seq.tolist())
        index = chunk.stop
    assert seen == list(range(30))
    assert len(ring.since(index).span.seq) == 0
    ring.write(*frames(30, 20))  # the reader falls more than a capacity behind
    chunk = ring.since(index)
    assert chunk.start == 50 - 8 and chunk.stop == 50
    np.testing.assert_array_equal(chunk.span.seq, np.arange(42, 50))


def test_mismatched_columns_are_refused():
    ring = RingBuffer(capacity=8, n_channels=3)
    t, host_t, seq, rates = frames(0, 4)
    with pytest.raises(ValueError, match="same length"):
        ring.write(t[:3], host_t, seq, rates)


def test_one_hour_at_100_hz_is_cheap_to_create():
    ring = RingBuffer()
    assert ring.capacity == DEFAULT_CAPACITY == 360_000
    ring.write(*frames(0, 1000))
    assert_consistent(ring.snapshot())


def test_readers_get_consistent_copies_while_the_writer_laps_the_buffer():
    ring = RingBuffer(capacity=500, n_channels=3)
    stop = threading.Event()
    written = []

    def writer() -> None:
        start = 0
        while not stop.is_set() and start < 400_000:
            ring.write(*frames(start, 7))
            start += 7
        written.append(start)

    thread = threading.Thread(target=writer)
    thread.start()
    try:
        index = 0
        snapshots = 0
        for _ in range(300):
            span = ring.snapshot()
            assert_consistent(span)
            chunk = ring.since(index)
            assert chunk.start >= index
            assert_consistent(chunk.span)
            if len(chunk.span.seq):
                assert chunk.span.seq[0] == chunk.start and chunk.span.seq[-1] == chunk.stop - 1
            index = chunk.stop
            snapshots += 1
    finally:
        stop.set()
        thread.join()
    assert snapshots == 300 and written[0] > 0
