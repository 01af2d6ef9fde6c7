"""Every file vgyro writes (CSV, JSON, yaml, reports, recordings, sessions) goes through here.

What happens is decided by the kind of the final target, after following symlinks:

- **a plain file, or a path that does not exist yet**: written to a temporary file in the target's
  own directory, fsync'ed and renamed over it (:class:`OutputFile`), so a reader never sees half a
  file and a failure (a full disk) leaves the old one as it was. A symlink is kept: the file it
  points to is the one replaced, with its permissions. An existing plain file is replaced only when
  the caller says so (``--force``, or a GUI dialog that asked).
- **a stream**: ``-`` (stdout), a FIFO, a character device or a tty, named directly or through a
  symlink (``/dev/stdout``, ``/dev/fd/N``): written through, in place, with no temporary file and
  no ``--force`` needed. A path that leads to one of this process's own descriptors
  (``/proc/self/fd/N``) writes that descriptor (stdout's is ``sys.stdout``), without reopening it.
- **a directory, a block device, a socket**: refused with a one-line
  :class:`~vgyro_gui.errors.DataError`.

:func:`check_output` is the check a command runs before its work: it also refuses, even with
``--force``, an output that is one of the command's inputs or an input's sidecar (``REC.csv.json``
or ``REC.json`` beside ``REC.csv``). :func:`check_recording_target` is the stricter check of the
live recorder (``vgyro record -o``): it rewrites a sidecar beside its CSV and fsyncs both, so only a
plain file or a new path will do; a device node or a FIFO is refused. The recorder's sidecar is
written by :func:`replace_text` with ``in_place_when_full``: on a full disk it is rewritten in place.
"""

from __future__ import annotations

import errno
import os
import re
import stat
import sys
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from vgyro_gui.errors import DataError
from vgyro_gui.io.files import kind_of

#: what :func:`output_kind` returns
NEW, FILE, STREAM = "new", "file", "stream"
#: symlinks followed before a target is refused as a loop
_MAX_LINKS = 40
#: a path naming a descriptor of a process: /proc/self/fd/N, /proc/PID/fd/N, /dev/fd/N
_DESCRIPTOR = re.compile(r"^/(?:proc/(self|\d+)|dev)/fd/(\d+)$")


def own_descriptor(target: str | os.PathLike[str]) -> int | None:
    """The descriptor of this process that ``target`` names (``-`` is 1, ``/dev/stdout`` is 1 through
    its ``/proc/self/fd/1`` link), or None for any other path."""
    name = os.fspath(target)
    if name == "-":
        return 1
    for _ in range(_MAX_LINKS):
        match = _DESCRIPTOR.match(os.path.normpath(name))
        if match and match.group(1) in (None, "self", str(os.getpid())):
            return int(match.group(2))
        if not os.path.islink(name):
            return None
        link = os.readlink(name)
        name = link if os.path.isabs(link) else os.path.join(os.path.dirname(name), link)
    return None


def output_kind(target: str | os.PathLike[str], option: str = "--output") -> str:
    """:data:`NEW`, :data:`FILE` (an existing plain file) or :data:`STREAM` (stdout, a FIFO, a
    character device), after following symlinks.

    Raises
    ------
    DataError
        For a directory or any other special file, or a path that cannot be looked at.
    """
    if own_descriptor(target) is not None:
        return STREAM
    try:
        info = os.stat(target)
    except FileNotFoundError:
        return NEW
    except OSError as exc:
        raise DataError(f"{target}: cannot write there: {exc.strerror or exc}") from None
    if stat.S_ISREG(info.st_mode):
        return FILE
    if stat.S_ISFIFO(info.st_mode) or stat.S_ISCHR(info.st_mode):
        return STREAM
    if stat.S_ISDIR(info.st_mode):
        raise DataError(f"{target}: is a directory; {option} names the file to write")
    raise DataError(f"{target}: is {kind_of(info.st_mode)}, which vgyro does not write to")


def same_file(first: str | os.PathLike[str], second: str | os.PathLike[str]) -> bool:
    """Whether two paths name the same file (the same inode when both exist, else the same path)."""
    try:
        return os.path.samefile(first, second)
    except OSError:
        return Path(first).resolve() == Path(second).resolve()


