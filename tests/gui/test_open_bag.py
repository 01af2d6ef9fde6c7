"""The main window opens ROS bags; with several Imu topics it asks which (a real dialog, answered)."""

from __future__ import annotations

from bags import simulated_imu, write_ros2_bag
from dialogs import when_shown

from vgyro_gui.gui.topic_dialog import TopicDialog


def _answer(row: int | None) -> None:
    """Pick ``row`` in the topic dialog when it shows (None: cancel)."""

    def act(dialog):
        if row is None:
            dialog.reject()
        else:
            dialog.choices.setCurrentRow(row)
            dialog.accept()

    when_shown(TopicDialog, act)


def test_a_bag_with_two_topics_asks_and_opens_the_choice(qtbot, tmp_path, main_window):
    imu = simulated_imu(2000, 100.0, seed=4)
    bag = write_ros2_bag(tmp_path / "bag", {"/imu/a": imu, "/imu/b": imu}, storage="mcap")
    _answer(2)  # the second topic
    main_window.open_file(str(bag))
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=20000)
    recording = main_window.recording
    assert recording.names == ("gyro_x", "gyro_y", "gyro_z") and "rostopic: /imu/b" in recording.comments
    qtbot.waitUntil(lambda: main_window.allan_tab.analysis is not None, timeout=30000)

    _answer(0)  # all topics, aligned
    main_window.open_file(str(bag))
    qtbot.waitUntil(lambda: main_window.recording is not recording, timeout=20000)
    both = main_window.recording
    assert both.n_gyros == 6

    _answer(None)  # cancelled: nothing is read
    main_window.open_file(str(bag))
    qtbot.wait(300)
    assert main_window.recording is both


def test_a_corrupt_bag_says_why_and_a_single_topic_bag_opens_without_asking(qtbot, tmp_path, main_window):
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"#ROSBAG V2.0\n" + b"\x01" * 64)
    main_window.open_file(str(junk))  # first: the worker pool is free (no analysis queued before it)
    qtbot.waitUntil(lambda: main_window.error_dialog is not None, timeout=20000)
    assert "junk.bag: not a readable ROS bag" in main_window.error_dialog.text()
    main_window.error_dialog.accept()
    bag = write_ros2_bag(tmp_path / "one", {"/imu": simulated_imu(500, 100.0)})
    main_window.open_file(str(bag))
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=20000)
    assert main_window.recording.n_gyros == 3
