"""Wire formats: encode/parse round trips, chunk boundaries, resynchronisation, counters, wrap-around."""

from __future__ import annotations

import random
import struct

import numpy as np
import pytest

from vgyro_gui.acquisition.protocol import (
    AsciiFormat,
    BinaryFormat,
    Frame,
    SequenceCounter,
    crc16_ccitt,
    format_from_name,
    make_parser,
    xor_checksum,
)
from vgyro_gui.errors import DataError

FORMATS = [
    AsciiFormat(),
    AsciiFormat(checksum=True),
    AsciiFormat(device_time=True, checksum=True),
    AsciiFormat(delimiter=";", columns="g3,_,seq,g1,t,g2"),
    BinaryFormat(),
    BinaryFormat(encoding="int16", scale=0.001),
    BinaryFormat(encoding="int32", scale=1e-6, n_gyros=4),
]


def frames_for(fmt, count: int, start: int = 0, seed: int = 0) -> list[Frame]:
    rng = random.Random(seed)
    n = fmt.n_gyros
    return [
        Frame(
            (start + i) % 65536,
            tuple(round(rng.gauss(0.0, 0.5), 3) for _ in range(n)),
            (start + i) * 0.01 if getattr(fmt, "device_time", False) else None,
        )
        for i in range(count)
    ]


def expected(fmt, frame: Frame) -> Frame:
    """What the parser should give back for ``frame`` (float32 or integer rounding in binary)."""
    if isinstance(fmt, BinaryFormat):
        if fmt.encoding == "float32":
            rates = tuple(float(np.float32(r)) for r in frame.rates)
        else:
            rates = tuple(round(r / fmt.scale) * fmt.scale for r in frame.rates)
        return Frame(frame.seq, rates, None)
    return frame


def feed_chunks(parser, data: bytes, sizes) -> list[Frame]:
    out, i = [], 0
    for size in sizes:
        out += parser.feed(data[i : i + size])
        i += size
    return out + parser.feed(data[i:])


