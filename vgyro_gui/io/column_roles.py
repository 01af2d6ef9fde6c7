"""Column roles: which column of a recording file is time, host time, sequence, a gyro, another channel
or not a channel at all, and the units its header declares.

vgyro's own files name their columns ``t``, ``host_t``, ``seq``, then the gyros (and ``acc*``,
``temp*``, ``mag*`` channels). Logs written by other tools follow their own naming; the conventions
read here are general patterns, not one file's names:

- **Units in a name**, in brackets, parentheses or as a suffix: ``w_RS_S_x [rad s^-1]`` (the ASL/EuRoC
  and TUM-VI datasets), ``Gyroscope x (rad/s)`` (phyphox), ``gyro_rad[0]`` (PX4 log CSVs),
  ``gx_dps``, ``#timestamp [ns]``, ``Time (s)``, ``time_us``. A unit that is declared is used; one that
  is not stays the file's (or ``--units``').
- **Time columns**: ``t`` first, else a name such as ``time``, ``timestamp``, ``stamp`` or ``seconds``
  (with any unit), else the first name declaring a time unit, in whatever language (``Zeit [s]``,
  ``tiempo (s)``): a column in seconds is never a rate, nor a temperature.
- **Units per gyro column**: columns may declare different units, each then read in its own; a gyro
  column without a unit beside others that declare one is refused (:mod:`.readers`), since reading it
  in the wrong one is off by 57.3.
- **Sequence counters**: ``seq``, ``PacketCounter``, ``packet_counter``, ``sample_counter``.
- **Not channels**: a vector's magnitude (``Absolute (rad/s)``, ``norm``), integration intervals
  (``*_integral_dt``), clipping counters (``*_clipping``), time columns other than the one read as
  ``t`` (``SampleTimeFine``, ``seconds_elapsed``): left out, with a note.
- **Other channels** (:func:`aux_unit`): accelerometer (``acc*``, and ``a_RS_S_x``-like names),
  temperature (``temp*``), magnetometer (``mag*``), in m/s^2, degC and uT.
- Every other column is a gyro, as in vgyro's own files.

A user can say which columns are which (``--time-column``, ``--gyro-columns``), and what the user
says wins over every pattern. No Qt and no file access here: names in, roles out.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

#: a time unit in a column name -> its canonical spelling (as ``TIME_UNITS`` of :mod:`.clock`)
_TIME_UNIT_WORDS = {
    "s": "s",
    "sec": "s",
    "secs": "s",
    "seconds": "s",
    "ms": "ms",
    "msec": "ms",
    "us": "us",
    "µs": "us",
    "usec": "us",
    "ns": "ns",
    "nsec": "ns",
}
#: a rate unit in a column name (spaces removed, lower case) -> vgyro's spelling
_RATE_UNIT_WORDS = {
    "rad/s": "rad/s",
    "rads^-1": "rad/s",
    "rad*s^-1": "rad/s",
    "rad.s^-1": "rad/s",
    "rad/sec": "rad/s",
    "rps": "rad/s",
    "rad": "rad/s",  # PX4's gyro_rad[i]: a rate in rad/s
    "deg/s": "deg/s",
    "degs^-1": "deg/s",
    "°/s": "deg/s",
    "dps": "deg/s",
    "deg/sec": "deg/s",
    "deg/h": "deg/h",
    "°/h": "deg/h",
    "deg/hr": "deg/h",
    "dph": "deg/h",
}
_TIME_NAMES = ("time", "timestamp", "stamp", "seconds", "sec", "secs")
_SEQ_NAMES = ("seq", "sequence", "packetcounter", "packet_counter", "sample_counter", "counter")
#: substrings of a lower-case name that mark a column that is not a channel (why, for the note)
_NOT_CHANNELS = {
    "integral_dt": "an integration interval",
    "timestamp_relative": "a relative timestamp",
    "clipping": "a clipping counter",
}
_MAGNITUDES = ("absolute", "norm", "magnitude", "abs")
#: accelerometer names beside the ``acc*`` prefix: ``a_RS_S_x`` (ASL/EuRoC), ``a_x``
_ACCEL = re.compile(r"^a_(?:[a-z]+_)*[xyz]$")
#: name prefixes (lower case) of auxiliary columns -> their unit: accelerometer, temperature, magnetometer
AUX_PREFIXES = {"acc": "m/s^2", "temp": "degC", "mag": "uT"}
#: per auxiliary channel, the units it may come in -> the factor to its unit of :data:`AUX_PREFIXES`
AUX_UNIT_FACTORS: dict[str, dict[str, float]] = {
    "acc": {"m/s^2": 1.0, "g": 9.80665, "mg": 9.80665e-3},
    "temp": {"degC": 1.0, "°C": 1.0, "C": 1.0},
    "mag": {"uT": 1.0, "µT": 1.0, "nT": 1e-3, "mG": 0.1, "gauss": 100.0},
}
_UNIT_GROUP = re.compile(r"\s*[\[(]([^\])]*)[\])]\s*$")


@dataclass(frozen=True)
class Column:
    """One column's name split into what it names and the unit it declares."""

    name: str
    base: str  # lower case, unit and a leading '#' removed, e.g. "w_rs_s_x", "time"
    unit: str | None  # the unit as written, e.g. "rad s^-1", "ns"; None when none is declared
    stem: str  # the name without a bracketed unit, as written: "w_RS_S_x", "Gyroscope x", "gyro_rad[0]"


