"""Wire formats made from frame descriptions (:mod:`vgyro_gui.acquisition.frame_spec`).

:class:`SpecFormat` reads and writes the stream a :class:`FrameSpec` describes. An ASCII
description becomes an :class:`~vgyro_gui.acquisition.protocol_ascii.AsciiFormat` (same parser);
a binary one is read by :class:`SpecBinaryParser`, which checks whole runs of back-to-back frames
with numpy at once and falls back to a byte-by-byte search only where the stream is damaged.
Import from :mod:`vgyro_gui.acquisition.protocol`.
"""

from __future__ import annotations

import struct
from itertools import repeat
from pathlib import Path

import numpy as np

from vgyro_gui.acquisition.checksums import CHECKSUMS
from vgyro_gui.acquisition.frame_spec import TYPES, FieldSpec, FrameSpec, load_frame_spec
from vgyro_gui.acquisition.protocol_ascii import AsciiFormat
from vgyro_gui.acquisition.protocol_common import Frame, Parser, ResyncParser, TickUnwrapper
from vgyro_gui.errors import DataError

#: frames checked at once by the fast path at first (the run doubles while it stays intact)
FIRST_RUN = 16
#: counter modulus when a frame has no counter (frames are numbered as they come)
NO_COUNTER_MODULUS = 2**32


class SpecFormat:
    """The wire format of a frame description.

    Parameters
    ----------
    spec : FrameSpec
        The checked description.

    Attributes
    ----------
    name : str
        ``"spec:"`` and the description's name (what a recording's sidecar stores).
    n_gyros, seq_modulus : int
        As for the built-in formats.
    gyro_names, aux_names : tuple of str
        Column names of the gyro and other channels, in frame order.
    ascii : AsciiFormat or None
        The equivalent ASCII format, for an ASCII description.
    """

    def __init__(self, spec: FrameSpec) -> None:
        self.spec = spec
        self.name = f"spec:{spec.name}"
        self.n_gyros = len(spec.gyros)
        self.gyro_names = tuple(f.name for f in spec.gyros)
        self.aux_names = tuple(f.name for f in spec.aux)
        seq = spec.seq
        self.seq_modulus = seq.wrap if seq is not None and seq.wrap else NO_COUNTER_MODULUS
        self.ascii = _ascii_format(spec) if spec.kind == "ascii" else None

    @classmethod
    def from_file(cls, path: str | Path) -> SpecFormat:
        """The format described by the file ``path`` (DataError naming the file and key)."""
        return cls(load_frame_spec(path))

    @property
    def frame_size(self) -> int:
        """Binary: bytes per frame."""
        return self.spec.size

    def __repr__(self) -> str:
        return f"SpecFormat({self.spec.name!r} from {self.spec.source})"

    def parser(self) -> Parser:
        """A new incremental parser of this stream."""
        if self.ascii is not None:
            return self.ascii.parser()
        return SpecBinaryParser(self.spec)

    def encode(self, frame: Frame) -> bytes:
        """The frame's bytes (what a device following the description sends).

        Integers are rounded and saturate at their type's range; other channels the frame does
        not carry are sent as 0 (before their offset); constants as their ``value``.
        """
        if self.ascii is not None:
            return self.ascii.encode(frame)
        spec = self.spec
        values = {f.name: _raw(f, r) for f, r in zip(spec.gyros, frame.rates)}
        values.update((f.name, _raw(f, a)) for f, a in zip(spec.aux, frame.aux or [None] * len(spec.aux)))
        out = bytearray(spec.header)
        for field in spec.fields:
            if field.role == "seq":
                value: float | int = frame.seq % field.wrap if field.wrap else frame.seq
            elif field.role == "time":
                ticks = round((frame.device_t or 0.0) * (field.tick_hz or 1.0))
                value = ticks % field.wrap if field.wrap else ticks
            elif field.role == "ignore":
                value = field.value
            else:
                value = values.get(field.name, 0)
            out += _pack(field, value)
        checksum = spec.checksum
        if checksum is not None:
            field = next(f for f in spec.fields if f.name == checksum.field)
            value = CHECKSUMS[checksum.algorithm].one(bytes(out[checksum.first : checksum.last + 1]))
            out[field.at : field.at + field.size] = _pack(field, value)
        return bytes(out)