@pytest.mark.parametrize("fmt", FORMATS, ids=repr)
def test_round_trip_in_one_chunk_and_in_random_chunks(fmt):
    sent = frames_for(fmt, 500)
    data = b"".join(fmt.encode(f) for f in sent)
    whole = make_parser(fmt)
    assert whole.feed(data) == [expected(fmt, f) for f in sent]
    assert whole.stats.frames == 500 and whole.stats.bytes_discarded == 0 and whole.pending == 0
    rng = random.Random(1)
    chunked = make_parser(fmt)
    got = feed_chunks(chunked, data, [rng.randint(0, 40) for _ in range(len(data) // 20)])
    assert got == [expected(fmt, f) for f in sent]
    assert chunked.stats == whole.stats


@pytest.mark.parametrize("fmt", FORMATS, ids=repr)
def test_one_byte_at_a_time(fmt):
    sent = frames_for(fmt, 20)
    parser = make_parser(fmt)
    data = b"".join(fmt.encode(f) for f in sent)
    assert feed_chunks(parser, data, [1] * len(data)) == [expected(fmt, f) for f in sent]


def test_ascii_parses_crlf_spaces_exponents_and_units():
    parser = make_parser(AsciiFormat(units="rad/s"))
    frames = parser.feed(b"1, 1.5e-1 ,-2,+.5\r\n\n2,0,0,1E0\n")
    assert [f.seq for f in frames] == [1, 2]
    np.testing.assert_allclose(frames[0].rates, np.degrees([0.15, -2.0, 0.5]))
    assert parser.stats.parse_errors == 0 and parser.stats.bytes_discarded == 1  # the blank line


@pytest.mark.parametrize(
    "line",
    [
        b"1,2,3",  # too few fields
        b"1,2,3,4,5",  # too many
        b"-1,0,0,0",  # negative seq
        b"1.0,0,0,0",  # non-integer seq
        b"1,nan,0,0",
        b"1,inf,0,0",
        b"1,1e999,0,0",  # overflows to inf
        b"1,1_0,0,0",
        b"1,0x1,0,0",
        b"1,,0,0",
        b"1,1.2.3,0,0",
        b"1,\t1,0,0",
        b"seq,g1,g2,g3",
        b"\xff\xfe,0,0,0",
    ],
)
def test_ascii_rejects_lines_that_do_not_parse_exactly(line):
    parser = make_parser(AsciiFormat())
    assert parser.feed(line + b"\n" + b"7,1,2,3\n") == [Frame(7, (1.0, 2.0, 3.0))]
    assert parser.stats.parse_errors == 1
    assert parser.stats.bytes_discarded == len(line) + 1


def test_ascii_checksum_is_nmea_xor_and_mismatch_is_counted():
    fmt = AsciiFormat(checksum=True)
    line = fmt.encode(Frame(3, (0.5, 0.25, -1.0)))
    body, hh = line.rstrip(b"\r\n").split(b"*")
    assert int(hh, 16) == xor_checksum(body) == np.bitwise_xor.reduce(np.frombuffer(body, np.uint8))
    bad = line.replace(b"0.25", b"0.35")
    parser = make_parser(fmt)
    assert parser.feed(bad + b"4,1,2,3\n" + line.lower()) == [Frame(3, (0.5, 0.25, -1.0))]
    assert (parser.stats.checksum_errors, parser.stats.parse_errors) == (1, 1)  # no *hh is a parse error


def test_ascii_overlong_line_is_one_error_whatever_the_chunks():
    fmt = AsciiFormat(max_line=64)
    data = b"x" * 300 + b"\n" + fmt.encode(Frame(1, (1.0, 2.0, 3.0)))
    for size in (1, 7, 100, len(data)):
        parser = make_parser(fmt)
        assert feed_chunks(parser, data, [size] * (len(data) // size)) == [Frame(1, (1.0, 2.0, 3.0))]
        assert (parser.stats.parse_errors, parser.stats.bytes_discarded) == (1, 301)
        assert parser.pending == 0


def test_binary_layout_and_crc_variant():
    assert crc16_ccitt(b"123456789") == 0x29B1  # CRC-16/CCITT-FALSE check value
    fmt = BinaryFormat()
    data = fmt.encode(Frame(0x1234, (1.0, -2.0, 0.5)))
    assert len(data) == fmt.frame_size == 18
    assert data[:2] == b"\xa5\x5a" and data[2:4] == b"\x34\x12"
    assert struct.unpack("<3f", data[4:16]) == (1.0, -2.0, 0.5)
    assert struct.unpack("<H", data[16:])[0] == crc16_ccitt(data[2:16])


def test_binary_int_encoding_saturates():
    fmt = BinaryFormat(encoding="int16", scale=0.01)
    (frame,) = make_parser(fmt).feed(fmt.encode(Frame(1, (1000.0, -1000.0, 0.014))))
    assert frame.rates == pytest.approx((327.67, -327.68, 0.01))
    assert all(isinstance(r, float) for r in frame.rates)


def test_binary_resyncs_after_junk_and_false_sync_words():
    fmt = BinaryFormat()
    sent = frames_for(fmt, 50)
    rng = random.Random(3)
    data = b""
    for frame in sent:
        # junk, sometimes holding a sync word or a whole frame's worth of bytes after one
        junk = bytes(rng.randrange(256) for _ in range(rng.randint(0, 30)))
        if rng.random() < 0.3:
            junk += b"\xa5\x5a" + bytes(rng.randrange(256) for _ in range(rng.randint(0, 20)))
        data += junk + fmt.encode(frame)
    parser = make_parser(fmt)
    got = feed_chunks(parser, data, [rng.randint(1, 50) for _ in range(len(data) // 25)])
    assert got == [expected(fmt, f) for f in sent]
    stats = parser.stats
    assert stats.bytes_discarded == len(data) - 50 * fmt.frame_size - parser.pending
    assert stats.dropped == 0 and stats.parse_errors > 0


def test_binary_corrupted_frame_counts_one_checksum_error():
    fmt = BinaryFormat()
    good = [fmt.encode(f) for f in frames_for(fmt, 3)]
    bad = bytearray(good[1])
    bad[7] ^= 0x10
    parser = make_parser(fmt)
    frames = parser.feed(good[0] + bytes(bad) + good[2])
    assert [f.seq for f in frames] == [0, 2]
    stats = parser.stats
    assert (stats.checksum_errors, stats.parse_errors, stats.dropped) == (1, 0, 1)
    assert stats.bytes_discarded == fmt.frame_size


@pytest.mark.parametrize("fmt", [AsciiFormat(), BinaryFormat()], ids=repr)
def test_sequence_wraps_and_drops_are_counted(fmt):
    sent = frames_for(fmt, 200, start=65500)
    kept = [f for f in sent if f.seq not in (65534, 65535, 0, 10)]
    parser = make_parser(fmt)
    assert len(parser.feed(b"".join(fmt.encode(f) for f in kept))) == 196
    assert (parser.stats.dropped, parser.stats.restarts) == (4, 0)
    assert parser.sequence.index == 199


def test_sequence_counter_rules():
    counter = SequenceCounter()
    assert [counter.update(s) for s in (65530, 65535, 2, 2, 3)] == [0, 4, 2, 0, 0]
    assert (counter.dropped, counter.duplicates, counter.restarts, counter.index) == (6, 1, 0, 9)
    # a large step backwards is a restart, not 65000 drops; so is a jump past max_gap
    assert counter.update(0) == 0 and counter.update(1) == 0
    assert counter.update(1 + 5000) == 0
    assert (counter.dropped, counter.restarts, counter.index, counter.frames) == (6, 2, 12, 8)
    assert counter.update(5001 + counter.max_gap + 1) == counter.max_gap
    small = SequenceCounter(modulus=256)
    assert small.max_gap == 128 and small.update_many([250, 255, 3]) == 4 + 3


def test_format_from_name_and_errors():
    assert format_from_name("ascii", checksum=True) == AsciiFormat(checksum=True)
    assert format_from_name("binary", encoding="int16").frame_size == 2 + 2 + 6 + 2
    with pytest.raises(DataError, match="unknown wire format 'nmea'"):
        format_from_name("nmea")
    with pytest.raises(DataError, match="ascii format"):
        format_from_name("ascii", baud=9600)
    with pytest.raises(DataError, match="columns"):
        AsciiFormat(columns=("seq", "g1", "g1", "g3"))
    with pytest.raises(DataError, match="encoding"):
        BinaryFormat(encoding="float16")
    assert AsciiFormat(columns="t,g1,g2,g3,seq").device_time
