"""Reading input files safely: only regular files, bounded in size, never blocking; JSON with limits.

Every file vgyro reads (recordings, ``--params`` documents, sessions, sidecars) comes through here:

- :func:`check_readable` refuses what is not a regular file (a FIFO would block forever, a character
  device such as ``/dev/zero`` or ``/dev/urandom`` never ends, a socket cannot be read as a file)
  before anything is opened, with a one-line :class:`~vgyro_gui.errors.DataError`. A directory is
  accepted only where the caller reads directories (a ROS 2 bag: ``metadata.yaml`` inside).
- :func:`read_bounded` reads at most ``limit`` bytes, and refuses a file that is larger up front;
  :func:`open_bounded` is the same check for a reader that takes the open file (the ``.npz``
  reader: its arrays are read from the file, not from a copy of it). The file is opened with
  ``O_NONBLOCK`` so that a FIFO swapped in after the check cannot hang it.
- :func:`read_json`, :func:`read_toml` (:func:`read_document` picks by suffix) and :func:`read_yaml`
  (a ROS 2 bag's ``metadata.yaml``) accept a UTF-8
  byte-order mark, and refuse documents larger than :data:`JSON_MAX_BYTES` (or the caller's limit),
  nested deeper than :data:`JSON_MAX_DEPTH` (Python's parsers would otherwise die of a
  ``RecursionError`` on 100,000 brackets) or holding more than :data:`DOCUMENT_MAX_VALUES` values
  (:func:`check_shape`, which names the key where the limit was passed).
- :func:`open_regular` opens a regular file without blocking, for readers that stream
  (:mod:`.csv_stream`); :func:`available_memory` is what they may fill (``MemAvailable``, and the
  room under ``ulimit -v`` or a cgroup limit).
- :func:`recording_byte_limit` is the largest ``.npz`` recording this machine can load: read from
  the open file an uncompressed archive peaks at ~1.75x its arrays' float64 size (1e7 x 3 measured),
  but a compressed one may expand, so a file of ``S`` bytes is allowed up to ``8 S`` bytes of
  memory; it must fit in the memory available.
"""

from __future__ import annotations

import errno
import json
import os
import re
import stat
import tomllib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from vgyro_gui.errors import DataError

#: the largest --params, session or sidecar document read, bytes (real ones are a few hundred kB)
JSON_MAX_BYTES = 64 * 1024 * 1024
#: the deepest nesting of objects and lists accepted in a JSON document (vgyro writes 5 levels)
JSON_MAX_DEPTH = 64
#: the most values (numbers, strings, lists, tables) in a document: a sidecar of a day's recording with
#: a gap every 10 s holds ~50,000; a session or an analysis with every curve far fewer
DOCUMENT_MAX_VALUES = 2_000_000
#: memory an .npz recording of S bytes may need while it is loaded, as a multiple of S (see module doc)
LOAD_MEMORY_FACTOR = 8
#: a JSON string, escapes included
#: (the "unrolled loop" form: a 20 MB string costs 0.1 s and no memory; ``(?:[^"\\]|\\.)*`` took
#: 3 s and 2.8 GB, one backtracking entry per character)
_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"', re.DOTALL)
#: a TOML string (basic, literal, multi-line) or comment: brackets inside do not nest
_TOML_QUOTED = re.compile(  # unrolled loops, as _STRING: no backtracking entry per character
    r'"""[^\\"]*(?:(?:\\.|"(?!""))[^\\"]*)*"""|\'\'\'.*?\'\'\'|"[^"\\\n]*(?:\\.[^"\\\n]*)*"|\'[^\'\n]*\'|#[^\n]*',
    re.DOTALL,
)
#: everything but brackets
_NOT_BRACKET = re.compile(r"[^\[\]{}]+")
#: memory assumed when the system does not say how much is available, bytes
_FALLBACK_AVAILABLE = 2 * 1024**3


def kind_of(mode: int) -> str:
    """What a file that is not regular is, for messages (``'a FIFO (named pipe)'``...)."""
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def is_ros2_bag(path: Path) -> bool:
    """Whether ``path`` is a directory holding a ROS 2 bag (its ``metadata.yaml``)."""
    return path.is_dir() and os.path.lexists(path / "metadata.yaml")  # checked when read (rosbag_metadata)


