"""A ROS 2 bag's metadata.yaml read bounded and checked before rosbags opens it (issue 31): a FIFO, a
device, deep nesting, an alias bomb, too many values, wrong types at the keys rosbags reads and a
storage file that is a FIFO are each one DataError naming the file and the key; a ROS 1 bag that is
a FIFO is refused before rosbags could block on it."""

from __future__ import annotations

import os
import stat

import pytest
from bags import simulated_imu, write_ros2_bag
from ruamel.yaml import YAML

from vgyro_gui.errors import DataError
from vgyro_gui.io.rosbag import read_bag
from vgyro_gui.io.rosbag_metadata import METADATA_MAX_BYTES, METADATA_MAX_VALUES, TOP


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return write_ros2_bag(tmp_path_factory.mktemp("bag") / "b", {"/imu0": simulated_imu(300, 200.0, seed=2)})


def _copy(bag, folder, text: str | None = None):
    """``bag`` copied to ``folder`` (its storage files linked), with ``text`` as its metadata.yaml."""
    folder.mkdir()
    for item in bag.iterdir():
        if item.name != "metadata.yaml":
            os.link(item, folder / item.name)
    (folder / "metadata.yaml").write_text((bag / "metadata.yaml").read_text() if text is None else text)
    return folder


def _metadata(bag) -> dict:
    return YAML(typ="safe", pure=True).load((bag / "metadata.yaml").read_text())


def _dumped(document) -> str:
    from io import StringIO

    out = StringIO()
    YAML(typ="safe", pure=True).dump(document, out)
    return out.getvalue()


def test_a_checked_bag_still_reads(bag, tmp_path):
    assert read_bag(_copy(bag, tmp_path / "ok")).samples == 300


def _refused(folder, *words):
    with pytest.raises(DataError) as error:
        read_bag(folder)
    text = str(error.value)
    assert "\n" not in text and str(folder) in text, text
    for word in words:
        assert word in text, text
    return text


def test_a_metadata_that_is_a_fifo_or_a_device_is_refused(bag, tmp_path):
    fifo = _copy(bag, tmp_path / "fifo")
    (fifo / "metadata.yaml").unlink()
    os.mkfifo(fifo / "metadata.yaml")
    _refused(fifo, "FIFO")
    device = _copy(bag, tmp_path / "device")
    (device / "metadata.yaml").unlink()
    try:
        os.mknod(device / "zero", 0o444 | stat.S_IFCHR, os.makedev(1, 5))
    except PermissionError:
        pytest.skip("mknod needs root")
    (device / "metadata.yaml").symlink_to(device / "zero")
    _refused(device, "character device")


def test_a_huge_deep_or_crowded_metadata_is_refused(bag, tmp_path):
    huge = _copy(bag, tmp_path / "huge")
    with open(huge / "metadata.yaml", "ab") as sparse:
        sparse.truncate(METADATA_MAX_BYTES + 1)
    _refused(huge, "MB")
    _refused(_copy(bag, tmp_path / "flow", "a: " + "[" * 10_000 + "]" * 10_000), "nested")
    block = "".join(" " * i + f"k{i}:\n" for i in range(1500)) + " " * 1500 + "v\n"
    _refused(_copy(bag, tmp_path / "block", block), "nested")
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 10)}]\n" for i in range(8)
    )
    _refused(_copy(bag, tmp_path / "bomb", bomb), f"more than {METADATA_MAX_VALUES} values")


@pytest.mark.parametrize(
    "where, value, words",
    [
        ((), "text", ("rosbag2_bagfile_information",)),
        (("version",), "9", ("version", "str")),
        (("message_count",), [1], ("message_count", "list")),
        (("duration",), 5, ("duration", "int")),
        (("starting_time", "nanoseconds_since_epoch"), None, ("nanoseconds_since_epoch",)),
        (("relative_file_paths",), {"a": 1}, ("relative_file_paths",)),
        (("relative_file_paths", 0), 3, ("relative_file_paths[0]",)),
        (("topics_with_message_count", 0, "topic_metadata", "name"), 7, ("[0].topic_metadata.name",)),
        (("topics_with_message_count", 0, "message_count"), True, ("[0].message_count", "bool")),
        (("topics_with_message_count",), None, ("topics_with_message_count",)),
    ],
)
def test_wrong_types_at_the_keys_rosbags_reads_are_named(bag, tmp_path, where, value, words):
    document = _metadata(bag)
    if not where:
        document[TOP] = value
    else:
        target = document[TOP]
        for key in where[:-1]:
            target = target[key]
        target[where[-1]] = value
    _refused(_copy(bag, tmp_path / "typed", _dumped(document)), *words)


def test_a_missing_key_or_a_storage_file_that_is_a_fifo_is_named(bag, tmp_path):
    document = _metadata(bag)
    del document[TOP]["storage_identifier"]
    _refused(_copy(bag, tmp_path / "missing", _dumped(document)), "storage_identifier is missing")
    piped = _copy(bag, tmp_path / "piped")
    storage = next(item for item in piped.iterdir() if item.name != "metadata.yaml")
    storage.unlink()
    os.mkfifo(storage)
    _refused(piped, storage.name, "FIFO")


def test_a_ros1_bag_that_is_a_fifo_is_refused_at_once(tmp_path):
    os.mkfifo(tmp_path / "x.bag")
    with pytest.raises(DataError, match="x.bag: is a FIFO"):
        read_bag(tmp_path / "x.bag")
