"""The ``[[imus]]`` table of an array board: read from a frame description or a standalone TOML or
JSON file with the same key (``docs/arrays.md``).

::

    [[imus]]
    name = "2"
    gyros = ["gyro2_x", "gyro2_y", "gyro2_z"]     # its x, y, z gyro channels (recording columns)
    accels = ["acc2_x", "acc2_y", "acc2_z"]       # optional
    map = "-y,-x,-z"                              # or [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]
    position_m = [-0.00945, 0.00945, -0.001]      # optional, metres

The map says which IMU axis is each board axis (:mod:`vgyro_gui.core.array.axis_map`); the board
frame is the first IMU's. Every problem is one :class:`~vgyro_gui.errors.DataError` naming the file
and the key: ``"board.toml: imus[3].map: not a rotation: ..."``. Other top-level keys (a frame
description's) are left to their own reader.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vgyro_gui.core.array.axis_map import parse_axis_map
from vgyro_gui.core.array.board import Board, Imu
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import read_document

#: the largest description read (a board of hundreds of IMUs is a few tens of kB)
MAX_BYTES = 1 << 20
#: the most IMUs on one board
MAX_IMUS = 1024
_IMU_KEYS = {"name", "gyros", "accels", "map", "position_m"}


def read_array_description(path: str | Path) -> Board:
    """The board of the ``imus`` key of the TOML or JSON file ``path`` (``.json``: JSON, else TOML).

    Raises
    ------
    DataError
        Naming the file: unreadable, not valid TOML/JSON, no ``imus`` key, or a bad entry (see
        :func:`parse_imus`).
    """
    path = Path(path)
    data = read_document(path, "array description", max_bytes=MAX_BYTES)  # bounded: size, depth, values
    if not isinstance(data, Mapping) or "imus" not in data:
        raise DataError(f"{path}: imus: missing: an array description lists its IMUs as [[imus]] tables")
    return parse_imus(data["imus"], str(path))


def parse_imus(
    entries: Any,
    source: str,
    gyro_channels: Collection[str] | None = None,
    accel_channels: Collection[str] | None = None,
) -> Board:
    """Check ``entries`` (the value of ``imus``); ``source`` names the file in messages. With
    ``gyro_channels`` / ``accel_channels`` (a frame description's), every channel must be one of them.

    Raises
    ------
    DataError
        ``"SOURCE: imus[i].KEY: problem"``: not a list of tables, an unknown key, a name or a channel
        given twice, a channel that is not the description's, a bad map (not three signed axes, not
        a rotation), a position that is not three finite numbers.
    """
    if not isinstance(entries, list) or not entries or not all(isinstance(e, Mapping) for e in entries):
        raise DataError(f"{source}: imus: expected a list of [[imus]] tables (name, gyros, map...)")
    if len(entries) > MAX_IMUS:
        raise DataError(f"{source}: imus: {len(entries)} IMUs, at most {MAX_IMUS} on one board")
    imus: list[Imu] = []
    names: set[str] = set()
    channels: set[str] = set()
    for i, entry in enumerate(entries):
        where = f"{source}: imus[{i}]"
        for key in entry:
            if key not in _IMU_KEYS:
                raise DataError(
                    f"{where}.{key}: unknown key (expected one of {', '.join(sorted(_IMU_KEYS))})"
                )
        for key in ("name", "gyros", "map"):
            if key not in entry:
                raise DataError(f"{where}.{key}: missing")
        name = entry["name"]
        if isinstance(name, bool) or not isinstance(name, str | int) or not str(name).strip():
            raise DataError(f"{where}.name: {name!r} is not a name")
        name = str(name).strip()
        if name in names:
            raise DataError(f"{where}.name: IMU {name!r} is listed twice")
        names.add(name)
        gyros = _channels(entry["gyros"], f"{where}.gyros", gyro_channels, channels)
        accels: tuple[str, ...] = ()
        if "accels" in entry:
            accels = _channels(entry["accels"], f"{where}.accels", accel_channels, channels)
        try:
            rotation = parse_axis_map(entry["map"])
        except DataError as exc:
            raise DataError(f"{where}.map: {exc}") from None
        position = None
        if "position_m" in entry:
            position = _position(entry["position_m"], f"{where}.position_m")
        imus.append(Imu(name, gyros, accels, rotation, position))
    return Board(tuple(imus), source)


def _channels(value: Any, where: str, known: Collection[str] | None, used: set[str]) -> tuple[str, str, str]:
    if not isinstance(value, list) or len(value) != 3 or not all(isinstance(v, str) and v for v in value):
        raise DataError(f"{where}: expected three channel names (x, y, z), got {value!r}")
    for channel in value:
        if known is not None and channel not in known:
            raise DataError(f"{where}: {channel!r} is not a channel of the description ({', '.join(known)})")
        if channel in used:
            raise DataError(f"{where}: channel {channel!r} is given twice")
        used.add(channel)
    return value[0], value[1], value[2]


def _position(value: Any, where: str) -> np.ndarray:
    good = isinstance(value, list) and len(value) == 3
    good = good and all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in value
    )
    if not good:
        raise DataError(f"{where}: expected three finite numbers (x, y, z in metres), got {value!r}")
    return np.array(value, dtype=float)
