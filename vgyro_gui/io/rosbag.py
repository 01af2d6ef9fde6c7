"""ROS bags in: ``sensor_msgs/Imu`` topics of ROS 1 ``.bag`` files, ROS 2 bag folders and ``.mcap``
(or ``.db3``) files, read with the pure-Python ``rosbags`` library (no ROS install), imported here only.

What a bag becomes (a :class:`~vgyro_gui.core.recording.Recording`):

- each Imu message's ``angular_velocity`` (rad/s) gives three gyro channels in deg/s, ``gyro_x``,
  ``gyro_y``, ``gyro_z``; its ``linear_acceleration`` (m/s^2) three auxiliary channels ``acc_x``,
  ``acc_y``, ``acc_z`` (``Recording.aux``, used for the Kalibr file). ``units`` is "rad/s" (as read);
- ``t`` is the header stamp (s) minus the first one; a topic whose header stamps are all zero (never
  filled in) is timed by the bag's receive stamps instead, with a warning. Messages are sorted by
  stamp; repeated stamps keep the first message (a warning counts the rest). Header stamps that
  step back by more than 10 periods (in receive order) are a restarted clock: the messages after it
  are timed on by the receive stamps, with a warning, never spliced into the earlier ones. A gap in
  the stamps (a step well beyond the clock's own spread, :func:`~vgyro_gui.io.gaps.gap_threshold`)
  is a :class:`~vgyro_gui.io.gaps.Gap`, as in any recording;
- ``comments`` hold ``rostopic: /topic`` per topic read.

Messages are decoded in blocks by :mod:`.imu_decode` (checked against rosbags' decoder).

Several Imu topics (all of them unless ``topic`` picks some) become one array, channels named
``gyro_x:/topic`` (``acc_x:/topic``), aligned by stamps with this policy: the first topic (in the
bag's sorted topic order, or as given) is the clock; each of its messages is matched with the
other topics' message nearest in stamp, accepted within half the clock's median period; a clock
message without a match on every topic is dropped (the warnings say how many). Topics whose rates
differ by more than 1 % are refused: matching them would decimate the faster one, which changes its
noise (its Allan deviation would no longer be that of its own samples); pick one with ``topic``.

Bad input is a :class:`~vgyro_gui.errors.DataError` naming the file: missing, not a regular file or
a bag folder (a FIFO named ``x.bag`` is refused before ``rosbags`` could block on it), a ROS 2
``metadata.yaml`` that is unbounded or of the wrong shape (:mod:`.rosbag_metadata`), not a bag or corrupt
(whatever ``rosbags`` raises while opening or reading), no Imu topic (the topics are listed), an
unknown or non-Imu ``topic``, or too few messages.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vgyro_gui.core.progress import Cancelled, ProgressCallback
from vgyro_gui.core.recording import Recording
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import check_readable
from vgyro_gui.io.gaps import find_gaps
from vgyro_gui.io.rosbag_metadata import check_metadata
from vgyro_gui.io.shape_limits import check_grid

IMU_TYPE = "sensor_msgs/msg/Imu"
"""The message type read (``sensor_msgs/Imu`` in ROS 1; rosbags names both this way)."""
BAG_SUFFIXES = (".bag", ".mcap", ".db3")
_RATE_TOLERANCE = 0.01
_AXES = ("x", "y", "z")


def is_bag(path: str | Path) -> bool:
    """Whether ``path`` is a ROS bag by its name: a ``.bag``/``.mcap``/``.db3`` file or a ROS 2 bag folder."""
    path = Path(path)
    if path.is_dir():  # its metadata.yaml of any kind: a FIFO there is refused by name when read
        return os.path.lexists(path / "metadata.yaml")
    return path.suffix.lower() in BAG_SUFFIXES


def _open(path: Path):
    """An opened ``rosbags`` AnyReader (the caller closes it); DataError for a missing or unreadable bag."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if not path.exists():
        raise DataError(f"{path}: no such file or folder")
    if path.is_dir():
        check_metadata(path)  # rosbags reads it unbounded and unchecked
    else:
        check_readable(path, "ROS bag")  # a FIFO named x.bag would block rosbags' open
    reader = AnyReader([path], default_typestore=get_typestore(Stores.LATEST))
    try:
        reader.open()
    except Exception as exc:  # rosbags raises many types on a damaged file: all mean the same to a user
        raise DataError(f"{path}: not a readable ROS bag ({exc or type(exc).__name__})") from None
    return reader


