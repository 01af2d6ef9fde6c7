"""An independent decode of the MIMU4444 sample stream (../shared/realdata/mimu4444, MIT licence,
(c) 2021 Hakan Carlsson), from its README's packet layout with numpy alone: no code shared with the
description-driven parser it checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

PROJECT_ROOT = Path(__file__).resolve().parent.parent

DATA = PROJECT_ROOT.parent / "shared" / "realdata" / "mimu4444" / "exp_1_data.bin"
SPEC = PROJECT_ROOT / "resources" / "frames" / "mimu4444.toml"
SIZE = 106


def independent_decode(data: bytes) -> dict[str, np.ndarray]:
    """Every offset holding 0xAA whose 106 bytes carry a valid byte-sum-16 (README layout), decoded
    with numpy alone: no code shared with the parser."""
    raw = np.frombuffer(data, dtype=np.uint8)
    starts = np.flatnonzero(raw[: len(raw) - SIZE + 1] == 0xAA)
    cumulative = np.concatenate([[0], np.cumsum(raw, dtype=np.int64)])
    sums = (cumulative[starts + 104] - cumulative[starts]) % 65536
    stored = raw[starts + 104].astype(np.int64) * 256 + raw[starts + 105]
    starts = starts[sums == stored]
    packets = raw[starts[:, None] + np.arange(SIZE)]
    be16 = packets[:, 8:104].copy().view(">i2").reshape(-1, 8, 6).astype(float)
    ticks = packets[:, 4:8].copy().view(">u4")[:, 0].astype(np.int64)
    unwrapped = ticks[0] + np.concatenate([[0], np.cumsum(np.diff(ticks) % 2**32)])
    return {
        "starts": starts,
        "seq": packets[:, 1].astype(np.int64) * 256 + packets[:, 2],
        "t": unwrapped / 64e6,
        "gyro_counts": be16[:, :, 3:].reshape(-1, 24),
        # counts times the scale the README gives (the product, as the description's factor)
        "gyro": be16[:, :, 3:].reshape(-1, 24) * (1 / 16.4),
        "acc": be16[:, :, :3].reshape(-1, 24) * (9.80665 / 2048),
    }
