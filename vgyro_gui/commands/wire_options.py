"""The wire-format options shared by ``vgyro record`` and ``vgyro serve-sim``.

``--format ascii|binary`` with its options (``--gyros``, ``--units``, ``--columns``, ``--delimiter``,
``--time-units`` for ASCII; ``--encoding``, ``--scale`` for binary), or ``--frame-spec FILE``: a
frame description (TOML or JSON, see docs/wire_formats.md) instead of a built-in format.
"""

from __future__ import annotations

import argparse
from typing import Any

from vgyro_gui.acquisition.format_options import OPTIONS, build_format
from vgyro_gui.acquisition.protocol import FORMATS, RATE_UNITS, WireFormat
from vgyro_gui.acquisition.protocol_ascii import TIME_UNITS
from vgyro_gui.acquisition.protocol_binary import ENCODINGS
from vgyro_gui.acquisition.serial_source import LinkDiagnosis


def add_format_options(p: argparse.ArgumentParser) -> None:
    """Add ``--format``, its options and ``--frame-spec`` to the subcommand ``p``."""
    p.add_argument(
        "--format", choices=sorted(FORMATS), default="ascii", help="built-in wire format (default ascii)"
    )
    p.add_argument(
        "--frame-spec", metavar="FILE", help="read/write the stream a frame description (TOML/JSON) gives"
    )
    group = p.add_argument_group("built-in format options (docs/wire_formats.md)")
    group.add_argument("--gyros", type=int, metavar="N", help="gyros per frame (default 3)")
    group.add_argument("--units", choices=tuple(RATE_UNITS), help="ascii: the device's rate units")
    group.add_argument(
        "--columns", metavar="LIST", help="ascii: what each field is, e.g. seq,t,g1,g2,g3 or seq,_,g1"
    )
    group.add_argument("--delimiter", metavar="C", help="ascii: the field separator (default ,)")
    group.add_argument("--time-units", choices=tuple(TIME_UNITS), help="ascii: units of a t column")
    group.add_argument("--encoding", choices=tuple(ENCODINGS), help="binary: how rates are sent")
    group.add_argument("--scale", type=float, help="binary: deg/s per LSB of int16/int32 rates")


def format_from_args(args: argparse.Namespace, **extra: Any) -> WireFormat:
    """The wire format the options ask for (``extra``: more keywords, e.g. ``checksum``); see
    :func:`~vgyro_gui.acquisition.format_options.build_format` (the GUI's policy too).

    Raises
    ------
    DataError
        An option that does not belong to the chosen format, or a bad description file.
    """
    given = {dest: getattr(args, dest, None) for dest in OPTIONS}
    return build_format(args.format, given, args.frame_spec, extra)


def format_options_of(args: argparse.Namespace) -> tuple[tuple[str, Any], ...]:
    """The built-in format options given on the command line, as ``SourceChoice.format_options``."""
    return tuple((dest, getattr(args, dest)) for dest in OPTIONS if getattr(args, dest, None) is not None)


def nominal_rate(rate_hz: float | None, fmt: WireFormat) -> float:
    """``--rate`` if given, else the description's ``rate_hz``, else 100 Hz."""
    if rate_hz is not None:
        return rate_hz
    spec = getattr(fmt, "spec", None)
    return spec.rate_hz if spec is not None and spec.rate_hz else 100.0


def describe_link(diagnosis: LinkDiagnosis) -> str:
    """``"4,096 bytes received, 0 % of them in valid frames"``, for a "no frame" message."""
    share = diagnosis.parsed_share
    if not diagnosis.bytes_received:
        return "no bytes received at all"
    tail = "" if share is None else f", {100 * share:.0f} % of them in valid frames"
    return f"{diagnosis.bytes_received:,} bytes received{tail}"
