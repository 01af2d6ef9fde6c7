"""Decode the MIMU4444 array's raw stream and cut its static stretches, for fusion with gaps.

The data: ``../shared/realdata/mimu4444/exp_1_data.bin`` (Osmium MIMU4444, eight MPU-9150; MIT licence,
(c) 2021 Hakan Carlsson, see the LICENSE file there). Decoded with numpy as its README says: 106-byte
packets (header 0xAA, packet number uint16 BE, payload size, timestamp uint32 BE, 8 IMUs x
[ax ay az gx gy gz] int16 BE, checksum uint16 BE = byte sum of 0..103 mod 65536); gyro 1/16.4 deg/s per
count; 62.5 Hz.

One axis per gyro: z. The even-numbered IMUs sit on the bottom side with axes (x, y, z) -> (-y, -x, -z),
so their z is negated: all eight then measure the same rate with the same sign.

The static stretches (``exp_1_static_segments.csv``, sample indices, 1 s trimmed at each end) are kept
on the record's own time grid; every sample outside them becomes a NaN row (a gap: the array was being
turned). Each stretch is a different orientation, so each gyro's mean over each stretch (its
g-sensitivity and the Earth rate's projection there) is removed: what is left is the array's noise.

Run: ``.venv/bin/python scripts/mimu4444_static.py [OUT.npz]`` (prints a summary; writes the gridded
rates with NaN rows to OUT.npz if given, keys ``gyros`` (N, 8) deg/s and ``rate_hz``).
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

DATA_DIR = Path(__file__).resolve().parents[2] / "shared" / "realdata" / "mimu4444"
PACKET = 106
RATE_HZ = 62.5
GYRO_SCALE = 1.0 / 16.4  # deg/s per count


def decode(path: Path) -> np.ndarray:
    """The eight gyros' (x, y, z) rates, (packets, 8, 3) deg/s, in stream order, from the first byte
    where a packet's header and checksum are right (the recording starts mid-packet). Raises
    ValueError on a stream with bad or lost packets."""
    raw = np.fromfile(path, dtype=np.uint8)
    start = next(i for i in range(PACKET) if _valid(raw[i : i + PACKET][None]).all())  # the stream's sync
    raw = raw[start:]
    packets = raw[: raw.size // PACKET * PACKET].reshape(-1, PACKET)
    good = _valid(packets)
    if not good.all():
        raise ValueError(f"{path}: {np.count_nonzero(~good)} of {len(packets)} packets fail header/checksum")
    number = packets[:, 1].astype(np.uint16) << 8 | packets[:, 2]
    if np.any(np.diff(number.astype(np.int64)) % 65536 != 1):
        raise ValueError(f"{path}: packet numbers skip (lost packets)")
    fields = packets[:, 8:104].copy().view(">i2").reshape(-1, 8, 6).astype(float)
    return fields[:, :, 3:] * GYRO_SCALE


def _valid(packets: np.ndarray) -> np.ndarray:
    """Header 0xAA and checksum (byte sum of 0..103 mod 65536, uint16 BE) right, per packet."""
    checksum = packets[:, 104].astype(np.uint32) << 8 | packets[:, 105]
    return (packets[:, 0] == 0xAA) & (packets[:, :104].sum(axis=1, dtype=np.uint32) % 65536 == checksum)


def static_segments(path: Path) -> list[tuple[int, int]]:
    """(start, stop) sample indices of the static stretches (stop exclusive)."""
    with open(path, newline="") as f:
        return [(int(row["i_start"]), int(row["i_end"]) + 1) for row in csv.DictReader(f)]


def static_z(data_dir: Path = DATA_DIR) -> tuple[np.ndarray, float]:
    """The eight z rates (N, 8) deg/s on the grid from the first static sample to the last, NaN outside
    the static stretches, each stretch's mean removed per gyro; and the rate in Hz."""
    gyros = decode(data_dir / "exp_1_data.bin")
    z = gyros[:, :, 2].copy()
    z[:, 1::2] *= -1.0  # IMUs 2, 4, 6, 8: bottom side, z -> -z
    segments = static_segments(data_dir / "exp_1_static_segments.csv")
    first, last = segments[0][0], segments[-1][1]
    out = np.full((last - first, 8), np.nan)
    for a, b in segments:
        out[a - first : b - first] = z[a:b] - z[a:b].mean(axis=0)
    return out, RATE_HZ


def main() -> int:
    data, rate = static_z()
    present = np.isfinite(data).all(axis=1)
    print(f"{data.shape[0]} samples at {rate} Hz, {present.sum()} static ({present.mean():.1%}), 8 gyros")
    print("per-sample std (deg/s):", np.round(np.nanstd(data, axis=0), 4))
    if len(sys.argv) > 1:
        np.savez(sys.argv[1], gyros=data, rate_hz=rate)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
