"""Parser throughput of both wire formats, against a 100 Hz device and against numpy's bulk readers.

Run: ``.venv/bin/python tests/benchmarks/bench_protocol.py [FRAMES]``. Feeds FRAMES encoded frames
(default 200000) in 4 KiB chunks, as a serial reader would, and prints frames/s, the headroom over
a 100 Hz array and over the 100,000 frames/s target, and the ratio to the anchor measured in the
same run: ``numpy.loadtxt`` for ASCII, ``numpy.frombuffer`` with a record dtype for binary. The
anchors are not incremental and check nothing (no checksums, no resynchronisation, no counters).
"""

from __future__ import annotations

import io
import sys
import time

import numpy as np

from vgyro_gui.acquisition.protocol import AsciiFormat, BinaryFormat, Frame, make_parser

TARGET = 100_000.0
CHUNK = 4096


def best_of(repeat: int, fn) -> float:
    """The shortest of ``repeat`` wall times of ``fn()``, s."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def parse_all(fmt, data: bytes, expected: int) -> None:
    parser = make_parser(fmt)
    count = sum(len(parser.feed(data[i : i + CHUNK])) for i in range(0, len(data), CHUNK))
    assert count == expected, (count, expected)


def anchor(fmt, data: bytes) -> None:
    if isinstance(fmt, AsciiFormat):
        np.loadtxt(io.BytesIO(data), delimiter=",", comments="*")
    else:
        rates = fmt.payload.format[2:-1]  # e.g. "3f"
        dtype = np.dtype([("sync", "<u2"), ("seq", "<u2"), ("rates", rates), ("crc", "<u2")])
        np.frombuffer(data, dtype=dtype)["rates"].astype(float)


def main(frames: int) -> None:
    rng = np.random.default_rng(1)
    rates = rng.normal(0.0, 0.2, size=(frames, 3)).tolist()
    cases = [
        ("ascii, shortest exact floats", AsciiFormat()),
        ("ascii, 6 decimals", AsciiFormat(precision=6)),
        ("ascii, 6 decimals, *hh checksum", AsciiFormat(precision=6, checksum=True)),
        ("binary float32", BinaryFormat()),
        ("binary int16, scale 0.001", BinaryFormat(encoding="int16", scale=0.001)),
    ]
    print(f"{frames} frames per case, fed in {CHUNK}-byte chunks, best of 3")
    header = ("format", "frames/s", "x 100 Hz", "x target", "anchor/s", "ratio")
    print("{:34s} {:>11s} {:>9s} {:>9s} {:>11s} {:>6s}".format(*header))
    for name, fmt in cases:
        data = b"".join(fmt.encode(Frame(i % 65536, tuple(r))) for i, r in enumerate(rates))
        ours = frames / best_of(3, lambda fmt=fmt, data=data: parse_all(fmt, data, frames))
        theirs = frames / best_of(3, lambda fmt=fmt, data=data: anchor(fmt, data))
        print(
            f"{name:34s} {ours:11,.0f} {ours / 100:9,.0f} {ours / TARGET:9.2f} {theirs:11,.0f} "
            f"{ours / theirs:6.3g}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
