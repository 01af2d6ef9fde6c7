"""An .npz is bounded before it is decompressed: a zip bomb, and an array header claiming more bytes
than its member holds, are one-line errors, fast and without the memory they ask for."""

from __future__ import annotations

import io
import resource
import time
import zipfile

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io.readers import NPZ_MAX_EXPANSION, read_npz


def test_a_zip_bomb_is_refused_before_it_expands():
    buf = io.BytesIO()
    with (
        zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as archive,
        archive.open("gyros.npy", "w", force_zip64=True) as entry,
    ):
        np.lib.format.write_array_header_1_0(
            entry, {"descr": "<f8", "fortran_order": False, "shape": (4_000_000, 3)}
        )
        chunk = bytes(1 << 22)
        for _ in range(4_000_000 * 3 * 8 // len(chunk) + 1):
            entry.write(chunk)
    data = buf.getvalue()
    assert len(data) < 200_000  # 96 MB of zeros
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    started = time.monotonic()
    with pytest.raises(DataError, match="refused as a decompression bomb") as error:
        read_npz(data, "bomb.npz")
    assert time.monotonic() - started < 1.0 and "\n" not in str(error.value)
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 100_000  # kB
    assert f"({NPZ_MAX_EXPANSION}x its size)" in str(error.value)


def test_an_array_header_claiming_more_than_its_member_holds_is_refused():
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as archive, archive.open("gyros.npy", "w") as entry:
        np.lib.format.write_array_header_1_0(
            entry, {"descr": "<f8", "fortran_order": False, "shape": (10**12, 3)}
        )
        entry.write(bytes(800))
    with pytest.raises(DataError, match="claims 24,000,000,000,000 bytes, its member holds"):
        read_npz(buf.getvalue(), "liar.npz")


def test_an_ordinary_compressed_recording_still_reads():
    buf = io.BytesIO()
    np.savez_compressed(
        buf, gyros=np.random.default_rng(3).normal(size=(100_000, 3)), t=np.arange(100_000) / 100.0
    )
    source = read_npz(buf.getvalue(), "ok.npz")
    assert source.gyros.shape == (100_000, 3)
