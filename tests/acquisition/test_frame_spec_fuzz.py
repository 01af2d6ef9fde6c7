"""Property-based fuzzing of the description-driven binary parser (hypothesis): random descriptions,
random streams. The properties the built-in parsers have: it never raises, chunking does not matter,
every byte is accounted for, it resynchronises after junk, and under a checksum of 16 bits or more it
never invents a frame. With an 8-bit checksum or none, the false-accept rate on random bytes is
bounded by the rate the description implies (docs/wire_formats.md)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_protocol_fuzz import feed_all, split

from vgyro_gui.acquisition.checksums import CHECKSUMS
from vgyro_gui.acquisition.frame_spec import TYPES, parse_frame_spec
from vgyro_gui.acquisition.protocol import Frame, SpecFormat, make_parser

# derandomized: the same examples every run (see test_protocol_fuzz.py)
FUZZ = settings(
    max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
STRONG = ("byte-sum-16", "crc-16/ccitt-false", "crc-32")
WEAK = ("none", "xor-8", "byte-sum-8")
CHECK_TYPE = {8: "uint8", 16: "uint16", 32: "uint32"}


@st.composite
def descriptions(draw, algorithms=STRONG + WEAK):
    """A random binary description: header, counter, maybe a clock, 1-4 gyros, maybe channels."""
    order = draw(st.sampled_from(["little", "big"]))
    fields = []
    if draw(st.booleans()):
        fields.append(
            {"name": "seq", "type": draw(st.sampled_from(["uint8", "uint16", "uint32"])), "role": "seq"}
        )
    if draw(st.booleans()):
        fields.append({"name": "clock", "type": "uint32", "role": "time", "tick_hz": 1e6})
    for i in range(draw(st.integers(1, 4))):
        fields.append(
            {
                "name": f"g{i}",
                "type": draw(st.sampled_from(sorted(TYPES))),
                "role": "gyro",
                "scale": draw(st.sampled_from([1.0, 0.001, "1/16.4"])),
                "byte_order": draw(st.sampled_from(["little", "big"])),
            }
        )
    if draw(st.booleans()):
        fields.append({"name": "acc_z", "type": "int16", "role": "acc", "scale": "1/2048", "units": "g"})
    algorithm = draw(st.sampled_from(algorithms))
    if algorithm != "none":
        bits = CHECKSUMS[algorithm].bits
        fields.append({"name": "sum", "type": CHECK_TYPE[bits], "role": "checksum", "algorithm": algorithm})
    header = draw(st.binary(min_size=1, max_size=3))
    mapping = {"name": "fuzz", "header": header.hex(), "byte_order": order, "fields": fields}
    return SpecFormat(parse_frame_spec(mapping, "<fuzz>"))


def frames_for(fmt: SpecFormat, values: list[int]) -> list[Frame]:
    """Frames whose rates stay inside every field's range (small counts times the scale)."""
    out = []
    for _i, v in enumerate(values):
        rates = tuple((v % 100 - (0 if f.type.startswith("u") else 50)) * f.factor for f in fmt.spec.gyros)
        aux = tuple(0.1 * (v % 7) for _ in fmt.spec.aux)
        out.append(Frame(v, rates, (v % 1000) * 1e-3, aux))
    return out


@FUZZ
@given(descriptions(), st.binary(max_size=800), st.lists(st.integers(0, 10**6), max_size=20))
def test_never_raises_chunks_do_not_matter_every_byte_accounted(fmt, data, cuts):
    whole = make_parser(fmt)
    at_once = whole.feed(data)
    chunked = make_parser(fmt)
    assert feed_all(chunked, split(data, cuts)) == at_once
    assert chunked.stats == whole.stats and chunked.pending == whole.pending
    stats = whole.stats
    assert stats.frames * fmt.frame_size + stats.bytes_discarded + whole.pending == len(data)
    assert whole.pending < fmt.frame_size or data.find(fmt.spec.header, len(data) - whole.pending) >= 0


@FUZZ
@given(
    descriptions(),
    st.lists(
        st.tuples(
            st.binary(max_size=40),
            st.integers(0, 2**31),
            st.none() | st.tuples(st.integers(0), st.integers(1, 255)),
        ),
        max_size=25,
    ),
    st.lists(st.integers(0, 10**6), max_size=20),
)
def test_frames_round_trip_through_junk_and_damage(fmt, items, cuts):
    """Each intact frame comes back exactly as encoded, after any junk; under a checksum of 16 bits or
    more, damaged frames never do and nothing else is invented."""
    frames = frames_for(fmt, [v for _, v, _ in items])
    clean = make_parser(fmt).feed(b"".join(fmt.encode(f) for f in frames))
    assert len(clean) == len(frames)  # an undamaged stream decodes whole
    for got, sent in zip(clean, frames):
        np.testing.assert_allclose(got.rates, sent.rates, rtol=1e-6, atol=1e-12)
        assert got.seq == (sent.seq % fmt.seq_modulus if fmt.spec.seq else got.seq)
    checksum = fmt.spec.checksum
    strong = checksum is not None and checksum.algorithm in STRONG
    stream, intact = b"", []
    for (junk, _, flip), frame, decoded in zip(items, frames, clean):
        data = bytearray(fmt.encode(frame))
        if flip is not None and checksum is not None:  # a byte the checksum covers
            data[checksum.first + flip[0] % (checksum.last + 1 - checksum.first)] ^= flip[1]
        else:
            intact.append(decoded)
        stream += junk + bytes(data)
    got = feed_all(make_parser(fmt), split(stream, cuts))
    if strong and fmt.spec.seq is not None:
        assert [(f.seq, f.rates, f.aux) for f in got] == [(f.seq, f.rates, f.aux) for f in intact]
    elif strong:  # no counter: frames are numbered as they come, compare the values
        assert [(f.rates, f.aux) for f in got] == [(f.rates, f.aux) for f in intact]
    elif checksum is not None and all(not j for j, _, _ in items):  # weak sum, no junk: single flips caught
        assert len(got) == len(intact)


def false_accept_bound(fmt: SpecFormat, n_bytes: int) -> float:
    """Frames expected from ``n_bytes`` of uniform random bytes: each offset matches the header with
    probability 256^-h, then passes a b-bit checksum with probability 2^-b (b = 0 without one)."""
    bits = 0 if fmt.spec.checksum is None else CHECKSUMS[fmt.spec.checksum.algorithm].bits
    return n_bytes * 256.0 ** -len(fmt.spec.header) * 2.0**-bits


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(descriptions(algorithms=WEAK), st.integers(0, 2**32 - 1))
def test_weak_checksums_false_accept_rate_on_random_bytes_is_bounded(fmt, seed):
    n = 200_000
    data = np.random.default_rng(seed).integers(0, 256, n, dtype=np.uint8).tobytes()
    accepted = len(make_parser(fmt).feed(data))
    expected = false_accept_bound(fmt, n)
    assert accepted <= expected + 6 * math.sqrt(expected) + 3, (accepted, expected)
