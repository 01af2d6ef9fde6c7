"""The ASCII wire format: one line per frame, ``seq,g1,g2,g3`` (see docs/wire_formats.md).

Import from :mod:`vgyro_gui.acquisition.protocol`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import reduce

from vgyro_gui.acquisition.protocol_common import RATE_UNITS, Frame, Parser
from vgyro_gui.errors import DataError

#: factors that convert a device timestamp to s
TIME_UNITS: dict[str, float] = {"s": 1.0, "ms": 1e-3, "us": 1e-6}

#: bytes a numeric field may contain: digits, sign, decimal point, exponent, spaces around it
NUMERIC_BYTES = b"0123456789+-.eE "
_HEX_BYTES = b"0123456789abcdefABCDEF"


def xor_checksum(body: bytes) -> int:
    """The NMEA-style checksum: the XOR of all bytes of ``body`` (0..255)."""
    return reduce(operator.xor, body, 0)


@dataclass(frozen=True)
class AsciiFormat:
    """Lines ``seq,g1,g2,g3`` ending in ``\\n`` (a ``\\r`` before it is ignored).

    Parameters
    ----------
    delimiter : str
        The field separator (one character).
    columns : sequence of str or None, or a delimited str
        What each field is: ``"seq"``, ``"t"`` (device time), ``"g1"`` .. ``"gN"``, or ``None`` / ``""``
        / ``"_"`` for a field to ignore. Default ``("seq", "g1", .., "gN")``, with ``"t"`` second when
        ``device_time``. A string is split on ``","``. When given, ``device_time`` follows from it.
    checksum : bool
        Lines end in ``*hh``: two hex digits, the XOR of every byte before the ``*``.
    device_time : bool
        The line carries the device's timestamp (in ``time_units``).
    units : str
        The device's rate units, one of ``RATE_UNITS`` ("deg/s", "rad/s", "deg/h"); frames are in deg/s.
    n_gyros : int
        Gyros per line.
    time_units : str
        Units of the device timestamp: "s", "ms" or "us".
    precision : int or None
        Digits after the decimal point when encoding; None writes the shortest exact form.
    seq_modulus : int
        The device's sequence counter wraps at this value.
    max_line : int
        Longer lines are junk (bytes, without the line end).

    Notes
    -----
    A line parses exactly when it has as many fields as ``columns``, every used field holds only the
    bytes of :data:`NUMERIC_BYTES`, the ``seq`` field is decimal digits (spaces around it allowed) and
    every other used field is a finite decimal number that Python's ``float`` reads (no ``nan``,
    ``inf`` or ``_``). Anything else is a parse error; blank lines are skipped without one.
    """

    delimiter: str = ","
    columns: Sequence[str | None] | str | None = None
    checksum: bool = False
    device_time: bool = False
    units: str = "deg/s"
    n_gyros: int = 3
    time_units: str = "s"
    precision: int | None = None
    seq_modulus: int = 65536
    max_line: int = 1024

    name = "ascii"

    def __post_init__(self) -> None:
        if len(self.delimiter) != 1 or self.delimiter in NUMERIC_BYTES.decode() + "*\r\n":
            raise DataError(f"ascii format: delimiter {self.delimiter!r} must be one non-numeric character")
        if self.units not in RATE_UNITS:
            raise DataError(f"ascii format: unknown units {self.units!r} (choose {', '.join(RATE_UNITS)})")
        if self.time_units not in TIME_UNITS:
            raise DataError(f"ascii format: unknown time units {self.time_units!r} (choose s, ms or us)")
        if self.n_gyros < 1:
            raise DataError(f"ascii format: n_gyros must be at least 1, not {self.n_gyros}")
        gyros = tuple(f"g{i + 1}" for i in range(self.n_gyros))
        if self.columns is None:
            columns: tuple[str | None, ...] = ("seq", "t", *gyros) if self.device_time else ("seq", *gyros)
        else:
            raw = self.columns.split(",") if isinstance(self.columns, str) else self.columns
            columns = tuple(None if c in (None, "", "_") else str(c).strip() for c in raw)
            if self.device_time and "t" not in columns:
                raise DataError(f"ascii format: device_time needs a 't' column in {columns}")
        used = [c for c in columns if c is not None]
        expected = {"seq", *gyros} | ({"t"} if "t" in used else set())
        if sorted(used) != sorted(expected):
            raise DataError(
                f"ascii format: columns {columns} must name seq, {', '.join(gyros)}"
                " and optionally t, each once (None to skip a field)"
            )
        object.__setattr__(self, "columns", columns)
        object.__setattr__(self, "device_time", "t" in used)

    @property
    def rate_factor(self) -> float:
        """deg/s per device rate unit."""
        return RATE_UNITS[self.units]

    def encode(self, frame: Frame) -> bytes:
        """The line for ``frame`` (rates in deg/s), ending in ``\\r\\n``; ignored fields are ``0``."""
        k = self.rate_factor
        number = repr if self.precision is None else f"{{:.{self.precision}f}}".format
        values: dict[str | None, str] = {"seq": str(frame.seq % self.seq_modulus), None: "0"}
        for i, rate in enumerate(frame.rates):
            values[f"g{i + 1}"] = number(float(rate) / k)
        if self.device_time:
            if frame.device_t is None:
                raise ValueError("ascii format with device_time: the frame has no device_t")
            values["t"] = number(float(frame.device_t) / TIME_UNITS[self.time_units])
        body = self.delimiter.join(values[c] for c in self.columns).encode("ascii")
        if self.checksum:
            body += b"*%02X" % xor_checksum(body)
        return body + b"\r\n"

    def parser(self) -> AsciiParser:
        """A new incremental parser for this format."""
        return AsciiParser(self)


def _getter(indices: tuple[int, ...]) -> Callable[[list[bytes]], tuple[bytes, ...]]:
    """``fields -> tuple(fields[i] for i in indices)``, fast."""
    if len(indices) == 1:
        (i,) = indices
        return lambda fields: (fields[i],)
    return operator.itemgetter(*indices)


class AsciiParser(Parser):
    """Incremental parser of :class:`AsciiFormat` lines; see :class:`Parser`."""

    def __init__(self, fmt: AsciiFormat) -> None:
        super().__init__(fmt.seq_modulus)
        self.fmt = fmt
        columns = tuple(fmt.columns)
        self._n_fields = len(columns)
        self._seq_at = columns.index("seq")
        self._t_at = columns.index("t") if fmt.device_time else None
        self._gyros = _getter(tuple(columns.index(f"g{i + 1}") for i in range(fmt.n_gyros)))
        self._used = tuple(i for i, c in enumerate(columns) if c is not None)
        self._delim = fmt.delimiter.encode("ascii")
        # with no ignored field, one translate over the whole line checks every field's bytes
        self._whole_line = len(self._used) == self._n_fields
        self._numeric_delim = NUMERIC_BYTES + self._delim
        self._tail = b""
        self._skipping = False  # inside an over-long line: discard up to the next newline

    @property
    def pending(self) -> int:
        return len(self._tail)

    def _parse(self, data: bytes) -> list[Frame]:
        if self._skipping:
            end = data.find(b"\n")
            if end < 0:
                self._bytes_discarded += len(data)
                return []
            self._bytes_discarded += end + 1
            self._skipping = False
            data = data[end + 1 :]
        buf = self._tail + data if self._tail else data
        lines = buf.split(b"\n")
        tail = lines.pop()
        if len(tail) > self.fmt.max_line:
            self._bytes_discarded += len(tail)
            self._parse_errors += 1
            self._skipping = True
            tail = b""
        self._tail = tail
        return self._parse_lines(lines) if lines else []

    def _parse_lines(self, lines: list[bytes]) -> list[Frame]:
        """Frames from complete lines (without their ``\\n``); counts the rest."""
        frames: list[Frame] = []
        append = frames.append
        make = Frame._make
        checksum = self.fmt.checksum
        max_line = self.fmt.max_line
        k = self.fmt.rate_factor
        tk = TIME_UNITS[self.fmt.time_units]
        delim, n_fields, seq_at, t_at = self._delim, self._n_fields, self._seq_at, self._t_at
        gyros, used, whole_line, numeric_delim = (
            self._gyros,
            self._used,
            self._whole_line,
            self._numeric_delim,
        )
        isfinite = math.isfinite
        bad = bad_sum = discarded = 0
        for line in lines:
            if len(line) > max_line:
                bad += 1
                discarded += len(line) + 1
                continue
            body = line[:-1] if line.endswith(b"\r") else line
            if not body:
                discarded += len(line) + 1
                continue
            if checksum:
                body, star, hh = body.rpartition(b"*")
                if not star or len(hh) != 2 or hh.translate(None, _HEX_BYTES):
                    bad += 1
                    discarded += len(line) + 1
                    continue
                if reduce(operator.xor, body, 0) != int(hh, 16):
                    bad_sum += 1
                    discarded += len(line) + 1
                    continue
            fields = body.split(delim)
            if (
                len(fields) != n_fields
                or (
                    body.translate(None, numeric_delim)
                    if whole_line
                    else any(fields[i].translate(None, NUMERIC_BYTES) for i in used)
                )
                or not fields[seq_at].strip().isdigit()
            ):
                bad += 1
                discarded += len(line) + 1
                continue
            try:
                rates = tuple(map(float, gyros(fields)))
                t = None if t_at is None else float(fields[t_at]) * tk
            except ValueError:
                bad += 1
                discarded += len(line) + 1
                continue
            if not all(map(isfinite, rates)) or (t is not None and not isfinite(t)):
                bad += 1
                discarded += len(line) + 1
                continue
            if k != 1.0:
                rates = tuple([r * k for r in rates])
            append(make((int(fields[seq_at]), rates, t)))
        self._parse_errors += bad
        self._checksum_errors += bad_sum
        self._bytes_discarded += discarded
        return frames
