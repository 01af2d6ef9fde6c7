"""A ROS 2 bag folder's ``metadata.yaml``, read and checked before ``rosbags`` opens the bag.

``rosbags`` reads ``metadata.yaml`` whole, with no limit on its size or nesting, and looks its keys up
without checking their types: a FIFO there hangs it, ``/dev/zero`` fills the memory, a deeply nested
document dies of a ``RecursionError``, a list where a number belongs of a ``TypeError`` deep inside.
:func:`check_metadata` reads it first through :func:`vgyro_gui.io.files.read_yaml` (a regular file
of at most :data:`METADATA_MAX_BYTES`, at most :data:`METADATA_MAX_VALUES` values, nested at most
:data:`~vgyro_gui.io.files.JSON_MAX_DEPTH` deep) and checks every key ``rosbags`` reads (presence and
type), and that each storage file it lists is a regular file in the folder: any failure is one
:class:`~vgyro_gui.errors.DataError` naming the file and the key.

The bounds: a real ``metadata.yaml`` holds ~15 values per topic (its QoS profiles) and ~5 per
storage file; 200,000 values is 10,000 topics or files, far beyond any bag recorded, and 4 MB is
ten times the text of that many.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path, PurePath
from typing import Any

from vgyro_gui.errors import DataError
from vgyro_gui.io.files import check_readable, read_yaml

#: the largest metadata.yaml read, bytes (see the module docstring)
METADATA_MAX_BYTES = 4 * 1024 * 1024
#: the most values in a metadata.yaml (see the module docstring)
METADATA_MAX_VALUES = 200_000
#: the top-level key of a ROS 2 bag's metadata
TOP = "rosbag2_bagfile_information"


def _at(table: Any, key: str, kind: type | tuple[type, ...], source: Path, where: str) -> Any:
    """``table[key]`` if ``table`` is a mapping holding a ``kind`` there; a one-line DataError otherwise."""
    path = f"{where}.{key}" if where else key
    if not isinstance(table, Mapping):
        raise DataError(f"{source}: {where or 'the document'} is not a table of keys (a metadata.yaml?)")
    if key not in table:
        raise DataError(f"{source}: {path} is missing (a ROS 2 bag's metadata.yaml has it)")
    value = table[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is int):
        names = " or ".join(k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,)))
        raise DataError(f"{source}: {path} is {type(value).__name__}, not {names}")
    return value


def check_metadata(folder: str | Path) -> dict[str, Any]:
    """The checked ``rosbag2_bagfile_information`` table of the ROS 2 bag in ``folder``.

    Raises
    ------
    DataError
        One line naming ``folder/metadata.yaml`` and the key: not a regular file, too large, too
        deep or too many values, not YAML, a key missing or of the wrong type, or a storage file
        that is missing or not a regular file.
    """
    folder = Path(folder)
    source = folder / "metadata.yaml"
    document = read_yaml(
        source, "ROS 2 bag metadata", max_bytes=METADATA_MAX_BYTES, max_values=METADATA_MAX_VALUES
    )
    info = _at(document, TOP, Mapping, source, "")
    _at(info, "version", int, source, TOP)
    _at(info, "storage_identifier", str, source, TOP)
    _at(info, "message_count", int, source, TOP)
    _at(_at(info, "duration", Mapping, source, TOP), "nanoseconds", int, source, f"{TOP}.duration")
    start = _at(info, "starting_time", Mapping, source, TOP)
    _at(start, "nanoseconds_since_epoch", int, source, f"{TOP}.starting_time")
    for key in ("compression_format", "compression_mode"):
        if info.get(key) is not None:
            _at(info, key, str, source, TOP)
    topics = _at(info, "topics_with_message_count", list, source, TOP)
    for index, entry in enumerate(topics):
        where = f"{TOP}.topics_with_message_count[{index}]"
        _at(entry, "message_count", int, source, where)
        meta = _at(entry, "topic_metadata", Mapping, source, where)
        for key in ("name", "type", "serialization_format"):
            _at(meta, key, str, source, f"{where}.topic_metadata")
        if "offered_qos_profiles" in meta:
            _at(meta, "offered_qos_profiles", (str, list), source, f"{where}.topic_metadata")
    files = _at(info, "relative_file_paths", list, source, TOP)
    for index, name in enumerate(files):
        if not isinstance(name, str):
            raise DataError(f"{source}: {TOP}.relative_file_paths[{index}] is {type(name).__name__}, not str")
        check_readable(folder / PurePath(name).name, "ROS 2 bag storage")
    return dict(info)
