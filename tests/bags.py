"""Small ROS bags for the tests, written with rosbags (the library vgyro reads them with)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

IMU = "sensor_msgs/msg/Imu"


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.LATEST)


def imu_messages(store, rates_rad_s: np.ndarray, accel: np.ndarray, stamps_ns: np.ndarray, frame="imu"):
    """Serialisable Imu messages (one per row) with the given header stamps (int ns)."""
    types = store.types
    Header, Time = types["std_msgs/msg/Header"], types["builtin_interfaces/msg/Time"]
    Vector3, Quaternion = types["geometry_msgs/msg/Vector3"], types["geometry_msgs/msg/Quaternion"]
    Imu = types[IMU]
    zeros = np.zeros(9)
    ros1 = "seq" in Header.__dataclass_fields__
    for k, (w, a, ns) in enumerate(zip(rates_rad_s, accel, stamps_ns)):
        sec, nanosec = divmod(int(ns), 1_000_000_000)
        stamp = Time(sec=sec, nanosec=nanosec)
        header = Header(seq=k, stamp=stamp, frame_id=frame) if ros1 else Header(stamp=stamp, frame_id=frame)
        yield Imu(
            header=header,
            orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=zeros,
            angular_velocity=Vector3(x=float(w[0]), y=float(w[1]), z=float(w[2])),
            angular_velocity_covariance=zeros,
            linear_acceleration=Vector3(x=float(a[0]), y=float(a[1]), z=float(a[2])),
            linear_acceleration_covariance=zeros,
        )


def write_ros2_bag(path: Path, topics: dict[str, tuple], storage: str = "sqlite3", extra_topic: bool = False):
    """A ROS 2 bag folder; ``topics``: name -> (rates (N, 3) rad/s, accel (N, 3) m/s^2, stamps (N,) s).

    ``storage`` "sqlite3" or "mcap" (the folder then holds one ``.mcap`` file, also readable alone).
    """
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = _typestore()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        if extra_topic:
            conn = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
            text = store.types["std_msgs/msg/String"](data="hi")
            writer.write(conn, 1, store.serialize_cdr(text, conn.msgtype))
        for name, (rates, accel, stamps) in topics.items():
            conn = writer.add_connection(name, IMU, typestore=store)
            for msg, s in zip(imu_messages(store, rates, accel, stamps), stamps):
                writer.write(conn, int(s) + 1000, store.serialize_cdr(msg, IMU))
    return path


def write_ros1_bag(path: Path, topics: dict[str, tuple], received_ns: np.ndarray | None = None):
    """A ROS 1 ``.bag`` with the same ``topics`` as :func:`write_ros2_bag`; the bag's receive stamps
    are the header stamps + 1 us, or ``received_ns``."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    with Writer(path) as writer:
        for name, (rates, accel, stamps) in topics.items():
            conn = writer.add_connection(name, IMU, typestore=store)
            receive = stamps + 1000 if received_ns is None else received_ns
            for msg, s in zip(imu_messages(store, rates, accel, stamps), receive):
                writer.write(conn, int(s), store.serialize_ros1(msg, IMU))
    return path


def simulated_imu(samples: int, rate_hz: float, seed: int = 0, t0_ns: int = 1_700_000_000 * 10**9):
    """(rates rad/s, accel m/s^2, stamps int ns): white gyro noise 1e-3 rad/s, accel 0.02 m/s^2 on g."""
    rng = np.random.default_rng(seed)
    rates = rng.normal(0.0, 1e-3, (samples, 3)) + [0.001, -0.002, 0.0005]
    accel = rng.normal(0.0, 0.02, (samples, 3)) + [0.0, 0.0, 9.81]
    return rates, accel, t0_ns + np.round(np.arange(samples) * 1e9 / rate_hz).astype(np.int64)
