"""Two copies of one sensor are refused with one line naming every pair (vgyro_gui.core.duplicates)."""

from __future__ import annotations

from bags import simulated_imu, write_ros2_bag

from vgyro_gui.cli import main


def test_a_bag_with_one_imu_under_two_topics_names_the_pair(capsys, tmp_path):
    imu = simulated_imu(2000, 100.0, seed=4)
    bag = write_ros2_bag(tmp_path / "bag", {"/imu/a": imu, "/imu/b": imu}, storage="mcap")
    assert main(["fuse", str(bag)]) == 2
    _, err = capsys.readouterr()
    assert "Traceback" not in err
    pairs = ", ".join(f"gyro_{a}:/imu/a and gyro_{a}:/imu/b (+1.0000, 100.0%)" for a in "xyz")
    assert err.strip().splitlines()[-1] == (
        f"error: {bag}: {pairs} look like the same sensor recorded twice (in brackets, at rest: the "
        "correlation of the sample-to-sample differences, the equal changing samples): the filters "
        "cannot weigh them apart; fuse distinct gyros (--gyro-columns, or one ROS topic with --topic)"
    )