def input_sidecars(source: str | os.PathLike[str]) -> tuple[Path, ...]:
    """The names a recording's sidecar may have: ``REC.csv.json`` and ``REC.json`` (the loader's)."""
    from vgyro_gui.io.loader import sidecar_candidates

    return sidecar_candidates(Path(source))


def check_output(
    target: str | os.PathLike[str],
    *,
    force: bool = False,
    inputs: tuple[str | os.PathLike[str] | None, ...] = (),
    option: str = "--output",
) -> Path:
    """``target`` if a command may write it (see the module docstring).

    Parameters
    ----------
    target : path-like
        The output named by the user; ``-`` is stdout.
    force : bool
        Replace an existing plain file.
    inputs : tuple of path-like or None
        The command's input files (None entries are skipped): neither they nor their sidecars may
        be written, even with ``force``.
    option : str
        The option that named ``target``, for the messages.

    Raises
    ------
    DataError
        Naming the file and what to do instead.
    """
    path = Path(target)
    kind = output_kind(target, option)
    if kind == STREAM:
        return path
    for source in inputs:
        if source is None or os.fspath(source) == "-":
            continue
        if same_file(path, source):
            raise DataError(f"{path}: is this command's input; choose another {option}")
        if any(same_file(path, sidecar) for sidecar in input_sidecars(source)):
            raise DataError(f"{path}: is the sidecar of the input {source}; choose another {option}")
    if kind == FILE and not force:
        raise DataError(f"{path}: the file exists (use --force to overwrite it)")
    return path


def check_recording_target(target: str | os.PathLike[str], *, force: bool = False) -> Path:
    """``target`` if the live recorder may create it: a new path, or a plain file with ``force``.

    Raises
    ------
    DataError
        For stdout, a FIFO, a device node, a directory, or an existing file without ``force``.
    """
    kind = output_kind(target, "-o")
    if kind == STREAM:
        raise DataError(
            f"{target}: is a stream (stdout, a FIFO or a device); a recording is written to a regular file"
        )
    if kind == FILE and not force:
        raise DataError(f"{target}: file already exists (use --force to overwrite it)")
    return Path(target)


class DiskFull(DataError):
    """An output could not be written because the disk is full (``ENOSPC``)."""


class OutputFile:
    """An output open for writing: :attr:`stream` to write, then :meth:`commit` (or :meth:`discard`).

    A plain file or a new path is written to a temporary file beside the final target and renamed
    over it on commit; a stream is written through (see the module docstring). As a context manager:
    committed when the block ends normally, discarded when it raises.

    Parameters
    ----------
    target : path-like
        The output; ``-`` is stdout.
    binary : bool
        A binary stream instead of UTF-8 text with ``\\n`` line ends.
    what : str
        What is written, for the messages ("export", "session"...).
    """

    def __init__(self, target: str | os.PathLike[str], *, binary: bool = False, what: str = "file") -> None:
        self.target, self.what, self._binary = Path(target), what, binary
        self._temporary: Path | None = None
        self._final = self.target
        self._mode: int | None = None
        self._borrowed = False  # sys.stdout / sys.stderr: flushed, never closed
        kind = output_kind(target)
        descriptor = own_descriptor(target)
        options: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": "\n"}
        try:
            if descriptor is not None:
                self.stream: IO[Any] = self._own(descriptor, options)
            elif kind == STREAM:
                self.stream = os.fdopen(
                    os.open(target, os.O_WRONLY | getattr(os, "O_NOCTTY", 0)), self._m, **options
                )
                if stat.S_ISREG(os.fstat(self.stream.fileno()).st_mode):  # swapped since the check
                    self.stream.close()
                    raise DataError(f"{target}: changed while it was opened; write it again")
            else:
                self._final = Path(os.path.realpath(target))
                if kind == FILE:
                    self._mode = stat.S_IMODE(os.stat(self._final).st_mode)
                self._temporary = self._final.with_name(f".{self._final.name}.{os.getpid()}.tmp")
                self.stream = open(self._temporary, self._m, **options)
        except OSError as exc:
            raise self._error(exc) from None

    @property
    def _m(self) -> str:
        return "wb" if self._binary else "w"

    def _own(self, descriptor: int, options: dict[str, Any]) -> IO[Any]:
        """A stream on this process's ``descriptor``: ``sys.stdout``/``sys.stderr`` for 1 and 2."""
        own = {1: sys.stdout, 2: sys.stderr}.get(descriptor)
        if own is not None:
            self._borrowed = True
            own.flush()
            return own.buffer if self._binary else own
        return os.fdopen(os.dup(descriptor), self._m, **options)

    def _error(self, exc: OSError) -> DataError:
        kind = DiskFull if exc.errno == errno.ENOSPC else DataError
        return kind(f"{self.target}: cannot write the {self.what}: {exc.strerror or exc}")

    def commit(self) -> Path:
        """Finish the output: flush it; a file is fsync'ed and renamed into place. Returns the target."""
        try:
            self.stream.flush()
            if self._borrowed:
                return self.target
            if self._temporary is not None:
                os.fsync(self.stream.fileno())
            self.stream.close()
            if self._temporary is not None:
                if self._mode is not None:
                    os.chmod(self._temporary, self._mode)
                os.replace(self._temporary, self._final)
        except OSError as exc:
            self.discard()
            raise self._error(exc) from None
        return self.target

    def discard(self) -> None:
        """Drop what was written to a file (the target is left as it was); a stream is closed."""
        if not self._borrowed:
            try:
                self.stream.close()
            except OSError:
                pass
        if self._temporary is not None:
            self._temporary.unlink(missing_ok=True)

    def __enter__(self) -> OutputFile:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, trace: TracebackType | None
    ) -> None:
        if kind is None:
            self.commit()
            return
        self.discard()
        if isinstance(exc, OSError):
            raise self._error(exc) from None


