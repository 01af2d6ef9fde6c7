"""The checksums a frame description may name, each for one frame and for many frames at once.

``CHECKSUMS[name].one(data) -> int`` checks one frame's bytes; ``.rows(block) -> ndarray`` the same
for every row of a ``(k, n)`` uint8 array (vectorised where numpy can, else a loop over C code).
"""

from __future__ import annotations

import binascii
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from functools import reduce

import numpy as np


def xor8(data: bytes) -> int:
    """XOR of every byte (the NMEA ``*hh`` checksum), 0..255."""
    return reduce(int.__xor__, data, 0)


def crc16_ccitt_false(data: bytes) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final XOR (``123456789`` -> 0x29B1)."""
    return binascii.crc_hqx(data, 0xFFFF)


def crc32(data: bytes) -> int:
    """CRC-32 (ISO-HDLC, as zlib and Ethernet; ``123456789`` -> 0xCBF43926)."""
    return zlib.crc32(data)


@dataclass(frozen=True)
class Checksum:
    """A checksum: its width in bits, and how to compute it on one frame and on rows of frames."""

    bits: int
    one: Callable[[bytes], int]
    rows: Callable[[np.ndarray], np.ndarray]


def _sum_rows(mask: int) -> Callable[[np.ndarray], np.ndarray]:
    return lambda block: block.sum(axis=1, dtype=np.uint64) & mask


def _each_row(func: Callable[[bytes], int]) -> Callable[[np.ndarray], np.ndarray]:
    def rows(block: np.ndarray) -> np.ndarray:
        block = np.ascontiguousarray(block)
        return np.fromiter((func(row.tobytes()) for row in block), dtype=np.uint64, count=len(block))

    return rows


#: algorithm name (as a description spells it) -> Checksum
CHECKSUMS: dict[str, Checksum] = {
    "xor-8": Checksum(8, xor8, lambda block: np.bitwise_xor.reduce(block, axis=1).astype(np.uint64)),
    "byte-sum-8": Checksum(8, lambda data: sum(data) & 0xFF, _sum_rows(0xFF)),
    "byte-sum-16": Checksum(16, lambda data: sum(data) & 0xFFFF, _sum_rows(0xFFFF)),
    "crc-16/ccitt-false": Checksum(16, crc16_ccitt_false, _each_row(crc16_ccitt_false)),
    "crc-32": Checksum(32, crc32, _each_row(crc32)),
}
