"""A topic named many times (``--topic`` repeated 2,000 times) is one line naming it, not an IndexError."""

from __future__ import annotations

import pytest
from bags import simulated_imu, write_ros1_bag

from vgyro_gui.errors import DataError
from vgyro_gui.io.rosbag import read_bag


def test_a_topic_repeated_is_one_line_naming_it(tmp_path):
    path = write_ros1_bag(tmp_path / "imu.bag", {"/imu": simulated_imu(300, 100.0)})
    with pytest.raises(DataError, match=r"topic /imu given twice") as info:
        read_bag(path, ["/imu"] * 2000)
    assert "\n" not in str(info.value)
    assert read_bag(path, ["/imu"]).samples == 300
