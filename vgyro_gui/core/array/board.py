"""The checked board: its IMUs, their rotations into the board frame, each board axis's gyros.

The board frame is the first IMU's: an IMU's map ``M_i`` (``board = M_i @ imu``, see
:mod:`.axis_map`) may be written relative to any frame common to all IMUs; the rotation used is
``M_1^T M_i``, so the first IMU's is the identity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.array.axis_map import AXES, map_text, signed_axis
from vgyro_gui.errors import DataError


@dataclass(frozen=True, eq=False)
class Imu:
    """One IMU of a board.

    Attributes
    ----------
    name : str
        As the description gives it ("1").
    gyros : tuple of 3 str
        Its x, y and z gyro channels (recording column names).
    accels : tuple of str
        Its x, y and z accelerometer channels, or empty.
    rotation : (3, 3) ndarray
        The map as written (``board = rotation @ imu``), an exact rotation.
    position_m : (3,) ndarray or None
        Where it sits, metres, in the description's frame (reported, never used on rates).
    """

    name: str
    gyros: tuple[str, str, str]
    accels: tuple[str, ...]
    rotation: np.ndarray
    position_m: np.ndarray | None = None


@dataclass(frozen=True)
class AxisChannels:
    """One board axis as weights over a recording's gyro columns.

    Attributes
    ----------
    axis : "x", "y" or "z".
    labels : per IMU, what it fuses: ``"gyro1_x"``, ``"-gyro2_y"`` (a signed channel), or
        ``"3:x"`` (IMU 3's mapped x, a mix of its axes).
    columns : per IMU, ``((column index, weight), ...)`` with the non-zero weights only.
    signed : per IMU, ``(channel name, sign)`` when the axis is one channel, else None.
    """

    axis: str
    labels: tuple[str, ...]
    columns: tuple[tuple[tuple[int, float], ...], ...]
    signed: tuple[tuple[str, float] | None, ...]

    def rates(self, data: np.ndarray) -> np.ndarray:
        """The IMUs' rates on this axis (N, n_imus) from the recording's gyros ``data`` (N, n_columns);
        a NaN cell spreads only to the IMUs that use it."""
        out = np.zeros((data.shape[0], len(self.columns)))
        for i, pairs in enumerate(self.columns):
            for column, weight in pairs:
                out[:, i] += weight * data[:, column]
        return out


@dataclass(frozen=True, eq=False)
class Board:
    """IMUs on one rigid board; ``source`` names the description in messages."""

    imus: tuple[Imu, ...]
    source: str = "<array>"

    def rotation(self, index: int) -> np.ndarray:
        """IMU ``index``'s rotation into the board frame (the first IMU's): ``M_1^T M_i``."""
        return self.imus[0].rotation.T @ self.imus[index].rotation

    def map_texts(self) -> tuple[str, ...]:
        """Each IMU's map into the board frame, as ``"-y,-x,-z"`` where it is a signed permutation."""
        return tuple(map_text(self.rotation(i)) for i in range(len(self.imus)))

    def axes(self, names: tuple[str, ...], where: str = "the recording") -> tuple[AxisChannels, ...]:
        """The x, y and z board axes over the columns ``names``.

        Raises
        ------
        DataError
            ``"DESC: imus[i].gyros: 'gyro9_x' is not a gyro column of WHERE"``.
        """
        index = {name: k for k, name in enumerate(names)}
        for i, imu in enumerate(self.imus):
            for channel in imu.gyros:
                if channel not in index:
                    raise DataError(
                        f"{self.source}: imus[{i}].gyros: {channel!r} is not a gyro column of {where}"
                        f" (it has {', '.join(names)})"
                    )
        out = []
        for a, axis in enumerate(AXES):
            labels: list[str] = []
            columns: list[tuple[tuple[int, float], ...]] = []
            signed: list[tuple[str, float] | None] = []
            for i, imu in enumerate(self.imus):
                row = self.rotation(i)[a]
                picked = signed_axis(row)
                if picked is None:
                    pairs = tuple(
                        (index[imu.gyros[k]], float(row[k])) for k in range(3) if abs(row[k]) > 1e-12
                    )
                    labels.append(f"{imu.name}:{axis}")
                    signed.append(None)
                else:
                    channel = imu.gyros[picked[0]]
                    pairs = ((index[channel], picked[1]),)
                    labels.append(("-" if picked[1] < 0 else "") + channel)
                    signed.append((channel, picked[1]))
                columns.append(pairs)
            out.append(AxisChannels(axis, tuple(labels), tuple(columns), tuple(signed)))
        return tuple(out)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: each IMU's name, channels, map into the board frame and position (m)."""
        return {
            "source": self.source,
            "frame": f"IMU {self.imus[0].name}",
            "imus": [
                {
                    "name": imu.name,
                    "gyros": list(imu.gyros),
                    "accels": list(imu.accels),
                    "map": text,
                    "position_m": None if imu.position_m is None else [float(v) for v in imu.position_m],
                }
                for imu, text in zip(self.imus, self.map_texts())
            ],
        }
