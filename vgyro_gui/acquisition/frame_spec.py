"""Frame descriptions: a small TOML or JSON file that says how a device's stream is laid out.

A description lists the fields of one frame in order (binary: type and byte order; ASCII: one
column each) and what each one is: a gyro channel (with its scale to deg/s), another channel
(accelerometer in m/s^2, temperature in degC, magnetometer in uT, each with a scale), the sequence
counter (its wrap), the device timestamp (its tick rate and wrap), the checksum (its algorithm and
the bytes it covers), a constant, or nothing. ``docs/wire_formats.md`` documents the keys; the
sample board's description is ``resources/frames/mimu4444.toml``.

:func:`load_frame_spec` reads a file; :func:`parse_frame_spec` checks a mapping. Any problem is a
:class:`~vgyro_gui.errors.DataError` naming the file and the key (``fields[3].type``).
:class:`~vgyro_gui.acquisition.protocol_spec.SpecFormat` turns a description into a wire format.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from vgyro_gui.acquisition.checksums import CHECKSUMS
from vgyro_gui.acquisition.protocol_common import RATE_UNITS
from vgyro_gui.assets import resource_path
from vgyro_gui.core.array.board import Board
from vgyro_gui.errors import DataError
from vgyro_gui.io.array_description import parse_imus
from vgyro_gui.io.channel_names import column_name_problem, gyro_name_problem
from vgyro_gui.io.column_roles import AUX_UNIT_FACTORS, rate_unit, split_name
from vgyro_gui.io.files import read_document

#: binary field types -> (numpy/struct code, bytes, integer)
TYPES: dict[str, tuple[str, int, bool]] = {
    "int8": ("i1", 1, True), "uint8": ("u1", 1, True),
    "int16": ("i2", 2, True), "uint16": ("u2", 2, True),
    "int32": ("i4", 4, True), "uint32": ("u4", 4, True),
    "float32": ("f4", 4, False), "float64": ("f8", 8, False),
}  # fmt: skip
BYTE_ORDERS = {"little": "<", "big": ">"}
#: channel roles -> the units their scale may be given in, as factors to the recorded unit
CHANNEL_UNITS: dict[str, dict[str, float]] = {"gyro": RATE_UNITS, **AUX_UNIT_FACTORS}
#: the other roles: the counter, the timestamp, the checksum, a constant, a field to skip
ROLES = (*CHANNEL_UNITS, "seq", "time", "checksum", "ignore")
AUX_ROLES = ("acc", "temp", "mag")
#: where the shipped descriptions are, among the bundled resources
SHIPPED_FOLDER = "frames"
#: the most fields a frame may have, ``repeat`` groups unrolled (a 64-IMU array with 9 channels each,
#: a counter and a time stamp has under 600); refused before the unrolling allocates them
MAX_FIELDS = 4096
#: the largest description file read, bytes (the shipped ones are under 5 kB)
MAX_BYTES = 1024 * 1024
_TOP_KEYS = {
    "name",
    "kind",
    "header",
    "byte_order",
    "size",
    "rate_hz",
    "delimiter",
    "checksum",
    "fields",
    "description",
    "imus",
}
_FIELD_KEYS = {"name", "type", "byte_order", "role", "scale", "units", "offset", "wrap", "tick_hz", "value",
               "algorithm", "over"}  # fmt: skip


@dataclass(frozen=True)
class FieldSpec:
    """One field of a frame.

    Attributes
    ----------
    name : str
        The field's name; for a channel, its column in a recording.
    role : str
        One of :data:`ROLES`.
    at : int
        Binary: byte offset in the frame. ASCII: column index.
    type : str
        Binary: a key of :data:`TYPES`; ASCII: ``"number"``.
    byte_order : str
        ``"<"`` or ``">"`` (binary).
    factor : float
        Channels: recorded units per raw count (scale times the unit's factor).
    offset : float
        Channels: added after scaling, in recorded units (a temperature sensor's zero).
    wrap : int or None
        Counter and timestamp: the raw value wraps from ``wrap - 1`` to 0.
    tick_hz : float or None
        Timestamp: ticks per second.
    value : float
        A constant written by the simulator (e.g. a payload-size byte); not checked when reading.
    """

    name: str
    role: str
    at: int
    type: str = "number"
    byte_order: str = "<"
    factor: float = 1.0
    offset: float = 0.0
    wrap: int | None = None
    tick_hz: float | None = None
    value: float = 0.0

    @property
    def size(self) -> int:
        """Bytes (binary fields)."""
        return TYPES[self.type][1] if self.type in TYPES else 0

    @property
    def dtype(self) -> str:
        """numpy dtype string, e.g. ``">i2"`` (binary fields)."""
        return self.byte_order + TYPES[self.type][0]


@dataclass(frozen=True)
class ChecksumSpec:
    """A binary frame's checksum: ``algorithm`` over bytes ``first..last`` (inclusive), kept in ``field``."""

    algorithm: str
    first: int
    last: int
    field: str


@dataclass(frozen=True)
class FrameSpec:
    """A checked frame description (see the module docstring).

    Attributes
    ----------
    name, kind : str
        What the device is called; ``"binary"`` or ``"ascii"``.
    source : str
        The file it came from (or ``"<built-in ...>"``), for messages.
    fields : tuple of FieldSpec
        In frame order.
    header : bytes
        Binary: the bytes every frame starts with (at least one, to resynchronise on).
    size : int
        Binary: bytes per frame.
    checksum : ChecksumSpec or None
        Binary: the checksum, if any.
    delimiter : str
        ASCII: the field separator.
    star_checksum : bool
        ASCII: lines end in ``*hh`` (XOR-8 of the bytes before ``*``).
    rate_hz : float or None
        The device's nominal frame rate, when the description gives it.
    imus : Board or None
        An array board's ``[[imus]]`` (:mod:`vgyro_gui.io.array_description`), when given.
    """

    name: str
    kind: str
    source: str
    fields: tuple[FieldSpec, ...]
    header: bytes = b""
    size: int = 0
    checksum: ChecksumSpec | None = None
    delimiter: str = ","
    star_checksum: bool = False
    rate_hz: float | None = None
    imus: Board | None = None

    def role(self, role: str) -> tuple[FieldSpec, ...]:
        """The fields with ``role``, in frame order."""
        return tuple(f for f in self.fields if f.role == role)

    @property
    def gyros(self) -> tuple[FieldSpec, ...]:
        """The gyro channels."""
        return self.role("gyro")

    @property
    def aux(self) -> tuple[FieldSpec, ...]:
        """The other channels (acc, temp, mag), in frame order."""
        return tuple(f for f in self.fields if f.role in AUX_ROLES)

    @property
    def seq(self) -> FieldSpec | None:
        """The sequence counter, if the frame has one."""
        found = self.role("seq")
        return found[0] if found else None

    @property
    def time(self) -> FieldSpec | None:
        """The device timestamp, if the frame has one."""
        found = self.role("time")
        return found[0] if found else None


def shipped_descriptions() -> list[Path]:
    """The frame descriptions shipped with vgyro (``resources/frames/*.toml``), by file name."""
    try:
        folder = resource_path(SHIPPED_FOLDER)
    except FileNotFoundError:
        return []
    return sorted(folder.glob("*.toml")) + sorted(folder.glob("*.json"))


def load_frame_spec(path: str | Path) -> FrameSpec:
    """Read and check the description in ``path`` (``.toml`` or ``.json``).

    Raises
    ------
    DataError
        The file cannot be read or parsed, or the description is malformed or inconsistent: the
        message names the file and the key.
    """
    path = Path(path)  # bounded: size, depth, values; a FIFO or a device refused (io.files)
    data = read_document(path, "frame description", max_bytes=MAX_BYTES, max_values=MAX_FIELDS * 16)
    return parse_frame_spec(data, str(path))


def parse_frame_spec(data: Any, source: str) -> FrameSpec:
    """Check the description ``data`` (a mapping as TOML or JSON gives it); ``source`` names it in errors."""
    ctx = _Context(source)
    if not isinstance(data, Mapping):
        raise ctx.error("", "a frame description is a table of keys (name, kind, fields...)")
    ctx.unknown_keys(data, _TOP_KEYS, "")
    kind = ctx.choice(data, "kind", ("binary", "ascii"), "", default="binary")
    name = str(data.get("name", Path(source).stem))
    rate = data.get("rate_hz")
    if rate is not None and not (_is_number(rate) and math.isfinite(rate) and rate > 0):
        raise ctx.error("rate_hz", f"{rate!r} is not a positive frame rate in Hz")
    entries = _expand(ctx, data.get("fields"), "fields")
    if kind == "binary":
        return _with_imus(_binary(ctx, data, name, entries, rate), data)
    return _with_imus(_ascii(ctx, data, name, entries, rate), data)


def _with_imus(spec: FrameSpec, data: Mapping[str, Any]) -> FrameSpec:
    """``spec`` with an array board's ``imus`` (:mod:`vgyro_gui.io.array_description` owns the key)."""
    if "imus" not in data:
        return spec
    gyros, accels = [f.name for f in spec.gyros], [f.name for f in spec.role("acc")]
    return replace(spec, imus=parse_imus(data["imus"], spec.source, gyros, accels))


class _Context:
    """Error messages that name the file and the key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, key: str, problem: str) -> DataError:
        message = f"{self.source}: {key + ': ' if key else ''}{problem}"
        return DataError(message.replace("\r", "\\r").replace("\n", "\\n"))  # one line, whatever the keys

    def unknown_keys(self, table: Mapping[str, Any], allowed: set[str], where: str) -> None:
        for key in table:
            if key not in allowed:
                raise self.error(
                    f"{where}{key}", f"unknown key (expected one of {', '.join(sorted(allowed))})"
                )

    def choice(
        self, table: Mapping[str, Any], key: str, options: tuple[str, ...], where: str, default: str
    ) -> str:
        value = table.get(key, default)
        if value not in options:
            raise self.error(f"{where}{key}", f"{value!r} is not one of {', '.join(options)}")
        return value


def _expand(ctx: _Context, entries: Any, key: str) -> list[tuple[str, Mapping[str, Any]]]:
    """The field tables in order, with ``repeat`` groups unrolled (``{i}`` in names: 1, 2, ...)."""
    if not isinstance(entries, list) or not entries:
        raise ctx.error(key, "a frame needs a non-empty list of fields")
    out: list[tuple[str, Mapping[str, Any]]] = []
    for i, entry in enumerate(entries):
        where = f"{key}[{i}]"
        if not isinstance(entry, Mapping):
            raise ctx.error(where, "each field is a table (name, type, role...)")
        if "repeat" in entry:
            ctx.unknown_keys(entry, {"repeat", "fields"}, f"{where}.")
            count = entry["repeat"]
            if not isinstance(count, int) or isinstance(count, bool) or not 1 <= count <= 1024:
                raise ctx.error(f"{where}.repeat", f"{count!r} is not a whole number of repeats in 1..1024")
            inner = _expand(ctx, entry.get("fields"), f"{where}.fields")
            if len(out) + count * len(inner) > MAX_FIELDS:  # before the unrolling allocates them
                raise ctx.error(
                    f"{where}.repeat", f"{count} x {len(inner)} fields: a frame has at most {MAX_FIELDS}"
                )
            for n in range(1, count + 1):
                for inner_where, field in inner:
                    name = str(field.get("name", ""))
                    out.append((inner_where, {**field, "name": name.replace("{i}", str(n))}))
        else:
            out.append((where, entry))
        if len(out) > MAX_FIELDS:
            raise ctx.error(where, f"more than {MAX_FIELDS} fields in a frame")
    return out


def _fields(
    ctx: _Context, entries: list[tuple[str, Mapping[str, Any]]], binary: bool, order: str
) -> list[FieldSpec]:
    fields: list[FieldSpec] = []
    names: set[str] = set()
    at = 0
    for where, entry in entries:
        ctx.unknown_keys(entry, _FIELD_KEYS, f"{where}.")
        role = ctx.choice(entry, "role", ROLES, f"{where}.", default="ignore")
        name = entry.get("name") or ("_" if role == "ignore" else None)
        if not isinstance(name, str) or not name.strip():
            raise ctx.error(f"{where}.name", "every field but an ignored one needs a name")
        name = name.strip()
        if role in CHANNEL_UNITS:
            name, entry = _unit_from_name(ctx, entry, where, role, name)
        if role in AUX_ROLES and not name.startswith(role):
            name = f"{role}_{name}"
        if role != "ignore":
            if (problem := column_name_problem(name)) is not None:
                raise ctx.error(f"{where}.name", f"{name!r}: {problem}")
            if name.lower() in names:
                raise ctx.error(
                    f"{where}.name", f"{name!r} names two fields (names are compared ignoring case)"
                )
            names.add(name.lower())
        if role == "gyro" and (problem := gyro_name_problem(name)) is not None:
            raise ctx.error(f"{where}.name", problem)
        if binary:
            ftype = ctx.choice(entry, "type", tuple(TYPES), f"{where}.", default="")
            byte_order = BYTE_ORDERS[
                ctx.choice(entry, "byte_order", tuple(BYTE_ORDERS), f"{where}.", default=order)
            ]
        else:
            if "type" in entry or "byte_order" in entry:
                raise ctx.error(f"{where}.type", "ASCII columns are decimal text: no type or byte order")
            ftype, byte_order = "number", "<"
        field = FieldSpec(name, role, at, ftype, byte_order, **_role_options(ctx, entry, where, role, ftype))
        fields.append(field)
        at += field.size if binary else 1
    return fields


def _unit_from_name(
    ctx: _Context, entry: Mapping[str, Any], where: str, role: str, name: str
) -> tuple[str, Mapping[str, Any]]:
    """A channel's name without the unit written into it (``acc_x [g]`` -> ``acc_x``), and its entry with
    that unit as ``units``: the values are converted once, as they are read, and recorded under a name
    that declares no other unit. A unit in the name that ``units`` contradicts, or that is none of the
    role's, is an error."""
    column = split_name(name)
    if column.unit is None:
        return name, entry
    known = {key.lower().replace(" ", ""): key for key in CHANNEL_UNITS[role]}
    spelled = rate_unit(column.unit) if role == "gyro" else column.unit
    unit = known.get(str(spelled).lower().replace(" ", "").replace("²", "^2"))
    if unit is None:
        raise ctx.error(
            f"{where}.name",
            f"{name!r} declares the unit {column.unit!r}, not one of {', '.join(CHANNEL_UNITS[role])} "
            "(give the name without it, and units = ...)",
        )
    if "units" in entry and entry["units"] != unit:
        raise ctx.error(f"{where}.units", f"{entry['units']!r}, but the name {name!r} says {unit!r}")
    bare = column.stem if column.stem != name else name[: len(column.base)]
    return bare, {**entry, "units": unit}


def _role_options(
    ctx: _Context, entry: Mapping[str, Any], where: str, role: str, ftype: str
) -> dict[str, Any]:
    integer = TYPES[ftype][2] if ftype in TYPES else None
    bits = 8 * TYPES[ftype][1] if ftype in TYPES else None
    allowed = {
        **dict.fromkeys(CHANNEL_UNITS, {"scale", "units", "offset"}),
        "seq": {"wrap"}, "time": {"wrap", "tick_hz"}, "checksum": {"algorithm", "over"}, "ignore": {"value"},
    }[role] | {"name", "type", "byte_order", "role"}  # fmt: skip
    for key in entry:
        if key not in allowed:
            raise ctx.error(f"{where}.{key}", f"not a key of a field with role = {role!r}")
    options: dict[str, Any] = {}
    if role in CHANNEL_UNITS:
        units = ctx.choice(
            entry, "units", tuple(CHANNEL_UNITS[role]), f"{where}.", default=next(iter(CHANNEL_UNITS[role]))
        )
        scale = _scale(ctx, entry.get("scale", 1.0), f"{where}.scale")
        offset = entry.get("offset", 0.0)
        if not (_is_number(offset) and math.isfinite(offset)):
            raise ctx.error(f"{where}.offset", f"{offset!r} is not a finite number")
        options.update(factor=scale * CHANNEL_UNITS[role][units], offset=float(offset))
    if role in ("seq", "time", "checksum") and integer is False:
        raise ctx.error(f"{where}.type", f"a {role} field must be an integer type, not {ftype}")
    if role in ("seq", "time"):
        unsigned_bits = bits if bits is not None and ftype.startswith("u") else None
        default = 65536 if bits is None and role == "seq" else None
        wrap = entry.get("wrap", default if unsigned_bits is None else 2**unsigned_bits)
        if wrap is not None:
            limit, low = 2**bits if bits else 2**63, 3 if role == "seq" else 2  # 2 values: no gap to see
            if not isinstance(wrap, int) or isinstance(wrap, bool) or not low <= wrap <= limit:
                raise ctx.error(f"{where}.wrap", f"{wrap!r} is not a whole number in {low}..{limit}")
        if role == "seq" and wrap is None:
            raise ctx.error(f"{where}.wrap", "a signed counter needs its wrap (e.g. 32768)")
        options["wrap"] = wrap
    if role == "time":
        tick = entry.get("tick_hz", 1.0)
        if not (_is_number(tick) and math.isfinite(tick) and tick > 0):
            raise ctx.error(f"{where}.tick_hz", f"{tick!r} is not a positive tick rate in Hz")
        options["tick_hz"] = float(tick)
    if role == "ignore" and "value" in entry:
        value = entry["value"]
        if not (_is_number(value) and math.isfinite(value)):
            raise ctx.error(f"{where}.value", f"{value!r} is not a finite number")
        options["value"] = float(value)
    return options


def _binary(
    ctx: _Context, data: Mapping[str, Any], name: str, entries: list, rate: float | None
) -> FrameSpec:
    header = data.get("header")
    try:
        header_bytes = bytes.fromhex(header) if isinstance(header, str) else b""
    except ValueError:
        header_bytes = b""
    if not header_bytes:
        raise ctx.error(
            "header",
            f'{header!r}: a binary frame needs its header bytes in hex (e.g. "A5 5A") to resynchronise on',
        )
    order = ctx.choice(data, "byte_order", tuple(BYTE_ORDERS), "", default="little")
    if "delimiter" in data or "checksum" in data:
        key = "delimiter" if "delimiter" in data else "checksum"
        raise ctx.error(key, 'an ASCII key; a binary frame\'s checksum is a field with role = "checksum"')
    fields = _fields(ctx, entries, True, order)
    fields = [f.__class__(**{**f.__dict__, "at": f.at + len(header_bytes)}) for f in fields]
    size = len(header_bytes) + sum(f.size for f in fields)
    declared = data.get("size", size)
    if not isinstance(declared, int) or isinstance(declared, bool) or declared < 1:
        raise ctx.error("size", f"{declared!r} is not a whole number of bytes")
    for (where, _), field in zip(entries, fields):
        if field.at + field.size > declared:
            raise ctx.error(
                where, f"{field.name!r} ends at byte {field.at + field.size}, past the {declared}-byte frame"
            )
    size = declared  # bytes after the last field are padding
    checksum = None
    sums = [(i, f) for i, f in enumerate(fields) if f.role == "checksum"]
    if len(sums) > 1:
        raise ctx.error(f"{entries[sums[1][0]][0]}.role", "a frame has one checksum field")
    if sums:
        index, field = sums[0]
        where, entry = entries[index]
        algorithm = ctx.choice(entry, "algorithm", tuple(CHECKSUMS), f"{where}.", default="")
        bits = CHECKSUMS[algorithm].bits
        if field.size * 8 < bits or not field.type.startswith("u"):
            raise ctx.error(
                f"{where}.type", f"a {algorithm} checksum needs an unsigned field of {bits} bits or more"
            )
        over = entry.get("over", [0, field.at - 1])
        if (
            not isinstance(over, list) or len(over) != 2
            or not all(isinstance(b, int) and not isinstance(b, bool) for b in over)
        ):  # fmt: skip
            raise ctx.error(f"{where}.over", f"{over!r}: give [first, last] byte offsets, inclusive")
        first, last = over
        if not 0 <= first <= last < size:
            raise ctx.error(f"{where}.over", f"bytes {first}..{last} are not inside the {size}-byte frame")
        if first < field.at + field.size and field.at <= last:
            raise ctx.error(f"{where}.over", f"bytes {first}..{last} include the checksum itself")
        checksum = ChecksumSpec(algorithm, first, last, field.name)
    spec = FrameSpec(name, "binary", ctx.source, tuple(fields), header_bytes, size, checksum, rate_hz=rate)
    _common_checks(ctx, spec, entries)
    return spec


def _ascii(ctx: _Context, data: Mapping[str, Any], name: str, entries: list, rate: float | None) -> FrameSpec:
    for key in ("header", "byte_order", "size"):
        if key in data:
            raise ctx.error(key, "a binary key: ASCII lines have no header, byte order or size")
    delimiter = data.get("delimiter", ",")
    if not isinstance(delimiter, str) or len(delimiter) != 1 or delimiter in "0123456789+-.eE *\r\n":
        raise ctx.error("delimiter", f"{delimiter!r} must be one character that no number contains")
    star = ctx.choice(data, "checksum", ("none", "*hh"), "", default="none") == "*hh"
    fields = _fields(ctx, entries, False, "<")
    for (where, _), field in zip(entries, fields):
        if field.role == "checksum":
            raise ctx.error(f"{where}.role", 'an ASCII line\'s checksum is the top-level checksum = "*hh"')
    spec = FrameSpec(
        name, "ascii", ctx.source, tuple(fields), delimiter=delimiter, star_checksum=star, rate_hz=rate
    )
    _common_checks(ctx, spec, entries)
    return spec


def _common_checks(ctx: _Context, spec: FrameSpec, entries: list) -> None:
    if not spec.gyros:
        raise ctx.error(
            "fields", 'no field has role = "gyro": a description must name at least one gyro channel'
        )
    for role in ("seq", "time"):
        found = [i for i, f in enumerate(spec.fields) if f.role == role]
        if len(found) > 1:
            raise ctx.error(f"{entries[found[1]][0]}.role", f"a frame has at most one {role} field")


def _scale(ctx: _Context, value: Any, key: str) -> float:
    """A scale: a number, or a string ``"a/b"`` (``"1/16.4"``)."""
    number: float | None = None
    if _is_number(value):
        number = float(value)
    elif isinstance(value, str):
        parts = value.split("/")
        try:
            numbers = [float(p) for p in parts]
        except ValueError:
            numbers = []
        if len(numbers) == 1 or (len(numbers) == 2 and numbers[1] != 0):
            number = numbers[0] / (numbers[1] if len(numbers) == 2 else 1.0)
    if number is None or not math.isfinite(number) or number == 0:
        raise ctx.error(key, f'{value!r} is not a finite non-zero scale (a number or "a/b")')
    return number


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)
