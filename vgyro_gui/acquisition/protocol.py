"""Wire formats of a gyro array: ASCII lines and binary frames, with incremental parsers.

Both formats are documented for device authors in ``docs/wire_formats.md``.

>>> fmt = format_from_name("ascii", checksum=True)
>>> parser = make_parser(fmt)
>>> parser.feed(fmt.encode(Frame(7, (0.5, -0.25, 0.125))))
[Frame(seq=7, rates=(0.5, -0.25, 0.125), device_t=None)]
>>> parser.stats.frames
1
"""

from __future__ import annotations

from typing import Any

from vgyro_gui.acquisition.protocol_ascii import AsciiFormat, AsciiParser, xor_checksum
from vgyro_gui.acquisition.protocol_binary import BinaryFormat, BinaryParser, crc16_ccitt
from vgyro_gui.acquisition.protocol_common import RATE_UNITS, Frame, Parser, ParserStats, SequenceCounter
from vgyro_gui.errors import DataError

__all__ = [
    "FORMATS",
    "RATE_UNITS",
    "AsciiFormat",
    "AsciiParser",
    "BinaryFormat",
    "BinaryParser",
    "Frame",
    "Parser",
    "ParserStats",
    "SequenceCounter",
    "WireFormat",
    "crc16_ccitt",
    "format_from_name",
    "make_parser",
    "xor_checksum",
]

WireFormat = AsciiFormat | BinaryFormat

#: format name -> its class
FORMATS: dict[str, type[AsciiFormat] | type[BinaryFormat]] = {"ascii": AsciiFormat, "binary": BinaryFormat}


def format_from_name(name: str, **options: Any) -> WireFormat:
    """The wire format called ``name`` ("ascii" or "binary"), made with ``options``.

    Raises
    ------
    DataError
        For an unknown name or option, or an option value the format rejects.
    """
    try:
        cls = FORMATS[name]
    except KeyError:
        raise DataError(f"unknown wire format {name!r} (choose {' or '.join(FORMATS)})") from None
    try:
        return cls(**options)
    except TypeError as exc:
        raise DataError(f"{name} format: {exc}") from None


def make_parser(fmt: WireFormat) -> Parser:
    """A new incremental parser for ``fmt``: ``parser.feed(data) -> list[Frame]``, ``parser.stats``."""
    return fmt.parser()
