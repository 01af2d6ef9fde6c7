"""Wire formats of a gyro array: ASCII lines, binary frames and frame descriptions, with incremental
parsers.

The built-in formats and the description files are documented for device authors in
``docs/wire_formats.md``. Each built-in format is also a description (:func:`builtin_description`).

>>> fmt = format_from_name("ascii", checksum=True)
>>> parser = make_parser(fmt)
>>> parser.feed(fmt.encode(Frame(7, (0.5, -0.25, 0.125))))
[Frame(seq=7, rates=(0.5, -0.25, 0.125), device_t=None, aux=())]
>>> parser.stats.frames
1
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vgyro_gui.acquisition.frame_spec import FrameSpec, load_frame_spec, parse_frame_spec
from vgyro_gui.acquisition.protocol_ascii import TIME_UNITS, AsciiFormat, AsciiParser, xor_checksum
from vgyro_gui.acquisition.protocol_binary import BinaryFormat, BinaryParser, crc16_ccitt
from vgyro_gui.acquisition.protocol_common import RATE_UNITS, Frame, Parser, ParserStats, SequenceCounter
from vgyro_gui.acquisition.protocol_spec import SpecBinaryParser, SpecFormat
from vgyro_gui.errors import DataError

__all__ = [
    "FORMATS",
    "RATE_UNITS",
    "AsciiFormat",
    "AsciiParser",
    "BinaryFormat",
    "BinaryParser",
    "Frame",
    "FrameSpec",
    "Parser",
    "ParserStats",
    "SequenceCounter",
    "SpecBinaryParser",
    "SpecFormat",
    "WireFormat",
    "builtin_description",
    "crc16_ccitt",
    "format_from_name",
    "format_from_spec",
    "gyro_names",
    "load_frame_spec",
    "make_parser",
    "parse_frame_spec",
    "xor_checksum",
]

WireFormat = AsciiFormat | BinaryFormat | SpecFormat

#: format name -> its class
FORMATS: dict[str, type[AsciiFormat] | type[BinaryFormat]] = {"ascii": AsciiFormat, "binary": BinaryFormat}


def format_from_name(name: str, **options: Any) -> AsciiFormat | BinaryFormat:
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


def format_from_spec(path: str | Path) -> SpecFormat:
    """The wire format described by the TOML or JSON file ``path`` (DataError naming file and key)."""
    return SpecFormat(load_frame_spec(path))


def make_parser(fmt: WireFormat) -> Parser:
    """A new incremental parser for ``fmt``: ``parser.feed(data) -> list[Frame]``, ``parser.stats``."""
    return fmt.parser()


def gyro_names(fmt: WireFormat) -> tuple[str, ...]:
    """The recording's gyro column names for ``fmt``: a description's, else gyro1..gyroN."""
    names = getattr(fmt, "gyro_names", None)
    return tuple(names) if names else tuple(f"gyro{i + 1}" for i in range(fmt.n_gyros))


def builtin_description(fmt: AsciiFormat | BinaryFormat) -> dict[str, Any]:
    """The frame description (as TOML would give it) of a built-in format with its options.

    ``SpecFormat(parse_frame_spec(builtin_description(fmt), ...))`` reads the same frames, with the
    same counters, as ``fmt`` itself (tests/acquisition/test_frame_spec_builtin.py).
    """
    if isinstance(fmt, BinaryFormat):
        size = fmt.frame_size
        return {
            "name": "binary", "kind": "binary", "header": fmt.sync.hex(" "), "byte_order": "little",
            "fields": [
                {"name": "seq", "type": "uint16", "role": "seq"},
                {"repeat": fmt.n_gyros,
                 "fields": [{"name": "gyro{i}", "type": fmt.encoding, "role": "gyro", "scale": fmt.scale}]},
                {"name": "crc", "type": "uint16", "role": "checksum", "algorithm": "crc-16/ccitt-false",
                 "over": [2, size - 3]},
            ],
        }  # fmt: skip
    fields: list[dict[str, Any]] = []
    for column in fmt.columns:
        if column == "seq":
            fields.append({"name": "seq", "role": "seq", "wrap": fmt.seq_modulus})
        elif column == "t":
            fields.append({"name": "t", "role": "time", "tick_hz": 1.0 / TIME_UNITS[fmt.time_units]})
        elif column is None:
            fields.append({"role": "ignore"})
        else:
            fields.append({"name": f"gyro{column[1:]}", "role": "gyro", "units": fmt.units})
    return {
        "name": "ascii", "kind": "ascii", "delimiter": fmt.delimiter,
        "checksum": "*hh" if fmt.checksum else "none", "fields": fields,
    }  # fmt: skip
