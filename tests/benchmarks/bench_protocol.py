"""Parser throughput of the wire formats, against a 100 Hz device and against numpy's bulk readers.

Run: ``.venv/bin/python tests/benchmarks/bench_protocol.py [FRAMES]``. Feeds FRAMES encoded frames
(default 200000) in 4 KiB chunks, as a serial reader would, and prints frames/s, the headroom over
a 100 Hz array and over the 100,000 frames/s target, and the ratio to the anchor measured in the
same run: ``numpy.loadtxt`` for ASCII, ``numpy.frombuffer`` with a record dtype for binary. The
anchors are not incremental and check nothing (no checksums, no resynchronisation, no counters).

The frame-description cases (``resources/frames/mimu4444.toml``: 106-byte packets, 24 gyros and 24
accelerometers, byte-sum-16) are also compared with the built-in binary parser on frames of the same
24 int16 gyros (its CRC-16 over 50 bytes), measured in the same run.
"""

from __future__ import annotations

import io
import sys
import time
from pathlib import Path

import numpy as np

from vgyro_gui.acquisition.protocol import AsciiFormat, BinaryFormat, Frame, SpecFormat, make_parser

MIMU = Path(__file__).resolve().parents[2] / "resources" / "frames" / "mimu4444.toml"

TARGET = 100_000.0
CHUNK = 4096


def best_of(repeat: int, fn, clock=time.perf_counter) -> float:
    """The shortest of ``repeat`` times of ``fn()`` on ``clock`` (wall by default), s."""
    times = []
    for _ in range(repeat):
        start = clock()
        fn()
        times.append(clock() - start)
    return min(times)


def parse_all(fmt, data: bytes, expected: int) -> None:
    parser = make_parser(fmt)
    count = sum(len(parser.feed(data[i : i + CHUNK])) for i in range(0, len(data), CHUNK))
    assert count == expected, (count, expected)


def anchor(fmt, data: bytes) -> None:
    if isinstance(fmt, AsciiFormat):
        np.loadtxt(io.BytesIO(data), delimiter=",", comments="*")
    elif isinstance(fmt, SpecFormat):  # the packets' record dtype, channels scaled: no checks at all
        fields = fmt.spec.fields
        dtype = np.dtype({"names": [f.name for f in fields], "formats": [f.dtype for f in fields],
                          "offsets": [f.at for f in fields], "itemsize": fmt.frame_size})  # fmt: skip
        records = np.frombuffer(data, dtype=dtype)
        np.column_stack([records[f.name] * f.factor for f in fmt.spec.gyros + fmt.spec.aux])
    else:
        rates = fmt.payload.format[2:-1]  # e.g. "3f"
        dtype = np.dtype([("sync", "<u2"), ("seq", "<u2"), ("rates", rates), ("crc", "<u2")])
        np.frombuffer(data, dtype=dtype)["rates"].astype(float)


def main(frames: int) -> None:
    rng = np.random.default_rng(1)
    rates = rng.normal(0.0, 0.2, size=(frames, 24)).tolist()
    mimu = SpecFormat.from_file(MIMU)
    cases = [
        ("ascii, shortest exact floats", AsciiFormat()),
        ("ascii, 6 decimals", AsciiFormat(precision=6)),
        ("ascii, 6 decimals, *hh checksum", AsciiFormat(precision=6, checksum=True)),
        ("binary float32", BinaryFormat()),
        ("binary int16, scale 0.001", BinaryFormat(encoding="int16", scale=0.001)),
        ("binary 24 x int16 (built-in parser)", BinaryFormat(n_gyros=24, encoding="int16", scale=1 / 16.4)),
        ("description: MIMU4444, 24+24 ch", mimu),
    ]
    per_second = {}
    print(f"{frames} frames per case, fed in {CHUNK}-byte chunks, best of 3")
    header = ("format", "frames/s", "x 100 Hz", "x target", "anchor/s", "ratio")
    print("{:34s} {:>11s} {:>9s} {:>9s} {:>11s} {:>6s}".format(*header))
    for name, fmt in cases:
        n = fmt.n_gyros
        data = b"".join(fmt.encode(Frame(i % 65536, tuple(r[:n]), i * 0.016)) for i, r in enumerate(rates))
        ours = frames / best_of(3, lambda fmt=fmt, data=data: parse_all(fmt, data, frames))
        per_second[name] = ours
        theirs = frames / best_of(3, lambda fmt=fmt, data=data: anchor(fmt, data))
        print(
            f"{name:34s} {ours:11,.0f} {ours / 100:9,.0f} {ours / TARGET:9.2f} {theirs:11,.0f} "
            f"{ours / theirs:6.3g}"
        )
    builtin, described = (
        per_second["binary 24 x int16 (built-in parser)"],
        per_second["description: MIMU4444, 24+24 ch"],
    )
    print(f"description-driven MIMU4444 / built-in binary parser (24 gyros): {described / builtin:.2f}")
    real = Path(__file__).resolve().parents[3] / "shared" / "realdata" / "mimu4444" / "exp_1_data.bin"
    if real.is_file():
        stream = real.read_bytes()
        rate = 37439 / best_of(3, lambda: parse_all(mimu, stream, 37439))
        cpu = 37439 / best_of(3, lambda: parse_all(mimu, stream, 37439), time.process_time)
        print(
            f"the sample board's exp_1_data.bin (37,439 packets): {rate:,.0f} frames/s "
            f"({rate / TARGET:.2f} x target); on CPU time (this process's own): {cpu:,.0f} frames/s"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
