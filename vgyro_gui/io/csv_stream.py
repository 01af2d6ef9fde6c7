"""Reading a CSV recording block by block: bounded memory and line length, progress and Cancel.

The file is read in blocks of :data:`BLOCK_BYTES` cut at line ends. Each block is checked (binary bytes,
line length, non-ASCII cells) and parsed into float64 rows (a block of plain data lines of a file of at
least :data:`FAST_BLOCKS_MIN_BYTES` by pandas's C reader at once, as bytes, any other decoded and line
by line: :mod:`.csv_parse`) that are appended to one array, sized from the first block's rows per byte.
The plain blocks are parsed in :data:`PARSE_THREADS` threads while the file is read on, and taken in in
the file's order (a block that is not plain waits for those before it; a refused block lets the blocks
before it say their problem first). One ``bytes.translate`` pass a block (:func:`~.csv_parse.screen`)
both refuses binary bytes and tells a plain block, which is then never decoded. So the numbers take
their memory once and the text only a block at a time: loading a file needs about its data's float64
size, not a multiple of the file's (and :func:`vgyro_gui.io.readers.source_from_table` leaves the gyro
columns alone in that memory, compacted). Before that array is made, a file whose numbers will not fit
in the memory available (:func:`vgyro_gui.io.files.available_memory`, which honours ``ulimit -v`` and a
cgroup limit) is refused with one line. A line longer than :data:`MAX_LINE_BYTES` is refused as soon as
it is seen, also in a file with no line end at all. Only the bytes the file held when the read began are
read (a recording still being written). The pieces come from :mod:`.csv_parse`.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from vgyro_gui.core.progress import Cancelled, ProgressCallback
from vgyro_gui.errors import DataError
from vgyro_gui.io.bad_rows import BadRows
from vgyro_gui.io.csv_parse import (
    COMMENT_MARKS,
    LineMap,
    RowError,
    Table,
    check_ascii_cells,
    check_head,
    comment_text,
    commented_header,
    count_lines,
    has_line_longer,
    header_names,
    is_comment,
    is_data,
    metadata,
    parse_block,
    parse_row,
    parse_rows,
    screen,
    sniff_delimiter,
)
from vgyro_gui.io.files import available_memory, megabytes, open_regular
from vgyro_gui.io.shape_limits import check_columns

#: bytes read at a time (a block's text and rows cost a few times this; ~5 ms to parse a plain one).
#: A block stays in the CPU's cache through its passes: 8 MB blocks read a 147 MB file in twice the
#: CPU time of 1 MB ones, 256 kB ones in 1.3x (pandas's calls cost about the same either way)
BLOCK_BYTES = 1 << 20
#: a line longer than this is refused: no recording has such a line, and it could fill memory
MAX_LINE_BYTES = 1 << 20
#: memory a load may need, as a multiple of the numbers' float64 size (the table, plus the column
#: copies and temporaries of the checks that follow); a file needing more than is available is refused
PEAK_FACTOR = 2.0
#: files at least this large have their plain blocks parsed by pandas's C reader (csv_parse.parse_block):
#: importing pandas takes ~0.5 s, which its speed (3-6x np.loadtxt's ~60 MB/s) repays from ~40 MB on
FAST_BLOCKS_MIN_BYTES = 32 << 20
#: plain blocks are parsed in this many threads at once, while the file is read on (pandas's C reader
#: tokenises without the GIL): ``read_table`` of an 8 h x 3 CSV at 100 Hz (147 MB, 141 blocks), best of 4
#: in 3 runs interleaved with the code before, 0.74-1.07 s against 1.01-1.50 s parsed in the reading
#: thread (CPU 1.17-1.68 s against 1.01-1.50); one thread of its own, 1.10-1.43 s, ...
PARSE_THREADS = 2
#: ... at most this many blocks ahead of the rows taken in (their bytes and numbers held meanwhile)
PARSE_AHEAD = 2 * PARSE_THREADS
#: the rows-per-byte estimate of the first block is stretched by this before the array is made
_ROOM = 1.05


def read_table(
    path: str | os.PathLike[str], *, progress: ProgressCallback | None = None, bad_rows: BadRows | None = None
) -> Table:
    """Read the CSV/TSV recording at ``path`` into a :class:`~vgyro_gui.io.csv_parse.Table`.

    Parameters
    ----------
    path : path-like
        A regular file (see :func:`vgyro_gui.io.files.open_regular`).
    progress : callable, optional
        Called with the fraction of the file's bytes read (0 to 1) after each block. It cancels the
        read by raising :class:`~vgyro_gui.core.progress.Cancelled` or by returning ``False``
        (then ``Cancelled`` is raised here); nothing is kept of a cancelled read.
    bad_rows : BadRows, optional
        Rows that do not parse are skipped and counted there (:mod:`vgyro_gui.io.bad_rows`) instead
        of refusing the file.

    Raises
    ------
    DataError
        One line naming the file (and the line and column, where there is one): empty, binary or
        UTF-16, no header, header only, a line longer than 1 MB, ragged rows, bad cells, too large
        for the memory available.
    """
    name = str(path)
    with open_regular(path, "recording") as (stream, size):
        builder = _TableBuilder(name, size, bad_rows)
        try:
            try:
                for block, text, first_line, ends, done in _blocks(stream, size, name, builder.warnings):
                    builder.add(block, text, first_line, ends)
                    if progress is not None and progress(done / max(1, size)) is False:
                        raise Cancelled()
            except DataError:
                builder.drain()  # a block before the one refused may hold the file's first problem
                raise
            return builder.table()
        finally:
            builder.close()


def _blocks(
    stream: BinaryIO, size: int, name: str, warnings: list[str]
) -> Iterator[tuple[bytes, str | None, int, int, int]]:
    """The file in blocks of about :data:`BLOCK_BYTES` ending at a line end (the last may not): (bytes, text,
    first line, line ends in it, bytes read); text is None for a block of plain bytes (ASCII:
    :func:`~.csv_parse.screen`), which the fast parser takes as bytes and anything else decodes.

    Newlines are normalised to ``\\n`` (``\\r\\n``, and classic Mac ``\\r`` when the first block has
    no ``\\n``). A block that is not UTF-8 is read as Latin-1 from there on, with a warning.
    """
    carry, line, done = b"", 1, 0
    latin = False
    mac: bool | None = None  # undecided while the text holds no line end but a "\r" that may precede "\n"
    while True:
        data = stream.read(min(BLOCK_BYTES, size - done)) if done < size else b""
        if not done:
            if not data:
                raise DataError(f"{name}: the file is empty")
            check_head(data, name)
        done += len(data)
        buffer = carry + data if carry else data
        if mac is None and (b"\n" in buffer or b"\r" in buffer[:-1] or not data):
            mac = b"\n" not in buffer and b"\r" in buffer
        if mac:
            buffer = buffer.replace(b"\r", b"\n")
        if not buffer:
            return
        cut = len(buffer) if not data else buffer.rfind(b"\n") + 1
        if not cut:
            if len(buffer) > MAX_LINE_BYTES:
                raise DataError(f"{name} line {line}: longer than 1 MB; not a recording")
            carry = buffer
            continue
        block, carry = (buffer, b"") if cut == len(buffer) else (buffer[:cut], buffer[cut:])
        if b"\r" in block:  # no multi-byte UTF-8 character holds these bytes: as well before decoding
            block = block.replace(b"\r\n", b"\n")
        text: str | None = None
        if not screen(block, name, line):
            if not latin:
                try:
                    text = block.decode("utf-8-sig" if line == 1 else "utf-8")
                except UnicodeDecodeError as exc:
                    where = line + block.count(b"\n", 0, exc.start)
                    warnings.append(
                        f"{name} is not UTF-8 (line {where}, byte 0x{block[exc.start]:02x}): read as Latin-1"
                    )
                    latin = True
            if latin:
                text = block.decode("latin-1")
        ends = count_lines(block)
        yield block, text, line, ends, done
        line += ends
        if not data:
            return


class _TableBuilder:
    """Collects the header, comments and numeric rows of the blocks of one file."""

    def __init__(self, name: str, size: int, bad_rows: BadRows | None = None) -> None:
        self.name, self.size, self.bad_rows = name, size, bad_rows
        self.fast = size >= FAST_BLOCKS_MIN_BYTES  # plain blocks to the fast parser
        self.warnings: list[str] = []
        self.comments: list[tuple[int, str]] = []  # (line, text) of every comment line
        self.header: tuple[int, str] | None = None
        self.names: tuple[str, ...] = ()
        self.delimiter: str | None = None
        self.decimal_comma = False
        self.values: NDArray[np.float64] | None = None
        self.rows = 0
        self.lines = LineMap()
        self.unterminated = False  # the last row has no line end (and parsed)
        self.dropped_last = False  # the last line had no line end and did not parse: dropped
        self.bytes_seen = 0
        self._pool: ThreadPoolExecutor | None = None
        self._pending: deque[tuple[Future[NDArray[np.float64] | None], bytes, int, int]] = (
            deque()
        )  # plain blocks being parsed

    def add(self, block: bytes, text: str | None, first_line: int, ends: int) -> None:
        """Take in one block (``block`` starting at file line ``first_line``, holding ``ends`` line ends;
        ``text`` its text, None when it is plain ASCII). A plain block of data lines is parsed in a thread
        (:meth:`_submit`); any other waits for those before it, so the rows keep the file's order."""
        if text is None and self.fast and self.names and self._plain_ready(block):
            self._submit(block, first_line, ends)
            return
        self.drain()
        self._add_text(block.decode("ascii") if text is None else text, first_line)

    def _submit(self, block: bytes, first_line: int, rows: int) -> None:
        """Parse the plain ``block`` in the parsing threads; take in the blocks parsed before it that are
        done, and wait for the oldest while more than :data:`PARSE_AHEAD` are on their way."""
        if self._pool is None:
            self._pool = ThreadPoolExecutor(PARSE_THREADS, thread_name_prefix="csv-parse")
        parsed = self._pool.submit(parse_block, block, self.delimiter, len(self.names), rows, screened=True)
        self._pending.append((parsed, block, first_line, rows))
        while len(self._pending) > PARSE_AHEAD or self._pending[0][0].done():
            self._take_parsed()
            if not self._pending:
                break

    def _take_parsed(self) -> None:
        """Take in the oldest block sent to the parsing threads (line by line when it was not plain)."""
        parsed, block, first_line, rows = self._pending.popleft()
        values = parsed.result()
        if values is None:
            self._add_text(block.decode("ascii"), first_line)
        else:
            self._append_plain(values, first_line, rows, len(block))

    def drain(self) -> None:
        """Take in every block sent to the parsing threads, in the file's order."""
        while self._pending:
            self._take_parsed()

    def close(self) -> None:
        """Stop the parsing threads (a read refused or cancelled: the blocks on their way are dropped)."""
        for parsed, *_ in self._pending:
            parsed.cancel()
        self._pending.clear()
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def _add_text(self, text: str, first_line: int) -> None:
        """Take in the block ``text`` starting at file line ``first_line``, line by line (the header, the
        comments, a file of under :data:`FAST_BLOCKS_MIN_BYTES`, a block pandas did not take)."""
        physical = text.split("\n")
        self.unterminated = not text.endswith("\n")
        if not self.unterminated:
            physical.pop()  # the empty string after the final newline
        longest = max(map(len, physical), default=0)
        if longest > MAX_LINE_BYTES:
            index = next(i for i, row in enumerate(physical) if len(row) == longest)
            raise DataError(f"{self.name} line {first_line + index}: longer than 1 MB; not a recording")
        self.bytes_seen += len(text)
        start = 0 if self.names else self._find_header(physical, first_line)
        if start is None:
            return
        body = physical[start:] if start else physical
        if (
            start
            and self.fast
            and not self.unterminated
            and text.isascii()
            and self._add_plain(("\n".join(body) + "\n").encode("ascii"), first_line + start, len(body), 0)
        ):
            return  # the rows after the header
        lines: Sequence[int]
        if start or any(m in text for m in COMMENT_MARKS) or "\n\n" in text or text.startswith("\n"):
            rows, lines = self._filtered(body, first_line + start)
        else:
            rows, lines = body, range(first_line, first_line + len(body))
        self._add_rows(rows, lines, text, physical, first_line)

    def _add_plain(self, data: bytes, first_line: int, rows: int, size: int, screened: bool = False) -> bool:
        """Take in a block of complete, plain data lines at once (:func:`~.csv_parse.parse_block`);
        False leaves the block to the line-by-line path (comments, blank lines, a bad cell, ...).
        ``data``: its ASCII bytes; ``rows``: its lines; ``size``: the file's characters it adds to those
        seen (0 when counted); ``screened``: known to hold plain bytes only (:func:`~.csv_parse.screen`)."""
        if not self._plain_ready(data):
            return False
        values = parse_block(data, self.delimiter, len(self.names), rows, screened=screened)
        if values is None:
            return False
        self._append_plain(values, first_line, rows, size)
        return True

    def _plain_ready(self, data: bytes) -> bool:
        """Whether ``data`` may go to pandas's reader: whole lines, no decimal comma, none too long (the
        line-by-line path refuses that)."""
        if self.decimal_comma or not data.endswith(b"\n") or data.startswith(b"\n"):
            return False
        return not (len(data) > MAX_LINE_BYTES and has_line_longer(data, MAX_LINE_BYTES))

    def _append_plain(self, values: NDArray[np.float64], first_line: int, rows: int, size: int) -> None:
        """Append the ``rows`` parsed of a plain block from file line ``first_line`` (``size``: as for
        :meth:`_add_plain`)."""
        self.unterminated = False
        self.bytes_seen += size
        self._append(values)
        self.lines.append(range(first_line, first_line + rows))

    def _find_header(self, physical: list[str], first_line: int) -> int | None:
        """Read comments up to the header and its first data row; the index of the body, or None
        when this block holds no data row yet."""
        index = 0
        if self.header is None:
            for index, row in enumerate(physical):
                if is_data(row):
                    named = commented_header(self.comments[-1][1], row) if self.comments else None
                    if named is not None:  # the names in the last comment line, the numbers at once
                        self.header = (self.comments.pop()[0], named)
                    else:
                        self.header = (first_line + index, row)
                        index += 1
                    break
                if row.strip():
                    self.comments.append((first_line + index, row))
            else:
                return None
        for offset, row in enumerate(physical[index:], start=index):
            if is_data(row):
                line, header = self.header
                self.delimiter = sniff_delimiter(header, row)
                self.names = header_names(header, self.delimiter, self.name, line)
                check_columns(len(self.names), self.name, line)  # before any row is parsed
                self.decimal_comma = self.delimiter != "," and "," in row
                return offset
            if row.strip():
                self.comments.append((first_line + offset, row))
        return None

    def _filtered(self, body: list[str], first_line: int) -> tuple[list[str], list[int]]:
        """The data rows of ``body`` and their lines; its comment lines are kept in ``comments``."""
        keep = [i for i, row in enumerate(body) if is_data(row)]
        self.comments.extend((first_line + i, row) for i, row in enumerate(body) if is_comment(row))
        return [body[i] for i in keep], [first_line + i for i in keep]

    def _add_rows(
        self, rows: list[str], lines: Sequence[int], text: str, physical: list[str], first: int
    ) -> None:
        if self.unterminated and rows and lines[-1] == first + len(physical) - 1:
            try:
                parse_row(
                    rows[-1].replace(",", ".") if self.decimal_comma else rows[-1], self.delimiter, self.names
                )
            except RowError as exc:
                detail = exc.problem if exc.column is None else f"column '{exc.column}': {exc.problem}"
                self.warnings.append(f"{self.name} line {lines[-1]}: incomplete last line dropped ({detail})")
                rows, lines = rows[:-1], lines[:-1]
                self.unterminated, self.dropped_last = False, True
        else:
            self.unterminated = False
        if not rows:
            return
        if self.decimal_comma:
            rows = [row.replace(",", ".") for row in rows]
        try:
            if not text.isascii():
                check_ascii_cells(rows, lines, self.delimiter, self.names, self.name)
            values = parse_rows(rows, lines, self.delimiter, self.names, self.name)
        except DataError:
            if self.bad_rows is None:
                raise
            rows, lines = self.bad_rows.parseable(rows, lines, self.delimiter, self.names)
            if not rows:
                return
            values = parse_rows(rows, lines, self.delimiter, self.names, self.name)
        if values is None:  # rows of blanks among them: leave those out
            keep = [i for i, row in enumerate(rows) if row.strip()]
            if not keep:
                return
            rows, lines = [rows[i] for i in keep], [lines[i] for i in keep]
            values = parse_rows(rows, lines, self.delimiter, self.names, self.name)
        self._append(values)  # type: ignore[arg-type]  # the rows left are not blank: parsed
        self.lines.append(lines)

    def _append(self, block: NDArray[np.float64]) -> None:
        """Copy ``block`` after the rows so far, growing the array by the rows per byte seen."""
        needed = self.rows + len(block)
        if self.values is None or needed > len(self.values):
            per_byte = needed / max(1, self.bytes_seen)
            estimate = int(needed + per_byte * max(0, self.size - self.bytes_seen) * _ROOM) + 16
            self._check_memory(estimate)
            if self.values is None:
                self.values = np.empty((estimate, len(self.names)))
            else:
                self.values.resize((estimate, len(self.names)), refcheck=False)
        self.values[self.rows : needed] = block
        self.rows = needed

    def _check_memory(self, rows: int) -> None:
        """Refuse up front a file whose numbers (``rows`` estimated) will not fit in memory."""
        numbers = rows * len(self.names) * 8
        have = available_memory() + (0 if self.values is None else self.values.nbytes)
        if numbers * PEAK_FACTOR > have:
            raise DataError(
                f"{self.name}: {megabytes(self.size)} holding about {rows:.3g} rows x {len(self.names)} "
                f"columns needs about {megabytes(int(numbers * PEAK_FACTOR))} of memory to load, and "
                f"{megabytes(have)} is available"
            )

    def table(self) -> Table:
        """The :class:`Table` of every block taken in."""
        self.drain()
        if self.header is None:
            if not self.comments:
                raise DataError(f"{self.name}: the file is empty")
            raise DataError(f"{self.name}: no header and no data, only comment lines")
        header_line = self.header[0]
        if not self.rows:
            if self.dropped_last:
                raise DataError(
                    f"{self.name}: header only (line {header_line}); its one data line is incomplete"
                )
            raise DataError(f"{self.name}: header only (line {header_line}), no data rows")
        assert self.values is not None  # set by the first rows
        self.values.resize((self.rows, len(self.names)), refcheck=False)
        self.comments.sort()
        return Table(
            names=self.names,
            values=self.values,
            lines=self.lines,
            header_line=header_line,
            comments=tuple(comment_text(text) for _, text in self.comments),
            metadata=metadata(self.comments),
            warnings=tuple(self.warnings),
            unterminated_last=self.unterminated,
        )