@dataclass
class ColumnRoles:
    """What each column of a file is (indices into the header's names).

    Attributes
    ----------
    time, host_time, seq : int or None
        The time column, the host arrival time column and the frame counter.
    time_unit : str or None
        The unit the time column's name declares (``"s"``, ``"ms"``, ``"us"``, ``"ns"``), else None.
    gyros : list of int
        The gyro columns, in file order (or the user's).
    names : list of str
        The name of each column, without the bracketed unit the values no longer carry once read
        (``"w_RS_S_x [rad s^-1]"`` -> ``"w_RS_S_x"``) when every gyro's unit is read from its name and
        the names stay distinct; else as in the header.
    rate_units : str or None
        The unit every gyro column's name declares (``"deg/s"``, ``"rad/s"``, ``"deg/h"``), else None.
    gyro_units : list of (str or None)
        The unit each gyro column's name declares (None where it declares none), as ``gyros``.
    aux : list of int
        Accelerometer, temperature and magnetometer columns.
    ignored : list of int
        Columns that are no channel (a magnitude, an integration interval, a second time).
    notes : list of str
        What a user should know about the roles (a column left out, a unit read from the header).
    """

    time: int | None = None
    host_time: int | None = None
    seq: int | None = None
    time_unit: str | None = None
    gyros: list[int] = field(default_factory=list)
    names: list[str] = field(default_factory=list)
    rate_units: str | None = None
    gyro_units: list[str | None] = field(default_factory=list)
    aux: list[int] = field(default_factory=list)
    ignored: list[int] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def split_name(name: str) -> Column:
    """``name``'s base and declared unit: ``"w_RS_S_x [rad s^-1]"`` -> ``("w_rs_s_x", "rad s^-1")``."""
    text = stem = name.strip().lstrip("#").strip()
    unit = None
    bracket = _UNIT_GROUP.search(text)
    if bracket and text[: bracket.start()].strip():
        text = text[: bracket.start()]
        if not bracket.group(1).strip().isdigit():  # "gyro_rad[0]" holds an index, not a unit
            unit, stem = bracket.group(1).strip(), text.strip()
    base = text.strip().lower()
    if unit is None:
        head, _, tail = base.rpartition("_")
        if head and (tail in _TIME_UNIT_WORDS or tail in _RATE_UNIT_WORDS):
            base, unit = head, tail
    return Column(name, base, unit, stem)


def rate_unit(unit: str | None) -> str | None:
    """vgyro's spelling of a declared rate unit (``"rad s^-1"`` -> ``"rad/s"``), None if it is none."""
    if unit is None:
        return None
    key = re.sub(r"\s+", "", unit.lower())
    return _RATE_UNIT_WORDS.get(key) or _RATE_UNIT_WORDS.get(key.replace("sec", "s"))


def time_unit(unit: str | None) -> str | None:
    """The canonical time unit a declared unit names (``"[ns]"`` -> ``"ns"``), None if it is none."""
    return None if unit is None else _TIME_UNIT_WORDS.get(unit.strip().lower())


def aux_unit(name: str) -> str | None:
    """The unit of an auxiliary column by its name (:data:`AUX_PREFIXES`, or ``a_RS_S_x``-like names:
    m/s^2), None for a gyro."""
    lowered = name.strip().lower()
    unit = next((unit for prefix, unit in AUX_PREFIXES.items() if lowered.startswith(prefix)), None)
    return unit or ("m/s^2" if _ACCEL.match(split_name(name).base) else None)


def aux_channels(names, unit: str) -> tuple[str, ...]:
    """The auxiliary channels among ``names`` whose unit (:func:`aux_unit`) is ``unit``: "m/s^2" the
    accelerometers, "degC" the temperatures, "uT" the magnetometers."""
    return tuple(name for name in names if aux_unit(name) == unit)


