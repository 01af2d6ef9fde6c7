"""The reader reads at most every ``READ_INTERVAL_S``: at 1 kHz it takes about ten frames a read
(a read per frame cost it a fifth of a core), and still every frame, in order, with none lost."""

from __future__ import annotations

import numpy as np
import pytest
from polling import poll

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.protocol import BinaryFormat
from vgyro_gui.acquisition.serial_source import READ_INTERVAL_S, SerialSource
from vgyro_gui.acquisition.simulated_device import SimulatedDevice

RATE_HZ = 1000.0
FRAMES = 1500


@pytest.mark.slow
def test_at_1khz_each_read_brings_several_frames_and_every_frame_arrives():
    device = SimulatedDevice(BinaryFormat(), rate_hz=RATE_HZ, seed=3, frames=FRAMES)
    reads: list[int] = []
    seqs: list[np.ndarray] = []
    source = SerialSource(
        device.port, PortSettings(), device.fmt, on_frames=lambda b: seqs.append(b.seq), rate_hz=RATE_HZ
    )
    take = source._take

    def counted(frames, host_t):  # every read that brought frames, and how many
        reads.append(len(frames))
        take(frames, host_t)

    source._take = counted
    source.start()
    device.start()
    try:
        assert poll(lambda: device.finished), "the device did not finish streaming"
        assert poll(lambda: source.stats.frames == FRAMES), source.stats
    finally:
        source.stop()
        device.stop()
    assert np.array_equal(np.concatenate(seqs), np.arange(FRAMES))
    with_frames = [n for n in reads if n]
    # a read every 10 ms brings ~10 frames at 1 kHz; a read per frame would bring 1
    assert len(with_frames) <= 1.2 * FRAMES / (RATE_HZ * READ_INTERVAL_S)
    assert float(np.median(with_frames)) >= 0.6 * RATE_HZ * READ_INTERVAL_S
