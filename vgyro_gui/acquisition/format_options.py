"""The built-in wire formats' options (docs/wire_formats.md), one policy for the CLI and the GUI.

``vgyro record`` / ``vgyro serve-sim`` (``--gyros``, ``--units``, ``--columns``, ``--delimiter``,
``--time-units`` for ASCII; ``--encoding``, ``--scale`` for binary) and the Acquisition tab's
"Options…" dialog both build their format with :func:`build_format`, so the same options give the
same frames. Options are named as the CLI's (``time_units`` is ``--time-units``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vgyro_gui.acquisition.protocol import WireFormat, format_from_name, format_from_spec
from vgyro_gui.errors import DataError

#: option -> (the format it belongs to, None for both; the format's keyword)
OPTIONS: dict[str, tuple[str | None, str]] = {
    "gyros": (None, "n_gyros"),
    "units": ("ascii", "units"),
    "columns": ("ascii", "columns"),
    "delimiter": ("ascii", "delimiter"),
    "time_units": ("ascii", "time_units"),
    "encoding": ("binary", "encoding"),
    "scale": ("binary", "scale"),
}


def option_flag(option: str) -> str:
    """The command-line spelling of ``option``: ``--time-units`` for ``time_units``."""
    return "--" + option.replace("_", "-")


def options_of(format_name: str) -> tuple[str, ...]:
    """The options of the built-in format ``format_name`` ("ascii" or "binary"), in order."""
    return tuple(k for k, (owner, _) in OPTIONS.items() if owner in (None, format_name))


def build_format(
    format_name: str,
    options: Mapping[str, Any] | None = None,
    frame_spec: str | None = None,
    extra: Mapping[str, Any] | None = None,
) -> WireFormat:
    """The wire format ``format_name`` with ``options`` (None values are left at the default), or
    the description ``frame_spec`` (which takes no option).

    Parameters
    ----------
    format_name : str
        "ascii" or "binary".
    options : mapping, optional
        Option (a key of :data:`OPTIONS`) -> value.
    frame_spec : str, optional
        A frame description file (TOML or JSON) instead of the built-in format.
    extra : mapping, optional
        More keywords for the format, used when true (``checksum``: ASCII ``*hh``).

    Raises
    ------
    DataError
        An option that does not belong to the format (named as on the command line), or a bad
        value or description file.
    """
    given = {k: v for k, v in (options or {}).items() if v is not None}
    extra = {k: v for k, v in (extra or {}).items() if v}
    if frame_spec:
        if given or extra:
            names = ", ".join(option_flag(k) for k in [*given, *extra])
            raise DataError(f"{names}: not for --frame-spec (the description says how frames look)")
        return format_from_spec(frame_spec)
    keywords: dict[str, Any] = dict(extra)
    for option, value in given.items():
        if option not in OPTIONS:
            raise DataError(f"{option_flag(option)}: not an option of the built-in formats")
        owner, keyword = OPTIONS[option]
        if owner not in (None, format_name):
            raise DataError(f"{option_flag(option)} is an option of the {owner} format, not {format_name}")
        keywords[keyword] = value
    if format_name == "binary" and keywords.pop("checksum", False):
        raise DataError("--checksum is for the ascii format (binary frames always carry a CRC-16)")
    return format_from_name(format_name, **keywords)