def aux_factor(name: str) -> tuple[float, str | None]:
    """``(factor, unit)``: what the auxiliary column called ``name`` is multiplied by to be in its
    channel's unit (:data:`AUX_PREFIXES`), and the unit its name declares (``"acc_x [g]"`` ->
    ``(9.80665, "g")``); ``(1.0, None)`` when it declares none. ValueError for a unit not known for it."""
    unit = split_name(name).unit
    channel = aux_unit(name)
    if unit is None or channel is None:
        return 1.0, None
    role = next(role for role, u in AUX_PREFIXES.items() if u == channel)
    factors = {key.lower().replace(" ", ""): value for key, value in AUX_UNIT_FACTORS[role].items()}
    spelled = unit.replace(" ", "").replace("²", "^2").replace("s2", "s^2").replace("s^-2", "/s^2")
    factor = factors.get(spelled.lower()) or factors.get(spelled.lower().replace("m/s/s", "m/s^2"))
    if factor is None:
        raise ValueError(
            f"unit {unit!r} of column {name!r} is not one of {', '.join(AUX_UNIT_FACTORS[role])}"
        )
    return factor, unit


def _is_time(column: Column) -> bool:
    return column.base in _TIME_NAMES or (column.base == "t" and column.unit is not None)


def _has_time_unit(column: Column) -> bool:
    """Whether ``column``'s name declares a time unit (``Zeit [s]``, ``Elapsed (s)``): a clock, in
    whatever language it is named, never a rate."""
    return time_unit(column.unit) is not None


def assign_roles(
    names: Sequence[str],
    *,
    time_column: str | None = None,
    gyro_columns: Sequence[str] | None = None,
) -> ColumnRoles:
    """The role of each of ``names`` (a header row), by vgyro's names, the conventions above, or as told.

    Parameters
    ----------
    names : sequence of str
        The header's column names, in file order.
    time_column : str, optional
        The time column's name, as the user says (case-insensitive; ``"none"`` for no time column).
    gyro_columns : sequence of str, optional
        The gyro columns' names, as the user says; every other column is then left out (auxiliary
        channels excepted).

    Raises
    ------
    KeyError
        A name the user gave is not in ``names`` (the message lists those that are).
    """
    columns = [split_name(n) for n in names]
    lowered = [n.strip().lower() for n in names]
    roles = ColumnRoles()

    def find(wanted: str, what: str) -> int:
        key = wanted.strip().lower()
        if key in lowered:
            return lowered.index(key)
        bases = [c.base for c in columns]
        if key in bases:
            return bases.index(key)
        raise KeyError(f"no column {wanted!r} for {what} (the columns are {', '.join(names)})")

    if time_column is not None:
        roles.time = None if time_column.strip().lower() == "none" else find(time_column, "--time-column")
    elif "t" in lowered:
        roles.time = lowered.index("t")
    else:
        roles.time = next((i for i, c in enumerate(columns) if _is_time(c)), None)
        if roles.time is None:
            roles.time = next((i for i, c in enumerate(columns) if _has_time_unit(c)), None)
    roles.host_time = lowered.index("host_t") if "host_t" in lowered else None
    roles.seq = next((i for i, c in enumerate(columns) if c.base in _SEQ_NAMES), None)
    if roles.time is not None:
        roles.time_unit = time_unit(columns[roles.time].unit)
    taken = {i for i in (roles.time, roles.host_time, roles.seq) if i is not None}
    chosen = None if gyro_columns is None else [find(g, "--gyro-columns") for g in gyro_columns]
    for i, column in enumerate(columns):
        if i in taken:
            continue
        why = None if chosen is not None and i in chosen else _not_a_channel(column)
        if why is None and aux_unit(column.name) is not None and not _has_time_unit(column):
            roles.aux.append(i)
        elif why is None and chosen is not None and i not in chosen:
            why = "not in --gyro-columns"
        if why is not None:
            roles.ignored.append(i)
            roles.notes.append(f"column '{column.name}' is left out ({why})")
        elif i not in roles.aux:
            roles.gyros.append(i)
    if chosen is not None:
        roles.gyros = [i for i in chosen if i not in taken]
    roles.gyro_units = [rate_unit(columns[i].unit) for i in roles.gyros]
    units = set(roles.gyro_units)
    if len(units) == 1 and None not in units:
        roles.rate_units = units.pop()
    stems = [c.stem for c in columns]
    distinct = len({stem.lower() for stem in stems}) == len(stems)
    every_unit_said = bool(roles.gyro_units) and None not in roles.gyro_units  # the unit then leaves the name
    roles.names = stems if every_unit_said and distinct else list(names)
    return roles


def _not_a_channel(column: Column) -> str | None:
    """Why ``column`` (not the time column) is no channel: a magnitude, an interval, a time, or None."""
    for part, why in _NOT_CHANNELS.items():
        if part in column.base:
            return why
    if column.base in _MAGNITUDES:
        return "a magnitude"
    clock = _is_time(column) or _has_time_unit(column)
    if clock or "time" in column.base or column.base.endswith("_elapsed"):
        return "a time column not read as t; name it with --time-column"
    return None