def check_readable(
    path: str | os.PathLike[str], what: str = "file", *, bag_ok: bool = False
) -> os.stat_result:
    """The ``stat`` of ``path`` if vgyro may read it; a one-line DataError otherwise.

    Parameters
    ----------
    path : path-like
        The file named by the user.
    what : str
        What the file should be, for the message ("recording", "session"...).
    bag_ok : bool
        Accept a directory that is a ROS 2 bag.
    """
    name = str(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise DataError(f"{name}: no such file") from None
    except PermissionError:
        raise DataError(f"{name}: permission denied") from None
    except OSError as exc:
        raise DataError(f"{name}: cannot read: {exc.strerror or exc}") from None
    if stat.S_ISREG(info.st_mode):
        return info
    if stat.S_ISDIR(info.st_mode):
        if bag_ok and is_ros2_bag(Path(path)):
            return info
        raise DataError(f"{name}: is a directory, not a {what} file")
    raise DataError(f"{name}: is {kind_of(info.st_mode)}, not a {what} file (only regular files are read)")


def megabytes(size: int) -> str:
    """``size`` bytes as text, e.g. ``'412.3 MB'``."""
    return f"{size / 1e6:.4g} MB"


@contextmanager
def open_regular(path: str | os.PathLike[str], what: str = "file") -> Iterator[tuple[BinaryIO, int]]:
    """Open the regular file ``path`` for reading, without blocking: ``(stream, size in bytes)``.

    The size is the file's when it was opened; a reader reads no more than that (a recording still
    being written is read as it was).

    Raises
    ------
    DataError
        For a missing, unreadable or non-regular file (see :func:`check_readable`); a FIFO swapped
        in after the check cannot hang it (``O_NONBLOCK``).
    """
    name = str(path)
    info = check_readable(path, what)
    try:
        descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except PermissionError:
        raise DataError(f"{name}: permission denied") from None
    except OSError as exc:
        raise DataError(f"{name}: cannot read: {exc.strerror or exc}") from None
    with os.fdopen(descriptor, "rb") as stream:
        if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):  # replaced since the check
            raise DataError(f"{name}: not a regular {what} file (only regular files are read)")
        try:
            yield stream, info.st_size
        except OSError as exc:
            if exc.errno == errno.EAGAIN:
                raise DataError(f"{name}: not a regular {what} file (it would block)") from None
            raise DataError(f"{name}: cannot read: {exc.strerror or exc}") from None


@contextmanager
def open_bounded(path: str | os.PathLike[str], limit: int, what: str = "file") -> Iterator[BinaryIO]:
    """Open the regular file ``path`` for reading (:func:`open_regular`), refused up front when it
    holds more than ``limit`` bytes.

    Raises
    ------
    DataError
        For a missing, unreadable or non-regular file, or one larger than ``limit`` bytes.
    """
    info = check_readable(path, what)
    if info.st_size > limit:
        raise DataError(
            f"{path}: {megabytes(info.st_size)}, more than the {megabytes(limit)} a {what} may have here"
        )
    with open_regular(path, what) as (stream, _size):
        yield stream


def read_bounded(path: str | os.PathLike[str], limit: int, what: str = "file") -> bytes:
    """The bytes of the regular file ``path``, refused up front when it holds more than ``limit``.

    Raises
    ------
    DataError
        For a missing, unreadable or non-regular file, or one larger than ``limit`` bytes. A file
        that grows while it is read (a recording still being written) is read as it was at the start.
    """
    with open_bounded(path, limit, what) as stream:
        size = os.fstat(stream.fileno()).st_size
        try:
            return stream.read(min(size, limit))
        except MemoryError:
            raise DataError(f"{path}: {megabytes(size)}, more than the memory free to read it") from None


def available_memory() -> int:
    """Bytes of memory a new allocation can have now, best effort.

    The least of: ``MemAvailable`` (Linux, else the free pages), the room left under the address
    space limit (``ulimit -v``, ``RLIMIT_AS``) and under a cgroup v2 memory limit (containers).
    """
    room: list[int | None] = [_meminfo_available()]
    try:
        import resource

        limit = resource.getrlimit(resource.RLIMIT_AS)[0]
        if limit != resource.RLIM_INFINITY:
            room.append(max(0, limit - _status_bytes("VmSize")))
    except (ImportError, OSError, ValueError):
        pass
    room.append(_cgroup_room())
    return min(r for r in room if r is not None)