def write_output(
    target: str | os.PathLike[str],
    write: Callable[[IO[Any]], object],
    *,
    binary: bool = False,
    what: str = "file",
) -> Path:
    """Call ``write(stream)`` on the output ``target`` (an :class:`OutputFile`) and commit it.

    Raises
    ------
    DataError
        Naming ``target`` and the reason, when it cannot be written; a file is then left as it was.
    """
    with OutputFile(target, binary=binary, what=what) as output:
        write(output.stream)
    return Path(target)


def replace_text(
    target: str | os.PathLike[str], text: str, *, what: str = "file", in_place_when_full: bool = False
) -> Path:
    """Write ``text`` to ``target`` as :func:`write_output` does (a file replaced atomically, a
    stream written through), fsync'ed.

    ``in_place_when_full``: when the disk is full (``ENOSPC``: the temporary file finds no room) and
    ``target`` is a plain file already, rewrite it in place instead, truncated first so that its
    own blocks are the room (the live recorder's sidecar, a few hundred bytes rewritten every
    second beside a CSV that filled the disk: its counters and ``complete`` must still reach it).
    A crash during that rewrite may leave it cut short; the CSV it describes is not touched.

    Raises
    ------
    DataError
        Naming ``target`` and the reason (:class:`DiskFull` for a full disk).
    """
    try:
        return write_output(target, lambda stream: stream.write(text), what=what)
    except DiskFull:
        if not (in_place_when_full and os.path.isfile(target)):
            raise
    try:
        with open(os.path.realpath(target), "w", encoding="utf-8", newline="\n") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
    except OSError as exc:
        kind = DiskFull if exc.errno == errno.ENOSPC else DataError
        raise kind(f"{target}: cannot write the {what}: {exc.strerror or exc}") from None
    return Path(target)


def check_outputs(
    outputs: dict[str, str | os.PathLike[str] | None],
    *,
    force: bool = False,
    inputs: tuple[str | os.PathLike[str] | None, ...] = (),
) -> None:
    """:func:`check_output` for each of a command's outputs (``{option: path or None}``), and no
    two of them the same file (stdout excepted).

    Raises
    ------
    DataError
        The first output that cannot be written, naming its option.
    """
    given = {option: path for option, path in outputs.items() if path is not None}
    seen: dict[str, str | os.PathLike[str]] = {}
    for option, path in given.items():
        check_output(path, force=force, inputs=inputs, option=option)
        for other, earlier in seen.items():
            if own_descriptor(path) is None and same_file(path, earlier):
                raise DataError(f"{path}: named by both {other} and {option}; give each its own file")
        seen[option] = path
