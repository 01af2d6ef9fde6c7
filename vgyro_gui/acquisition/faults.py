"""Damage for the simulated device: junk bytes between frames and corrupted frames.

Both are detectable by the parsers of :mod:`vgyro_gui.acquisition.protocol`, so that a reader's
accounting can be checked exactly: junk never hides an intact frame, and a corrupted frame never
parses (a flipped byte breaks the binary CRC-16 or the ASCII ``*hh`` checksum; in plain ASCII the
byte is replaced by one that no number may contain).
"""

from __future__ import annotations

import random

from vgyro_gui.acquisition.protocol import AsciiFormat, SpecFormat, WireFormat
from vgyro_gui.acquisition.protocol_ascii import NUMERIC_BYTES

#: mean length of a junk run, bytes (ASCII runs end in a newline, which counts)
MEAN_JUNK_RUN = 16


class FaultInjector:
    """Makes junk runs and corrupted frames for ``fmt`` with its own random numbers.

    Parameters
    ----------
    fmt : AsciiFormat or BinaryFormat
        The wire format of the frames.
    garbage : float
        Fraction of the byte stream that is junk, in [0, 1).
    rng : random.Random
        The source of randomness (seeded by the caller).
    """

    def __init__(self, fmt: WireFormat, garbage: float, rng: random.Random) -> None:
        self.fmt = fmt
        self.rng = rng
        self._junk_ratio = garbage / (1.0 - garbage)  # junk bytes per frame byte
        ascii_fmt = fmt.ascii if isinstance(fmt, SpecFormat) else fmt
        self._ascii = ascii_fmt if isinstance(ascii_fmt, AsciiFormat) else None
        if self._ascii is not None:
            forbidden = set(NUMERIC_BYTES + self._ascii.delimiter.encode("ascii") + b"*\r\n")
            self._junk_alphabet = bytes(b for b in range(256) if b not in forbidden)
            self._used_columns = [i for i, c in enumerate(self._ascii.columns) if c is not None]
        self._checked = _checked_bytes(fmt)

    @property
    def can_corrupt(self) -> bool:
        """Whether a damaged frame is always detectable (not for a binary description without checksum)."""
        return self._checked is not None

    def junk_before(self, frame_bytes: int) -> bytes:
        """A junk run to send before a frame of ``frame_bytes`` bytes (often empty).

        Runs are rare and 1 to ``2 * MEAN_JUNK_RUN - 1`` bytes long when the junk fraction is low,
        and longer when it is high, so that junk is the ``garbage`` fraction of the stream on average.
        ASCII junk has no digit, sign, delimiter or ``*`` and ends in ``\\n``: a junk line never
        parses and never swallows the next frame.
        """
        expected = frame_bytes * self._junk_ratio
        if expected <= 0.0:
            return b""
        mean = max(float(MEAN_JUNK_RUN), expected)
        if self.rng.random() >= expected / mean:
            return b""
        length = self.rng.randint(2 if self._ascii else 1, max(2, round(2 * mean - 1)))
        if self._ascii:
            return bytes(self.rng.choices(self._junk_alphabet, k=length - 1)) + b"\n"
        return self.rng.randbytes(length)

    def corrupt(self, frame: bytes) -> bytes:
        """``frame`` with one byte changed so that the parser rejects it.

        Binary: a byte after the sync word (a description: a byte its checksum covers) is XORed
        with a random non-zero value (every checksum offered detects any single-byte error).
        ASCII: a byte of a used field becomes a junk byte (with ``*hh`` the
        checksum then fails; without it, the field is no longer a number).
        """
        data = bytearray(frame)
        rng = self.rng
        fmt = self._ascii
        if fmt is None:
            if self._checked is None:
                raise ValueError(f"{self.fmt!r}: without a checksum a damaged frame cannot be detected")
            first, stop = self._checked
            data[rng.randrange(first, stop)] ^= rng.randrange(1, 256)
            return bytes(data)
        body_end = data.index(b"*") if fmt.checksum else len(data.rstrip(b"\r\n"))
        delim = fmt.delimiter.encode("ascii")
        starts = [0]
        for i in range(body_end):
            if data[i] == delim[0]:
                starts.append(i + 1)
        ends = [s - 1 for s in starts[1:]] + [body_end]
        column = rng.choice(self._used_columns)
        data[rng.randrange(starts[column], ends[column])] = rng.choice(self._junk_alphabet)
        return bytes(data)


def _checked_bytes(fmt: WireFormat) -> tuple[int, int] | None:
    """Binary: the byte range whose damage the checksum detects (first, stop); None when none is."""
    if not isinstance(fmt, SpecFormat):
        return (2, fmt.frame_size) if not isinstance(fmt, AsciiFormat) else (0, 0)
    if fmt.ascii is not None:
        return (0, 0)
    checksum = fmt.spec.checksum
    return None if checksum is None else (checksum.first, checksum.last + 1)