_STRUCT = {"int8": "b", "uint8": "B", "int16": "h", "uint16": "H", "int32": "i", "uint32": "I",
           "float32": "f", "float64": "d"}  # fmt: skip


def _raw(field: FieldSpec, value: float | None) -> float:
    """The raw field value for a reading in recorded units."""
    return 0.0 if value is None else (float(value) - field.offset) / field.factor


def _pack(field: FieldSpec, value: float) -> bytes:
    if TYPES[field.type][2]:
        bits = 8 * field.size
        lo, hi = (
            (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1) if field.type.startswith("int") else (0, 2**bits - 1)
        )
        value = min(max(round(value), lo), hi)
    return struct.pack(field.byte_order + _STRUCT[field.type], value)


def _ascii_format(spec: FrameSpec) -> AsciiFormat:
    """The AsciiFormat that reads ``spec``'s lines: gyros become g1..gN, channels keep their names."""
    columns: list[str | None] = []
    scales: list[tuple[str, float, float]] = []
    gyro = 0
    for field in spec.fields:
        if field.role == "gyro":
            gyro += 1
            columns.append(f"g{gyro}")
            scales.append((f"g{gyro}", field.factor, field.offset))
        elif field.role in ("acc", "temp", "mag"):
            columns.append(field.name)
            scales.append((field.name, field.factor, field.offset))
        elif field.role in ("seq", "time"):
            columns.append("seq" if field.role == "seq" else "t")
        else:
            columns.append(None)
    seq, time = spec.seq, spec.time
    if seq is None:
        raise DataError(f'{spec.source}: fields: an ASCII line needs a field with role = "seq"')
    return AsciiFormat(
        delimiter=spec.delimiter, columns=columns, checksum=spec.star_checksum, n_gyros=gyro,
        seq_modulus=seq.wrap or 65536, scales=scales,
        tick_hz=None if time is None else time.tick_hz, time_wrap=None if time is None else time.wrap,
    )  # fmt: skip


