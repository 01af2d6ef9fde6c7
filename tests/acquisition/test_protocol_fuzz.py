"""Property-based fuzzing of the wire-format parsers (hypothesis)."""

from __future__ import annotations

import math
import re

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vgyro_gui.acquisition.protocol import AsciiFormat, BinaryFormat, Frame, make_parser

# derandomized: the same examples every run (a junk run whose sync word and CRC happen to check is a
# real, rare frame, not a failure worth a red CI run at random)
FUZZ = settings(
    max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
FORMATS = [
    AsciiFormat(),
    AsciiFormat(checksum=True, device_time=True),
    BinaryFormat(),
    BinaryFormat(encoding="int16"),
]

# the grammar of a plain ASCII line (AsciiFormat docstring), written independently of the parser
_NUM = rb" *[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)? *"
_LINE = re.compile(rb"( *[0-9]+ *)," + rb",".join([rb"(" + _NUM + rb")"] * 3))

rates = st.floats(-500.0, 500.0, allow_nan=False, allow_subnormal=False)
frames = st.builds(
    Frame,
    st.integers(0, 65535),
    st.tuples(rates, rates, rates),
    st.floats(0, 1e6, allow_nan=False),
    st.just(()),
)
near_numeric = st.binary(max_size=40).map(lambda b: bytes(b"0123456789+-.eE ,\r*x"[c % 20] for c in b))
with_sync_word = st.tuples(st.binary(max_size=30), st.binary(max_size=30)).map(
    lambda j: j[0] + b"\xa5\x5a" + j[1]
)
junk = st.one_of(st.binary(max_size=60), near_numeric, with_sync_word)
# fields that are, or nearly are, numbers, joined into lines of 2 to 5 fields
token = st.one_of(
    st.sampled_from(
        [b"+5", b"-0", b"5.", b".5", b"1e", b"e5", b".", b"", b" 7 ", b"1_0", b"0x1", b"nan", b"inf"]
    ),
    st.sampled_from([b"1e999", b"-1E-3", b"+.5e+2", b"1.2.3", b"\t1", b"1\x00", b"--1", b"12"]),
    st.integers(0, 10**6).map(lambda i: str(i).encode()),
    rates.map(lambda r: repr(r).encode()),
)
field_lines = st.lists(token, min_size=2, max_size=5).map(b",".join)
seq_token = st.one_of(st.integers(0, 70000).map(lambda i: str(i).encode()), token)
frame_like = st.tuples(seq_token, token, token, token).map(b",".join)


def split(data: bytes, cuts: list[int]) -> list[bytes]:
    points = sorted({c % (len(data) + 1) for c in cuts})
    return [data[a:b] for a, b in zip([0, *points], [*points, len(data)])]


def feed_all(parser, chunks: list[bytes]) -> list[Frame]:
    out: list[Frame] = []
    for chunk in chunks:
        out += parser.feed(chunk)
    return out


def sent_value(fmt, frame: Frame) -> Frame:
    """The frame as the parser must return it (binary rounding, no device time unless carried)."""
    if isinstance(fmt, BinaryFormat):
        if fmt.encoding == "float32":
            return Frame(frame.seq, tuple(float(np.float32(r)) for r in frame.rates), None)
        return Frame(frame.seq, tuple(float(round(r / fmt.scale)) * fmt.scale for r in frame.rates), None)
    return frame if fmt.device_time else frame._replace(device_t=None)


@FUZZ
@given(st.sampled_from(FORMATS), st.binary(max_size=600), st.lists(st.integers(0, 10**6), max_size=20))
def test_parser_never_raises_and_chunks_do_not_matter(fmt, data, cuts):
    whole = make_parser(fmt)
    at_once = whole.feed(data)
    chunked = make_parser(fmt)
    assert feed_all(chunked, split(data, cuts)) == at_once
    assert chunked.stats == whole.stats and chunked.pending == whole.pending
    if isinstance(fmt, BinaryFormat):
        stats = whole.stats
        assert stats.frames * fmt.frame_size + stats.bytes_discarded + whole.pending == len(data)


@FUZZ
@given(
    st.sampled_from([f for f in FORMATS if f.name == "binary" or f.checksum]),
    st.lists(
        st.tuples(junk, frames, st.none() | st.tuples(st.integers(0), st.integers(1, 255))), max_size=30
    ),
    st.lists(st.integers(0, 10**6), max_size=30),
)
def test_checked_formats_never_invent_a_frame_and_recover_every_frame_after_junk(fmt, items, cuts):
    """Junk (with sync words) between frames, some frames with a byte flipped: exactly the intact ones."""
    stream, sent = b"", []
    for garbage, frame, flip in items:
        data = bytearray(fmt.encode(frame))
        if fmt.name == "ascii":
            garbage = garbage.replace(b"\n", b"") + b"\n"  # an ASCII frame starts a line
        if flip is not None:  # a byte of what the checksum covers
            start, end = (0, data.index(b"*")) if fmt.name == "ascii" else (2, len(data) - 2)
            at = start + flip[0] % (end - start)
            data[at] ^= flip[1] if data[at] ^ flip[1] != ord("\n") else 0xFF
        stream += garbage + bytes(data)
        if flip is None:
            sent.append(sent_value(fmt, frame))
    parser = make_parser(fmt)
    assert feed_all(parser, split(stream, cuts)) == sent
    assert parser.stats.checksum_errors >= sum(flip is not None for _, _, flip in items)


@FUZZ
@given(
    st.lists(
        st.one_of(frames.map(lambda f: AsciiFormat().encode(f)[:-1]), junk, field_lines, frame_like),
        max_size=40,
    ),
    st.lists(st.integers(0, 10**6), max_size=30),
)
def test_plain_ascii_yields_a_frame_exactly_for_each_line_that_parses(lines, cuts):
    fmt = AsciiFormat()
    stream = b"\n".join(lines) + b"\n"
    expected = []
    for line in stream.split(b"\n")[:-1]:
        body = line[:-1] if line.endswith(b"\r") else line
        match = _LINE.fullmatch(body)
        if match and len(line) <= fmt.max_line:
            values = tuple(float(g) for g in match.groups()[1:])
            if all(math.isfinite(v) for v in values):
                expected.append(Frame(int(match.group(1)), values, None))
    parser = make_parser(fmt)
    assert feed_all(parser, split(stream, cuts)) == expected
    assert parser.stats.frames == len(expected)
