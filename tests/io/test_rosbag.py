"""ROS bags in: ROS 1 .bag, ROS 2 folders (sqlite3, mcap) and a lone .mcap, built here with rosbags."""

from __future__ import annotations

import numpy as np
import pytest
from bags import simulated_imu, write_ros1_bag, write_ros2_bag

from vgyro_gui.errors import DataError
from vgyro_gui.io.rosbag import imu_topics, is_bag, read_bag, rostopic_of
from vgyro_gui.io.sources import open_recording

RATE = 200.0


@pytest.fixture(scope="module")
def imu():
    return simulated_imu(400, RATE, seed=5)


def _check(recording, imu, names=("gyro_x", "gyro_y", "gyro_z")):
    rates, accel, _ = imu
    assert recording.names == names
    np.testing.assert_allclose(recording.gyros[:, :3], np.degrees(rates), rtol=1e-12)
    np.testing.assert_allclose(recording.aux[f"acc_z{names[0][6:]}"], accel[:, 2], rtol=1e-12)
    np.testing.assert_allclose(recording.t, np.arange(400) / RATE, atol=1e-12)
    assert recording.rate_hz == pytest.approx(RATE, rel=1e-9)
    assert recording.units == "rad/s" and not recording.gaps and not recording.warnings


@pytest.mark.parametrize("kind", ["ros1", "sqlite3", "mcap-folder", "mcap-file"])
def test_every_bag_kind_reads_the_same(tmp_path, imu, kind):
    if kind == "ros1":
        path = write_ros1_bag(tmp_path / "imu.bag", {"/imu0": imu})
    else:
        storage = "sqlite3" if kind == "sqlite3" else "mcap"
        path = write_ros2_bag(tmp_path / "bag", {"/imu0": imu}, storage=storage)
        if kind == "mcap-file":
            path = next(path.glob("*.mcap"))
    assert is_bag(path) and imu_topics(path) == ("/imu0",)
    recording = read_bag(path)
    _check(recording, imu)
    assert rostopic_of(recording) == "/imu0" and rostopic_of(recording, "gyro_x") == "/imu0"


def test_topics_are_picked_and_aligned_by_stamps(tmp_path, imu):
    rates, accel, stamps = imu
    keep = np.ones(400, bool)
    keep[[10, 11, 300]] = False  # /imu1 lost three messages; its stamps are 1 ms late
    late = (rates[keep] * 2, accel[keep], stamps[keep] + 1_000_000)
    path = write_ros2_bag(tmp_path / "two", {"/imu0": imu, "/imu1": late}, extra_topic=True)
    assert imu_topics(path) == ("/imu0", "/imu1")
    only = read_bag(path, "/imu1")
    assert only.names == ("gyro_x", "gyro_y", "gyro_z") and only.samples == 397 and len(only.gaps) == 2
    both = read_bag(path)
    assert both.names[:3] == ("gyro_x:/imu0", "gyro_y:/imu0", "gyro_z:/imu0") and both.n_gyros == 6
    assert both.samples == 397 and any("3 of 400 /imu0 messages dropped" in w for w in both.warnings)
    np.testing.assert_allclose(both.gyros[:, 3:], 2 * both.gyros[:, :3])  # matched sample by sample
    assert rostopic_of(both, "gyro_y:/imu1") == "/imu1" and rostopic_of(both) is None
    assert "acc_x:/imu1" in both.aux


def test_different_rates_are_refused(tmp_path, imu):
    rates, accel, stamps = imu
    path = write_ros2_bag(tmp_path / "rates", {"/a": imu, "/b": (rates[::2], accel[::2], stamps[::2])})
    message = r"rates: topics /a \(200 Hz\) and /b \(100 Hz\) have different rates"
    with pytest.raises(DataError, match=message):
        read_bag(path)
    assert read_bag(path, ["/b"]).rate_hz == pytest.approx(100.0)


