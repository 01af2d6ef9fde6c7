"""Test helper: the MIMU4444 raw stream (../shared/realdata/mimu4444, MIT licence, (c) 2021 Håkan
Carlsson; see its README and LICENSE) decoded with numpy, independently of the program's decoders.

A packet is 106 bytes: 0xAA, uint16 packet number, payload size, uint32 timestamp, 8 IMUs x
(ax ay az gx gy gz) int16, uint16 byte-sum checksum; all big-endian. Gyro scale 1/16.4 deg/s per count.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

MIMU_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "realdata" / "mimu4444"
PACKET = 106
GYRO_LSB_DEG_S = 1.0 / 16.4
RATE_HZ = 62.5


def gyro_counts() -> np.ndarray:
    """Gyro readings in counts, shape (packets, 8 IMUs, 3 axes), of the packets with a valid checksum."""
    raw = np.frombuffer((MIMU_DIR / "exp_1_data.bin").read_bytes(), dtype=np.uint8)
    headers = np.flatnonzero(raw[: raw.size - PACKET + 1] == 0xAA)
    packets = []
    pos = int(headers[0])
    while pos + PACKET <= raw.size:  # packet by packet, resynchronising on a header after a bad checksum
        p = raw[pos : pos + PACKET]
        if p[0] == 0xAA and int(p[:104].sum(dtype=np.int64)) % 65536 == (int(p[104]) << 8) | int(p[105]):
            packets.append(p)
            pos += PACKET
            continue
        later = headers[headers > pos]
        if later.size == 0:
            break
        pos = int(later[0])
    data = np.stack(packets)[:, 8:104].copy().view(">i2").reshape(-1, 8, 6)
    return data[:, :, 3:].astype(np.int64)


def static_segments() -> list[tuple[int, int]]:
    """(first, last) packet index of each static stretch (inclusive), from exp_1_static_segments.csv."""
    rows = np.loadtxt(MIMU_DIR / "exp_1_static_segments.csv", delimiter=",", skiprows=1)
    return [(int(r[1]), int(r[2])) for r in np.atleast_2d(rows)]