class SpecBinaryParser(ResyncParser):
    """Incremental parser of a binary :class:`FrameSpec`; see :class:`Parser`.

    Resynchronisation as for the built-in binary format: bytes that do not start the header are
    skipped (each run of them is one parse error); at a header the parser waits for a whole frame
    and checks the checksum; on a mismatch it counts a checksum error, skips one byte and searches
    again. From an intact frame it checks the frames that follow back to back in runs of
    ``FIRST_RUN``, doubling, with numpy; the result is the same as checking one frame at a time.
    """

    def __init__(self, spec: FrameSpec) -> None:
        seq = spec.seq
        super().__init__(seq.wrap if seq is not None and seq.wrap else NO_COUNTER_MODULUS)
        self.spec = spec
        self._channels = _Gather(spec.gyros + spec.aux)
        self._n_gyros = len(spec.gyros)
        self._seq = None if seq is None else (_Gather((seq,)), seq.wrap)
        time = spec.time
        self._time = None if time is None else (_Gather((time,)), time.tick_hz or 1.0)
        self._clock = TickUnwrapper(None if time is None else time.wrap)
        self._numbered = 0  # frames numbered so far when the frame has no counter
        checksum = spec.checksum
        if checksum is None:
            self._sum = None
        else:
            field = next(f for f in spec.fields if f.name == checksum.field)
            rows_sum = CHECKSUMS[checksum.algorithm].rows
            self._sum = (rows_sum, checksum.first, checksum.last + 1, _Gather((field,), raw=True))
        self._header = np.frombuffer(spec.header, dtype=np.uint8)

    def _intact(self, rows: np.ndarray) -> np.ndarray:
        """Which candidate frames (uint8 rows) have the header and the checksum right."""
        header = self._header
        ok = rows[:, 0] == header[0] if len(header) == 1 else np.all(rows[:, : len(header)] == header, axis=1)
        if self._sum is not None:
            rows_sum, first, stop, stored = self._sum
            ok &= rows_sum(rows[:, first:stop]) == stored(rows)[:, 0]
        return ok

    def _parse(self, data: bytes) -> list[Frame]:
        buf = self._buf + data if self._buf else data
        header, size = self.spec.header, self.spec.size
        n = len(buf)
        p = 0
        decoded: list[np.ndarray] = []
        run = FIRST_RUN
        while True:
            q = buf.find(header, p)
            if q < 0:  # keep a tail that may be the start of a header
                keep = next(
                    (k for k in range(min(len(header) - 1, n - p), 0, -1) if header.startswith(buf[n - k :])),
                    0,
                )
                if n - keep > p:
                    self._skip(n - keep - p)
                p = n - keep
                break
            if q > p:
                self._skip(q - p)
                p = q
            count = min(run, (n - p) // size)
            if count == 0:
                break
            rows = np.frombuffer(buf, dtype=np.uint8, count=count * size, offset=p).reshape(count, size)
            ok = self._intact(rows)
            good = count if ok.all() else int(np.argmin(ok))
            if good:
                decoded.append(rows[:good])
                self._in_junk = False
                p += good * size
                run = min(2 * run, 1 << 16)
            if good < count:
                run = FIRST_RUN
                if rows[good, : len(header)].tobytes() == header:  # a header with a bad checksum
                    self._checksum_errors += 1
                    self._bytes_discarded += 1
                    self._in_junk = True
                    p += 1
        self._buf = buf[p:]
        if not decoded:
            return []
        return self._frames_of(decoded[0] if len(decoded) == 1 else np.concatenate(decoded))

    def _frames_of(self, rows: np.ndarray) -> list[Frame]:
        """Frames from the intact frames' bytes: channels scaled, counter and clock unwrapped."""
        k = len(rows)
        if self._seq is not None:
            gather, wrap = self._seq
            seqs = gather(rows)[:, 0].astype(np.int64)
            seqs = (seqs % wrap if wrap else seqs).tolist()
        else:
            seqs = [(self._numbered + i) % NO_COUNTER_MODULUS for i in range(k)]
            self._numbered += k
        if self._time is not None:
            gather, tick_hz = self._time
            ticks = self._clock.unwrap_many(gather(rows)[:, 0].astype(np.int64))
            device_t = (ticks / tick_hz).tolist()
        else:
            device_t = [None] * k
        channels = self._channels(rows)
        n = self._n_gyros
        rates = map(tuple, channels[:, :n].tolist())
        aux = map(tuple, channels[:, n:].tolist()) if channels.shape[1] > n else [()] * k
        # tuple.__new__ is Frame._make without its length check (every row has the four fields)
        return list(map(tuple.__new__, repeat(Frame, k), zip(seqs, rates, device_t, aux)))


class _Gather:
    """Reads a set of fields out of rows of frame bytes at once: one fancy index per field type.

    ``gather(rows)`` is ``(k, len(fields))``: scaled channel values (float), or the raw values
    (``raw=True``, as int64/float). Fields of one type (e.g. 48 big-endian int16) cost one gather.
    """

    def __init__(self, fields: tuple[FieldSpec, ...], raw: bool = False) -> None:
        self.width = len(fields)
        self.raw = raw
        groups: dict[str, list[int]] = {}
        for j, field in enumerate(fields):
            groups.setdefault(field.dtype, []).append(j)
        self._groups = []
        for dtype, columns in groups.items():
            itemsize = np.dtype(dtype).itemsize
            index = np.array([fields[j].at + b for j in columns for b in range(itemsize)], dtype=np.intp)
            factors = np.array([fields[j].factor for j in columns])
            offsets = np.array([fields[j].offset for j in columns])
            self._groups.append((np.dtype(dtype), index, np.array(columns), factors, offsets))

    def __call__(self, rows: np.ndarray) -> np.ndarray:
        if len(self._groups) == 1:  # one type (the usual case): no assembly
            dtype, index, _, factors, offsets = self._groups[0]
            values = rows.take(index, axis=1).view(dtype)
            if self.raw:
                return values
            with np.errstate(all="ignore"):
                return values * factors + offsets
        out = np.empty((len(rows), self.width))
        with np.errstate(all="ignore"):  # float fields may hold inf or NaN: passed on as sent
            for dtype, index, columns, factors, offsets in self._groups:
                values = rows.take(index, axis=1).view(dtype)
                out[:, columns] = values if self.raw else values * factors + offsets
        return out