def test_errors_name_the_file(tmp_path, imu):
    path = write_ros2_bag(tmp_path / "b", {"/imu0": imu}, extra_topic=True)
    with pytest.raises(DataError, match=r"b: topic /chatter is std_msgs/msg/String, not sensor_msgs/Imu"):
        read_bag(path, "/chatter")
    with pytest.raises(DataError, match=r"b: topic /nope is not in the bag \(the Imu topics are /imu0\)"):
        read_bag(path, "/nope")
    rates, accel, stamps = imu
    none = write_ros1_bag(tmp_path / "none.bag", {})
    with pytest.raises(DataError, match=r"none\.bag: no sensor_msgs/Imu topic \(the topics are: none\)"):
        read_bag(none)
    bad = tmp_path / "bad.bag"
    bad.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 8)
    with pytest.raises(DataError, match=r"bad\.bag: not a readable ROS bag"):
        read_bag(bad)
    good = write_ros1_bag(tmp_path / "cut.bag", {"/imu0": imu})
    cut = tmp_path / "cut2.bag"
    cut.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    with pytest.raises(DataError, match=r"cut2\.bag: (not a readable|corrupt) ROS bag"):
        read_bag(cut)
    mcap = tmp_path / "junk.mcap"
    mcap.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 100)
    with pytest.raises(DataError, match=r"junk\.mcap: not a readable ROS bag"):
        read_bag(mcap)
    with pytest.raises(DataError, match=r"missing\.bag: no such file"):
        read_bag(tmp_path / "missing.bag")


def test_unset_header_stamps_use_the_receive_times(tmp_path, imu):
    rates, accel, stamps = imu
    topics = {"/imu": (rates, accel, np.zeros_like(stamps))}
    path = write_ros1_bag(tmp_path / "zero.bag", topics, received_ns=stamps)
    recording = read_bag(path)
    assert any("no header stamps (all zero)" in w for w in recording.warnings)
    assert recording.rate_hz == pytest.approx(RATE, rel=1e-9)


def test_open_recording_dispatches_and_refuses_what_does_not_apply(tmp_path, imu):
    path = write_ros2_bag(tmp_path / "b", {"/imu0": imu})
    assert open_recording(path, topic="/imu0").samples == 400
    with pytest.raises(DataError, match="--time-unit/--time-column/--gyro-columns do not apply"):
        open_recording(path, units="deg/s")
    csv = tmp_path / "r.csv"
    csv.write_text("gyro1\n1\n2\n3\n")
    assert open_recording(csv).samples == 3
    with pytest.raises(DataError, match=r"r\.csv: --topic applies to ROS bags"):
        open_recording(csv, topic="/imu0")


def test_bulk_decoding_equals_rosbags_message_by_message(tmp_path, imu, monkeypatch):
    from vgyro_gui.io import imu_decode

    bags = [write_ros1_bag(tmp_path / "a.bag", {"/imu": imu}), write_ros2_bag(tmp_path / "b", {"/imu": imu})]
    bulk = [read_bag(p) for p in bags]
    monkeypatch.setattr(imu_decode, "decode_block", lambda *args: None)  # rosbags for every message
    for path, fast in zip(bags, bulk):
        slow = read_bag(path)
        np.testing.assert_array_equal(fast.gyros, slow.gyros)
        np.testing.assert_array_equal(fast.t, slow.t)
        np.testing.assert_array_equal(fast.aux["acc_y"], slow.aux["acc_y"])


def test_frame_ids_of_different_lengths_are_decoded_too(tmp_path, imu):
    from bags import IMU, _typestore, imu_messages
    from rosbags.rosbag2 import Writer

    store = _typestore()
    rates, accel, stamps = imu
    with Writer(tmp_path / "mixed", version=9) as writer:
        conn = writer.add_connection("/imu", IMU, typestore=store)
        for k, (msg, s) in enumerate(zip(imu_messages(store, rates, accel, stamps), stamps)):
            msg.header.frame_id = "imu" + "x" * (k % 5)  # the layout changes from message to message
            writer.write(conn, int(s), store.serialize_cdr(msg, IMU))
    _check(read_bag(tmp_path / "mixed"), imu)


@pytest.mark.parametrize("kind", ["ros1", "mcap-folder"])
def test_a_bag_reports_its_progress_and_can_be_cancelled(tmp_path, kind, monkeypatch):
    from vgyro_gui.core.progress import Cancelled
    from vgyro_gui.io import rosbag

    monkeypatch.setattr(rosbag, "_REPORT_EVERY", 100)
    data = simulated_imu(1000, RATE, seed=6)
    if kind == "ros1":
        path = write_ros1_bag(tmp_path / "imu.bag", {"/a": data, "/b": data})
    else:
        path = write_ros2_bag(tmp_path / "bag", {"/a": data, "/b": data}, storage="mcap")
    seen = []
    recording = open_recording(path, progress=seen.append)
    assert recording.samples == 1000
    assert seen == [k / 20 for k in range(1, 21)]  # 2,000 messages of the two topics, every 100

    def stop(fraction):
        if fraction >= 0.5:
            raise Cancelled()

    with pytest.raises(Cancelled):
        open_recording(path, progress=stop)
    with pytest.raises(Cancelled):  # returning False cancels too, as for a CSV
        open_recording(path, progress=lambda fraction: fraction < 0.25)