def imu_topics(path: str | Path) -> tuple[str, ...]:
    """The ``sensor_msgs/Imu`` topics of a bag, sorted (possibly none)."""
    path = Path(path)
    reader = _open(path)
    try:
        return tuple(sorted(name for name, info in reader.topics.items() if info.msgtype == IMU_TYPE))
    finally:
        reader.close()


def _chosen(path: Path, reader, topic: str | Sequence[str] | None) -> list[str]:
    topics = reader.topics
    imu = sorted(name for name, info in topics.items() if info.msgtype == IMU_TYPE)
    if not imu:
        present = ", ".join(f"{n} ({i.msgtype})" for n, i in sorted(topics.items())) or "none"
        raise DataError(f"{path}: no sensor_msgs/Imu topic (the topics are: {present})")
    wanted = imu if topic is None else [topic] if isinstance(topic, str) else list(topic)
    repeated = sorted({name for name in wanted if wanted.count(name) > 1})
    if repeated:
        raise DataError(f"{path}: topic {', '.join(repeated)} given twice (give each topic once)")
    for name in wanted:
        if name not in imu:
            kind = "is not in the bag"
            if name in topics:
                kind = f"is {topics[name].msgtype}, not sensor_msgs/Imu"
            raise DataError(f"{path}: topic {name} {kind} (the Imu topics are {', '.join(imu)})")
    return wanted


_BLOCK = 65_536  # messages decoded at a time (about 20 MB of raw messages)
_REPORT_EVERY = 4096  # messages between two progress reports