def _meminfo_available() -> int:
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return _FALLBACK_AVAILABLE


def _status_bytes(key: str) -> int:
    """A ``kB`` figure of ``/proc/self/status`` in bytes (0 when unknown)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return 0


def _cgroup_room() -> int | None:
    """Bytes left under this process's cgroup v2 ``memory.max``, or None without a limit."""
    try:
        with open("/proc/self/cgroup", encoding="ascii") as cgroup:
            relative = next(line.split(":", 2)[2].strip() for line in cgroup if line.startswith("0::"))
        folder = Path("/sys/fs/cgroup") / relative.lstrip("/")
        limit = (folder / "memory.max").read_text().strip()
        if limit == "max":
            return None
        return max(0, int(limit) - int((folder / "memory.current").read_text()))
    except (OSError, ValueError, StopIteration):
        return None


def recording_byte_limit() -> int:
    """The largest ``.npz`` recording that can be read with the memory available now, bytes."""
    return max(1, available_memory() // LOAD_MEMORY_FACTOR)


def _depth(text: str) -> int:
    """The deepest nesting of ``[`` and ``{`` in a JSON text, outside strings (an upper bound)."""
    brackets = np.frombuffer(_NOT_BRACKET.sub("", _STRING.sub("", text)).encode("ascii"), dtype=np.uint8)
    if not len(brackets):
        return 0
    steps = np.where((brackets == ord("[")) | (brackets == ord("{")), 1, -1)
    return int(np.cumsum(steps).max())


def _decoded(path: str | os.PathLike[str], what: str, max_bytes: int) -> str:
    """The UTF-8 text (a byte-order mark accepted) of the regular file ``path``, read bounded."""
    data = read_bounded(path, max_bytes, what)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise DataError(f"{path}: not a {what} file (not UTF-8 text)") from None


def _shallow_text(path: str | os.PathLike[str], what: str, max_bytes: int, max_depth: int) -> str:
    """:func:`_decoded`'s text of a TOML or YAML file, refused when its brackets (outside quoted
    strings and comments) nest deeper than ``max_depth``."""
    text = _decoded(path, what, max_bytes)
    if _depth(_TOML_QUOTED.sub("", text)) > max_depth:
        raise DataError(f"{path}: nested more than {max_depth} levels deep, not a {what} file")
    return text


def _key_text(key: object) -> str:
    """A key for a message: a list index as ``[3]``, a table key as ``.name`` (long ones cut)."""
    if isinstance(key, int):
        return f"[{key}]"
    text = str(key)
    return "." + (text if len(text) <= 40 else text[:37] + "...")


def check_shape(
    document: Any,
    source: str | os.PathLike[str],
    what: str = "document",
    *,
    max_depth: int = JSON_MAX_DEPTH,
    max_values: int = DOCUMENT_MAX_VALUES,
) -> Any:
    """``document`` (parsed JSON or TOML) if it is nested at most ``max_depth`` deep and holds at
    most ``max_values`` values (containers included); walked without recursion.

    Raises
    ------
    DataError
        One line naming ``source`` and the key where a limit was passed (``fields[3].name``).
    """
    stack: list[tuple[Any, str, int]] = [(document, "", 0)]
    count = 0
    while stack:
        value, where, depth = stack.pop()
        count += 1
        if count > max_values:
            raise DataError(
                f"{source}: {where.lstrip('.') or 'top'}: more than {max_values} values, not a {what}"
            )
        if depth > max_depth:
            raise DataError(
                f"{source}: {where.lstrip('.')}: nested more than {max_depth} levels deep, not a {what}"
            )
        if isinstance(value, dict):
            stack.extend((item, where + _key_text(key), depth + 1) for key, item in value.items())
        elif isinstance(value, list):
            stack.extend((item, where + _key_text(index), depth + 1) for index, item in enumerate(value))
    return document


def read_json(
    path: str | os.PathLike[str],
    what: str = "JSON",
    *,
    max_bytes: int = JSON_MAX_BYTES,
    max_depth: int = JSON_MAX_DEPTH,
    max_values: int = DOCUMENT_MAX_VALUES,
) -> Any:
    """The JSON document in the file ``path``, read with :func:`read_bounded` and checked.

    A UTF-8 byte-order mark is accepted. ``NaN`` and ``Infinity`` (not JSON) are refused.

    Raises
    ------
    DataError
        One line naming the file: not a regular file, too large, not UTF-8, nested deeper than
        ``max_depth``, more than ``max_values`` values (:func:`check_shape`), or not JSON (with the
        line and column).
    """
    name = str(path)
    text = _decoded(path, what, max_bytes)
    if _depth(text) > max_depth:
        raise DataError(f"{name}: nested more than {max_depth} levels deep, not a {what} file")

    def refuse(constant: str) -> None:
        raise ValueError(f"{constant} is not a JSON number")

    try:
        document = json.loads(text, parse_constant=refuse)
    except json.JSONDecodeError as exc:
        raise DataError(f"{name} line {exc.lineno} column {exc.colno}: not JSON: {exc.msg}") from None
    except (ValueError, RecursionError) as exc:
        raise DataError(f"{name}: not a {what} file ({exc})") from None
    return check_shape(document, name, what, max_depth=max_depth, max_values=max_values)


def read_toml(
    path: str | os.PathLike[str],
    what: str = "TOML",
    *,
    max_bytes: int = JSON_MAX_BYTES,
    max_depth: int = JSON_MAX_DEPTH,
    max_values: int = DOCUMENT_MAX_VALUES,
) -> dict[str, Any]:
    """The TOML document in the file ``path``, read with :func:`read_bounded` and checked as
    :func:`read_json` does (``tomllib`` has no depth limit of its own: brackets are counted before
    it parses, dotted keys after, by :func:`check_shape`).

    Raises
    ------
    DataError
        One line naming the file: as :func:`read_json`, or not TOML (with the parser's line and column).
    """
    name = str(path)
    text = _shallow_text(path, what, max_bytes, max_depth)
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        label = Path(path).suffix.lstrip(".") or "TOML"  # "not a valid toml frame description", as before
        raise DataError(f"{name}: not a valid {label} {what}: {exc}") from None
    except RecursionError:
        raise DataError(f"{name}: nested too deep, not a {what} file") from None
    return check_shape(document, name, what, max_depth=max_depth, max_values=max_values)


def read_document(
    path: str | os.PathLike[str],
    what: str,
    *,
    max_bytes: int = JSON_MAX_BYTES,
    max_values: int = DOCUMENT_MAX_VALUES,
) -> Any:
    """:func:`read_json` for a ``.json`` file, else :func:`read_toml`."""
    reader = read_json if Path(path).suffix.lower() == ".json" else read_toml
    return reader(path, what, max_bytes=max_bytes, max_values=max_values)


def read_yaml(
    path: str | os.PathLike[str],
    what: str = "YAML",
    *,
    max_bytes: int = JSON_MAX_BYTES,
    max_depth: int = JSON_MAX_DEPTH,
    max_values: int = DOCUMENT_MAX_VALUES,
) -> Any:
    """The YAML document in the file ``path`` (``ruamel.yaml``'s safe loader, as ``rosbags`` reads a
    ROS 2 ``metadata.yaml``), read with :func:`read_bounded` and checked as :func:`read_json` does:
    flow brackets are counted before it parses (quoted strings and comments left out), block nesting
    is caught as the parser's ``RecursionError``, and the document's depth and values after it
    (:func:`check_shape`; an alias is walked at each place it is used, so an alias bomb passes the
    value limit and is refused).

    Raises
    ------
    DataError
        One line naming the file: as :func:`read_json`, or not YAML (with the parser's line).
    """
    from ruamel.yaml import YAML
    from ruamel.yaml.error import YAMLError

    name = str(path)
    text = _shallow_text(path, what, max_bytes, max_depth)
    try:
        document = YAML(typ="safe", pure=True).load(text)
    except YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise DataError(f"{name}{where}: not a valid {what} ({problem})") from None
    except RecursionError:
        raise DataError(f"{name}: nested too deep, not a {what} file") from None
    return check_shape(document, name, what, max_depth=max_depth, max_values=max_values)
