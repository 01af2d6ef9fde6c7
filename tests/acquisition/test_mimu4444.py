"""The sample board's raw stream (../shared/realdata/mimu4444/exp_1_data.bin) read with the shipped
description, checked bit for bit against an independent numpy decode of the README's layout."""

from __future__ import annotations

import numpy as np
import pytest
from mimu_decode import DATA, SIZE, SPEC, independent_decode

from vgyro_gui.acquisition.protocol import format_from_spec, make_parser


@pytest.fixture(scope="module")
def stream() -> bytes:
    if not DATA.is_file():
        pytest.skip(f"real data not found at {DATA}")
    return DATA.read_bytes()


def test_every_checksummed_packet_is_decoded_bit_for_bit_and_nothing_else(stream):
    truth = independent_decode(stream)
    assert np.all(np.diff(truth["starts"]) >= SIZE)  # the valid packets do not overlap
    fmt = format_from_spec(SPEC)
    parser = make_parser(fmt)
    frames = []
    for i in range(0, len(stream), 4096):  # as a serial reader would feed it
        frames += parser.feed(stream[i : i + 4096])
    n = len(truth["seq"])
    assert n == 37439 and len(frames) == n
    np.testing.assert_array_equal([f.seq for f in frames], truth["seq"])
    np.testing.assert_array_equal([f.device_t for f in frames], truth["t"])
    rates = np.array([f.rates for f in frames])
    np.testing.assert_array_equal(rates, truth["gyro"])
    np.testing.assert_array_equal(np.round(rates * 16.4), truth["gyro_counts"])  # the ADC counts exactly
    np.testing.assert_array_equal([f.aux for f in frames], truth["acc"])
    stats = parser.stats
    # the 4 bytes before the first packet are junk; the last 83 bytes are a packet cut short
    assert (stats.frames, stats.bytes_discarded, stats.checksum_errors, stats.dropped) == (n, 4, 0, 0)
    assert parser.pending == len(stream) - truth["starts"][-1] - SIZE == 83
    assert truth["t"][-1] - truth["t"][0] == pytest.approx(599.0, abs=0.1)  # the clock wrapped 8 times
    assert fmt.gyro_names[:3] == ("gyro1_x", "gyro1_y", "gyro1_z") and len(fmt.aux_names) == 24


def test_a_damaged_copy_loses_only_the_damaged_packets(stream):
    data = bytearray(stream[: 4 + 500 * SIZE])
    rng = np.random.default_rng(4)
    hit = sorted(rng.choice(500, size=20, replace=False))
    for k in hit:
        data[4 + k * SIZE + int(rng.integers(1, 104))] ^= int(rng.integers(1, 256))
    frames = make_parser(format_from_spec(SPEC)).feed(bytes(data))
    truth = independent_decode(stream[: 4 + 500 * SIZE])
    kept = np.setdiff1d(np.arange(500), hit)
    np.testing.assert_array_equal([f.seq for f in frames], truth["seq"][kept])
    np.testing.assert_array_equal([f.rates for f in frames], truth["gyro"][kept])
