"""The ASCII wire format: one line per frame, ``seq,g1,g2,g3`` (see docs/wire_formats.md).

Import from :mod:`vgyro_gui.acquisition.protocol`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import reduce

from vgyro_gui.acquisition.protocol_common import RATE_UNITS, Frame, Parser, TickUnwrapper
from vgyro_gui.errors import DataError

#: factors that convert a device timestamp to s
TIME_UNITS: dict[str, float] = {"s": 1.0, "ms": 1e-3, "us": 1e-6}

#: bytes a numeric field may contain: digits, sign, decimal point, exponent, spaces around it
NUMERIC_BYTES = b"0123456789+-.eE "
_HEX_BYTES = b"0123456789abcdefABCDEF"
#: columns that are other channels, not gyros (as the recorder and the loader name them)
AUX_PREFIXES = ("acc", "temp", "mag")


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
    scales : sequence of (column, factor, offset)
        Per gyro or other channel: recorded value = field * factor + offset (for a gyro this
        replaces ``units``). Other channels are columns named ``acc*``, ``temp*`` or ``mag*``.
    tick_hz : float or None
        Device time in ticks of this rate (replaces ``time_units``).
    time_wrap : int or None
        The device time wraps at this many ticks (or ``time_units``); it is unwrapped.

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
    scales: Sequence[tuple[str, float, float]] = ()
    tick_hz: float | None = None
    time_wrap: int | None = None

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
        aux = tuple(c for c in used if c.startswith(AUX_PREFIXES))
        expected = {"seq", *gyros, *aux} | ({"t"} if "t" in used else set())
        if sorted(used) != sorted(expected):
            raise DataError(
                f"ascii format: columns {columns} must name seq, {', '.join(gyros)}"
                " and optionally t and acc*/temp*/mag* channels, each once (None to skip a field)"
            )
        scales = tuple((str(c), float(k), float(o)) for c, k, o in self.scales)
        unknown = [c for c, _, _ in scales if c not in (*gyros, *aux)]
        if unknown:
            raise DataError(f"ascii format: scales name {unknown}, not a gyro or channel column")
        object.__setattr__(self, "columns", columns)
        object.__setattr__(self, "device_time", "t" in used)
        object.__setattr__(self, "scales", scales)

    @property
    def aux_columns(self) -> tuple[str, ...]:
        """The other channels' columns (acc*, temp*, mag*), in line order."""
        return tuple(c for c in self.columns if c is not None and c.startswith(AUX_PREFIXES))

    def scale_of(self, column: str) -> tuple[float, float]:
        """(factor, offset) of a gyro or channel column: recorded value = field * factor + offset."""
        for name, factor, offset in self.scales:
            if name == column:
                return factor, offset
        return (self.rate_factor, 0.0) if column.startswith("g") else (1.0, 0.0)

    @property
    def time_factor(self) -> float:
        """s per unit of the device time field."""
        return 1.0 / self.tick_hz if self.tick_hz else TIME_UNITS[self.time_units]

    @property
    def rate_factor(self) -> float:
        """deg/s per device rate unit."""
        return RATE_UNITS[self.units]

    def encode(self, frame: Frame) -> bytes:
        """The line for ``frame`` (rates in deg/s), ending in ``\\r\\n``; ignored fields are ``0``
        (and other channels too when the frame carries none)."""
        number = repr if self.precision is None else f"{{:.{self.precision}f}}".format
        values: dict[str | None, str] = {"seq": str(frame.seq % self.seq_modulus), None: "0"}
        channels = [*(f"g{i + 1}" for i in range(self.n_gyros)), *self.aux_columns]
        readings = [*frame.rates, *(frame.aux or [0.0] * len(self.aux_columns))]
        for column, value in zip(channels, readings):
            factor, offset = self.scale_of(column)
            values[column] = number((float(value) - offset) / factor)
        if self.device_time:
            if frame.device_t is None:
                raise ValueError("ascii format with device_time: the frame has no device_t")
            ticks = float(frame.device_t) / self.time_factor
            values["t"] = number(ticks % self.time_wrap if self.time_wrap else ticks)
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
        gyro_names = [f"g{i + 1}" for i in range(fmt.n_gyros)]
        self._gyros = _getter(tuple(columns.index(g) for g in gyro_names))
        factors = [fmt.scale_of(g) for g in gyro_names]
        self._k = factors[0][0] if all(f == (factors[0][0], 0.0) for f in factors) else None
        self._factors = tuple(f for f, _ in factors)
        self._offsets = tuple(o for _, o in factors)
        self._aux = tuple((columns.index(c), *fmt.scale_of(c)) for c in fmt.aux_columns)
        self._clock = TickUnwrapper(fmt.time_wrap)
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

    def resync(self) -> None:  # the next bytes may be a line's end: skipped up to its newline
        self._bytes_discarded += len(self._tail)
        self._tail = b""
        self._skipping = True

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
        k, factors, offsets, aux_plan = self._k, self._factors, self._offsets, self._aux
        tk = self.fmt.time_factor
        wraps = self.fmt.time_wrap is not None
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
                t = None if t_at is None else float(fields[t_at])
                aux = tuple([float(fields[i]) * f + o for i, f, o in aux_plan]) if aux_plan else ()
            except ValueError:
                bad += 1
                discarded += len(line) + 1
                continue
            if (
                not all(map(isfinite, rates))
                or (t is not None and not isfinite(t))
                or (aux and not all(map(isfinite, aux)))
            ):
                bad += 1
                discarded += len(line) + 1
                continue
            if k is None:
                rates = tuple([r * f + o for r, f, o in zip(rates, factors, offsets)])
            elif k != 1.0:
                rates = tuple([r * k for r in rates])
            if t is not None:
                t = (self._clock.unwrap(t) if wraps else t) * tk
            append(make((int(fields[seq_at]), rates, t, aux)))
        self._parse_errors += bad
        self._checksum_errors += bad_sum
        self._bytes_discarded += discarded
        return frames
