"""Bulk decoding of ``sensor_msgs/Imu`` messages for :mod:`.rosbag`: NumPy views over a block of raw
messages instead of one ``rosbags`` deserialisation each (about 26 us per message, 2 minutes for a
3-hour bag at 400 Hz).

The layouts (the header's frame_id is the only variable-length field before the vectors):

- ROS 1: ``seq, sec, nsec`` (uint32), frame_id (uint32 length + bytes), then 4 + 9 + 3 + 9 + 3 + 9
  float64 (orientation, covariance, angular velocity, covariance, linear acceleration, covariance);
- ROS 2 CDR: a 4-byte encapsulation header (little-endian only here), ``sec`` int32, ``nanosec``
  uint32, frame_id (uint32 length with the NUL + bytes), padding to 8 bytes, then the same float64s.

A block is decoded this way only when all its messages have the same size and frame_id length, the
sizes add up, and its first and last messages decode to exactly what ``rosbags`` gives; otherwise
:func:`decode_block` returns None and the caller deserialises message by message.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

_DOUBLES_BEFORE_W = 4 + 9  # orientation and its covariance
_DOUBLES_TOTAL = 4 + 9 + 3 + 9 + 3 + 9


def _column(block: NDArray[np.uint8], offset: int, dtype: str, count: int = 1) -> NDArray:
    width = np.dtype(dtype).itemsize * count
    return np.ascontiguousarray(block[:, offset : offset + width]).view(dtype).reshape(len(block), count)


def _layout(block: NDArray[np.uint8], ros2: bool) -> tuple[int, int] | None:
    """(offset of the stamp's seconds, offset of the first float64), or None for another layout."""
    base = 4 if ros2 else 0
    if ros2 and not (np.all(block[:, 0] == 0) and np.all(block[:, 1] == 1)):
        return None  # not little-endian CDR
    stamp = base if ros2 else 4
    length_at = stamp + 8
    lengths = _column(block, length_at, "<u4")[:, 0]
    if lengths.size == 0 or np.any(lengths != lengths[0]):
        return None
    end = length_at + 4 + int(lengths[0])
    start = base + ((end - base + 7) & ~7) if ros2 else end
    if start + 8 * _DOUBLES_TOTAL != block.shape[1]:
        return None
    return stamp, start


def decode_block(
    raws: list[bytes], ros2: bool, deserialize: Callable[[bytes], object]
) -> tuple[NDArray[np.int64], NDArray[np.float64]] | None:
    """Header stamps (M,) in int ns and (M, 6) angular velocity then linear acceleration, or None.

    ``deserialize(raw)`` is rosbags' decoder, used to check the first and last message.
    """
    if not raws or len({len(r) for r in raws}) != 1:
        return None
    block = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), len(raws[0]))
    layout = _layout(block, ros2)
    if layout is None:
        return None
    stamp, start = layout
    seconds = _column(block, stamp, "<i4" if ros2 else "<u4")[:, 0].astype(np.int64)
    stamps = seconds * 1_000_000_000 + _column(block, stamp + 4, "<u4")[:, 0].astype(np.int64)
    w = _column(block, start + 8 * _DOUBLES_BEFORE_W, "<f8", 3)
    a = _column(block, start + 8 * (_DOUBLES_BEFORE_W + 12), "<f8", 3)
    values = np.hstack([w, a])
    for k in {0, len(raws) - 1}:
        msg: Any = deserialize(raws[k])  # a rosbags sensor_msgs/Imu
        mw, ma, ms = msg.angular_velocity, msg.linear_acceleration, msg.header.stamp
        if stamps[k] != ms.sec * 1_000_000_000 + ms.nanosec or values[k].tolist() != [
            mw.x,
            mw.y,
            mw.z,
            ma.x,
            ma.y,
            ma.z,
        ]:
            return None
    return stamps, values
