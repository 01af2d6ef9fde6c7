"""A topic named many times (``--topic`` repeated 2,000 times) is read once, not an IndexError."""

from __future__ import annotations

from bags import simulated_imu, write_ros1_bag

from vgyro_gui.io.rosbag import read_bag


def test_a_topic_repeated_is_read_once(tmp_path):
    path = write_ros1_bag(tmp_path / "imu.bag", {"/imu": simulated_imu(300, 100.0)})
    recording = read_bag(path, ["/imu"] * 2000)
    assert recording.names == ("gyro_x", "gyro_y", "gyro_z") and recording.samples == 300
