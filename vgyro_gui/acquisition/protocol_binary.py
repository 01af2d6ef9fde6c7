"""The binary wire format: sync word, uint16 sequence, n rates, CRC-16 (see docs/wire_formats.md).

Import from :mod:`vgyro_gui.acquisition.protocol`.
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass

from vgyro_gui.acquisition.protocol_common import Frame, ResyncParser
from vgyro_gui.errors import DataError

#: encoding name -> (struct code, smallest value, largest value); None bounds for floats
ENCODINGS: dict[str, tuple[str, int | None, int | None]] = {
    "float32": ("f", None, None),
    "int16": ("h", -(2**15), 2**15 - 1),
    "int32": ("i", -(2**31), 2**31 - 1),
}
CRC_INIT = 0xFFFF


def crc16_ccitt(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (a.k.a. CRC-16/IBM-3740) of ``data``.

    Polynomial 0x1021, initial value 0xFFFF, no reflection, no final XOR; ``b"123456789"`` gives
    0x29B1. (``binascii.crc_hqx`` computes exactly this when started at 0xFFFF.)
    """
    return binascii.crc_hqx(data, CRC_INIT)


@dataclass(frozen=True)
class BinaryFormat:
    """Fixed-size little-endian frames: ``sync | seq | rate_1 .. rate_n | crc``.

    ``sync`` is 2 bytes (default ``A5 5A``), ``seq`` a uint16 counter, each rate a float32 or a
    signed int16/int32, and ``crc`` the uint16 :func:`crc16_ccitt` of every byte after the sync word
    and before the CRC. Multi-byte fields are little-endian.

    Parameters
    ----------
    n_gyros : int
        Rates per frame.
    encoding : str
        "float32", "int16" or "int32".
    scale : float
        deg/s per unit of the encoded value (per LSB for the integer encodings).
    sync : bytes
        The 2-byte sync word.
    """

    n_gyros: int = 3
    encoding: str = "float32"
    scale: float = 1.0
    sync: bytes = b"\xa5\x5a"

    name = "binary"
    seq_modulus = 65536

    def __post_init__(self) -> None:
        if self.encoding not in ENCODINGS:
            raise DataError(
                f"binary format: unknown encoding {self.encoding!r} (choose {', '.join(ENCODINGS)})"
            )
        if self.n_gyros < 1:
            raise DataError(f"binary format: n_gyros must be at least 1, not {self.n_gyros}")
        if not self.scale > 0:
            raise DataError(f"binary format: scale must be positive deg/s per unit, not {self.scale}")
        if len(self.sync) != 2:
            raise DataError(f"binary format: the sync word must be 2 bytes, not {self.sync!r}")

    @property
    def payload(self) -> struct.Struct:
        """The struct after the sync word: seq, the rates, the CRC."""
        return struct.Struct(f"<H{self.n_gyros}{ENCODINGS[self.encoding][0]}H")

    @property
    def frame_size(self) -> int:
        """Bytes per frame, sync word and CRC included."""
        return 2 + self.payload.size

    def encode(self, frame: Frame) -> bytes:
        """The frame's bytes; integer rates are rounded and saturate at the encoding's range."""
        _, lo, hi = ENCODINGS[self.encoding]
        values: list[float | int] = [float(rate) / self.scale for rate in frame.rates]
        if lo is not None and hi is not None:
            values = [min(max(round(v), lo), hi) for v in values]
        body = self.payload.pack(frame.seq % self.seq_modulus, *values, 0)[:-2]
        return self.sync + body + struct.pack("<H", crc16_ccitt(body))

    def parser(self) -> BinaryParser:
        """A new incremental parser for this format."""
        return BinaryParser(self)


class BinaryParser(ResyncParser):
    """Incremental parser of :class:`BinaryFormat` frames; see :class:`Parser`.

    Resynchronisation: bytes that do not start the sync word are skipped; at a sync word the parser
    waits for a whole frame and checks its CRC; on a mismatch it skips one byte and searches again,
    so a false sync word in junk never costs the real frame that follows.
    """

    def __init__(self, fmt: BinaryFormat) -> None:
        super().__init__(fmt.seq_modulus)
        self.fmt = fmt

    def _parse(self, data: bytes) -> list[Frame]:
        buf = self._buf + data if self._buf else data
        fmt = self.fmt
        sync, sync0 = fmt.sync, fmt.sync[0]
        size = fmt.frame_size
        unpack_from = fmt.payload.unpack_from
        crc_hqx = binascii.crc_hqx
        scale = fmt.scale
        to_float = scale != 1.0 or fmt.encoding != "float32"
        make = Frame._make
        frames: list[Frame] = []
        append = frames.append
        n = len(buf)
        p = 0
        while True:
            q = buf.find(sync, p)
            if q < 0:  # no sync word: keep a last byte that may be its first half
                q = n - 1 if n > p and buf[n - 1] == sync0 else n
                if q > p:
                    self._skip(q - p)
                p = q
                break
            if q > p:
                self._skip(q - p)
                p = q
            if n - p < size:
                break
            values = unpack_from(buf, p + 2)
            if crc_hqx(buf[p + 2 : p + size - 2], CRC_INIT) != values[-1]:
                self._checksum_errors += 1
                self._bytes_discarded += 1
                self._in_junk = True
                p += 1
                continue
            rates = values[1:-1]
            if to_float:
                rates = tuple([v * scale for v in rates])
            append(make((values[0], rates, None, ())))
            self._in_junk = False
            p += size
        self._buf = buf[p:]
        return frames