def _decoded(reader, raws: list[bytes], msgtype: str) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Stamps (int ns) and the six values of a block: in bulk (:mod:`.imu_decode`), else one by one."""
    from vgyro_gui.io.imu_decode import decode_block

    def deserialize(raw: bytes):
        return reader.deserialize(raw, msgtype)

    fast = decode_block(raws, reader.is2, deserialize)
    if fast is not None:
        return fast
    stamps, values = [], []
    for raw in raws:
        msg = deserialize(raw)
        w, a, stamp = msg.angular_velocity, msg.linear_acceleration, msg.header.stamp
        stamps.append(stamp.sec * 1_000_000_000 + stamp.nanosec)
        values.append((w.x, w.y, w.z, a.x, a.y, a.z))
    return np.array(stamps, dtype=np.int64), np.array(values, dtype=np.float64).reshape(-1, 6)


def _read_topics(
    path: Path, reader, topics: list[str], progress: ProgressCallback | None = None
) -> dict[str, tuple[NDArray, NDArray]]:
    """Per topic: (stamps, values): header and receive stamps (M, 2) in int ns, and (M, 6) angular
    velocity (rad/s) then linear acceleration (m/s^2). ``progress`` gets the fraction of the topics'
    messages read every :data:`_REPORT_EVERY` (their count is in the bag's index); raising ``Cancelled`` or
    returning ``False`` stops the read, as for a CSV."""
    pending: dict[str, tuple[list[bytes], list[int], str]] = {}
    done: dict[str, list[tuple[NDArray, NDArray]]] = {name: [] for name in topics}

    def flush(name: str) -> None:
        raws, received, msgtype = pending.pop(name)
        stamps, values = _decoded(reader, raws, msgtype)
        done[name].append((np.column_stack([stamps, np.array(received, dtype=np.int64)]), values))

    connections = [c for c in reader.connections if c.topic in done]
    total = max(1, sum(int(getattr(c, "msgcount", 0) or 0) for c in connections))
    try:
        for count, (connection, received, raw) in enumerate(reader.messages(connections=connections), 1):
            raws, times, _ = pending.setdefault(connection.topic, ([], [], connection.msgtype))
            raws.append(bytes(raw))
            times.append(received)
            if len(raws) >= _BLOCK:
                flush(connection.topic)
            if progress is not None and not count % _REPORT_EVERY and progress(count / total) is False:
                raise Cancelled()
        for name in list(pending):
            flush(name)
    except Cancelled:
        raise
    except Exception as exc:  # a truncated chunk or a bad message, deep inside rosbags
        raise DataError(f"{path}: corrupt ROS bag, reading stopped ({exc or type(exc).__name__})") from None
    return {
        name: (
            np.concatenate([b[0] for b in blocks]) if blocks else np.zeros((0, 2), np.int64),
            np.concatenate([b[1] for b in blocks]) if blocks else np.zeros((0, 6)),
        )
        for name, blocks in done.items()
    }


def _timed(path: Path, name: str, stamps: NDArray, values: NDArray, warnings: list[str]):
    """(stamps (M,) int ns, values) sorted by stamp, repeats dropped; receive stamps if headers are unset.

    Header stamps that step back by more than :data:`_RESTART_PERIODS` periods (in the bag's receive
    order) are a restarted clock, not messages out of order: the messages after it go on from the last
    stamp by the receive stamps elapsed (a gap when those show one), with a warning; never spliced into
    the earlier ones.
    """
    ns, received = stamps[:, 0], stamps[:, 1]
    if len(ns) and not np.any(ns):
        warnings.append(f"{path}: {name} has no header stamps (all zero): timed by the bag's receive stamps")
        ns = received
    arrival = np.argsort(received, kind="stable")
    ns, received, values = ns[arrival], received[arrival], values[arrival]
    ns = _continued(path, name, ns, received, warnings)
    order = np.argsort(ns, kind="stable")
    ns, values = ns[order], values[order]
    keep = np.concatenate([[True], np.diff(ns) > 0]) if len(ns) else np.zeros(0, bool)
    if not keep.all():
        warnings.append(f"{path}: {name}: {int((~keep).sum())} messages with a repeated stamp dropped")
    return ns[keep], values[keep]


def _continued(path: Path, name: str, ns: NDArray, received: NDArray, warnings: list[str]) -> NDArray:
    """Header stamps (in receive order) with each restart of the clock bridged by the receive stamps."""
    steps = np.diff(ns)
    forward = steps[steps > 0]
    if not forward.size:
        return ns
    period = float(np.median(forward))
    restarts = np.flatnonzero(steps < -_RESTART_PERIODS * period) + 1
    if not restarts.size:
        return ns
    out = ns.astype(np.int64).copy()
    for i in restarts:
        back = int(out[i - 1] - out[i])
        elapsed = max(int(received[i] - received[i - 1]), int(period))
        shift = int(out[i - 1]) + elapsed - int(out[i])
        out[i:] += shift
        warnings.append(
            f"{path}: {name}: the header stamps step back {back * 1e-9:.3g} s at message {i + 1} (a "
            "restarted clock): the messages after it are timed on from the receive stamps (a gap where "
            "they show one)"
        )
    return out


#: header stamps stepping back by more than this many periods are a restarted clock, not a reorder
_RESTART_PERIODS = 10


def _period(path: Path, name: str, stamps: NDArray) -> float:
    """Median step of int ns stamps, in ns."""
    if len(stamps) < 2:
        raise DataError(f"{path}: topic {name} has {len(stamps)} message(s), too few to analyse")
    return float(np.median(np.diff(stamps)))


def _align(path: Path, series: dict[str, tuple], warnings: list[str]) -> NDArray[np.int64]:
    """Indices (M, topics) of matched rows, the first topic's clock (see the module docstring)."""
    names = list(series)
    clock = series[names[0]][0]
    period = _period(path, names[0], clock)
    columns = [np.arange(len(clock))]
    matched = np.ones(len(clock), dtype=bool)
    for name in names[1:]:
        stamps = series[name][0]
        other = _period(path, name, stamps)
        if abs(other / period - 1.0) > _RATE_TOLERANCE:
            raise DataError(
                f"{path}: topics {names[0]} ({1e9 / period:.4g} Hz) and {name} ({1e9 / other:.4g} Hz) have "
                "different rates and cannot be aligned sample by sample: pick one with --topic"
            )
        right = np.clip(np.searchsorted(stamps, clock), 1, len(stamps) - 1)
        left = right - 1
        nearest = np.where(np.abs(stamps[left] - clock) <= np.abs(stamps[right] - clock), left, right)
        matched &= np.abs(stamps[nearest] - clock) <= 0.5 * period
        columns.append(nearest)
    if not matched.all():
        warnings.append(
            f"{path}: {int((~matched).sum())} of {len(clock)} {names[0]} messages dropped: no message "
            f"within half a period on every other topic"
        )
    return np.stack(columns, axis=1)[matched]


def read_bag(
    path: str | Path,
    topic: str | Sequence[str] | None = None,
    *,
    rate_hz: float | None = None,
    min_samples: int = 2,
    progress: ProgressCallback | None = None,
) -> Recording:
    """Read the Imu topic(s) of a ROS bag into a :class:`Recording` (see the module docstring).

    Parameters
    ----------
    path : str or Path
        A ROS 1 ``.bag``, a ROS 2 bag folder, or a ``.mcap`` / ``.db3`` file.
    topic : str or sequence of str, optional
        The Imu topic(s) to read; all of them by default.
    rate_hz : float, optional
        Nominal sample rate in Hz; by default 1 / median step of the stamps.
    min_samples : int
        Fewest samples the caller's analysis can use.
    progress : callable, optional
        Called with the fraction of the messages read; raise ``core.progress.Cancelled`` from it to
        stop the read (the bag is closed, nothing is returned).

    Raises
    ------
    DataError
        Naming the file and the problem.
    """
    path = Path(path)
    reader = _open(path)
    try:
        topics = _chosen(path, reader, topic)
        raw = _read_topics(path, reader, topics, progress)
    finally:
        reader.close()
    warnings: list[str] = []
    series = {name: _timed(path, name, *data, warnings) for name, data in raw.items()}
    rows = _align(path, series, warnings)
    if len(rows) < min_samples:
        raise DataError(f"{path}: {len(rows)} Imu samples, the analysis needs at least {min_samples}")
    suffix = (lambda name: "") if len(topics) == 1 else (lambda name: f":{name}")
    gyros, names, aux = [], [], {}
    for k, name in enumerate(topics):
        data = series[name][1][rows[:, k]]
        gyros.append(np.degrees(data[:, :3]))
        names += [f"gyro_{axis}{suffix(name)}" for axis in _AXES]
        aux.update({f"acc_{axis}{suffix(name)}": data[:, 3 + i] for i, axis in enumerate(_AXES)})
    stamps = series[topics[0]][0][rows[:, 0]]
    t = (stamps - stamps[0]) * 1e-9
    measured = 1.0 / float(np.median(np.diff(t)))
    if rate_hz is not None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise DataError(f"{path}: the sample rate must be a positive number of Hz, not {rate_hz!r}")
        if abs(measured / rate_hz - 1.0) > _RATE_TOLERANCE:
            warnings.append(f"{path}: the rate is {rate_hz:g} Hz as given, the stamps show {measured:g} Hz")
    gaps = find_gaps(t)
    check_grid(len(t), gaps, measured, str(path), lambda row: f"message {row + 1} of {topics[0]}")
    return Recording(
        path=path,
        t=t,
        gyros=np.hstack(gyros),
        names=tuple(names),
        rate_hz=float(rate_hz or measured),
        gaps=gaps,
        units="rad/s",
        data_type="rate",
        comments=(*(f"rostopic: {name}" for name in topics), f"first stamp: {stamps[0] * 1e-9:.9f} s"),
        warnings=tuple(warnings),
        aux=aux,
    )


def rostopic_of(recording: Recording, gyro: str | None = None) -> str | None:
    """The ROS topic a recording's gyro came from (its ``:topic`` suffix, else the only topic), or None."""
    if gyro is not None and ":" in gyro:
        return gyro.split(":", 1)[1]
    topics = rostopics_of(recording)
    return topics[0] if len(topics) == 1 else None


def rostopics_of(recording: Recording) -> tuple[str, ...]:
    """The ROS topics a recording read from a bag holds (its ``rostopic:`` comments); () for a file."""
    return tuple(c.split(":", 1)[1].strip() for c in recording.comments if c.startswith("rostopic:"))
