"""Open any recording a user can point vgyro at: a ROS bag (:mod:`.rosbag`) or a recording file
(:mod:`.loader`), by the path. One entry point for ``vgyro analyze``, ``vgyro fuse`` and the GUI.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from vgyro_gui.core.progress import ProgressCallback
from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording


def open_recording(
    path: str | Path,
    *,
    topic: str | Sequence[str] | None = None,
    units: str | None = None,
    data_type: str | None = None,
    rate_hz: float | None = None,
    min_samples: int = 2,
    time_unit: str | None = None,
    time_column: str | None = None,
    gyro_columns: Sequence[str] | None = None,
    progress: ProgressCallback | None = None,
    skip_bad_rows: bool = False,
) -> Recording:
    """A :class:`Recording` from a ROS bag (``.bag``, ``.mcap``, ``.db3``, a ROS 2 bag folder) or a file.

    ``topic`` picks the Imu topic(s) of a bag (all by default) and is refused for other files;
    ``units``, ``data_type``, ``time_unit``, ``time_column`` and ``gyro_columns`` (see
    :func:`~vgyro_gui.io.loader.load_recording`) are refused for bags (an Imu message holds rad/s rates
    and nanosecond stamps).
    ``progress`` gets the fraction of a CSV's bytes read and may cancel the read (see
    :func:`~vgyro_gui.io.loader.load_recording`), or of a bag's messages (raising ``Cancelled``
    stops it); an ``.npz`` is read without reports. ``skip_bad_rows``: see ``load_recording`` (CSV
    and text files; refused for bags).

    Raises
    ------
    DataError
        Naming the file and the problem.
    """
    from vgyro_gui.io.rosbag import is_bag  # cheap: rosbags itself is imported only to read a bag

    if is_bag(path):
        if any(v is not None for v in (units, data_type, time_unit, time_column, gyro_columns)):
            raise DataError(
                f"{path}: a ROS bag's Imu messages hold rad/s rates with ns stamps; "
                "--units/--data/--time-unit/--time-column/--gyro-columns do not apply"
            )
        if skip_bad_rows:
            raise DataError(f"{path}: --skip-bad-rows applies to text recordings (a bag has no rows)")
        from vgyro_gui.io.rosbag import read_bag

        return read_bag(path, topic, rate_hz=rate_hz, min_samples=min_samples, progress=progress)
    if topic is not None:
        raise DataError(f"{path}: --topic applies to ROS bags (.bag, .mcap, .db3 or a ROS 2 bag folder) only")
    return load_recording(
        path,
        units=units,
        data_type=data_type,
        rate_hz=rate_hz,
        min_samples=min_samples,
        time_unit=time_unit,
        time_column=time_column,
        gyro_columns=gyro_columns,
        progress=progress,
        skip_bad_rows=skip_bad_rows,
    )
