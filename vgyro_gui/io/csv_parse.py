"""The pieces of a recording's text: encoding checks, header, delimiter, numeric rows, :class:`Table`.

A block of plainly well-formed data lines is parsed by pandas's C reader (:func:`parse_block`, the
fastest); other blocks by ``np.loadtxt`` (:func:`parse_rows`). When that fails, a precise row-by-row
parser finds the first bad line and says what is wrong with it. Line numbers in
messages are the 1-based physical lines of the file. :mod:`.csv_stream` reads a file block by block
with these; what the columns mean is :mod:`.loader`'s job.
"""

from __future__ import annotations

import io
import re
import warnings as warnings_module
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vgyro_gui.errors import DataError

#: delimiters tried, in order of preference; None (runs of whitespace) comes last
DELIMITERS = ("\t", ",", ";", "|")

#: the first bytes of files people rename to .csv by mistake
_SIGNATURES = (
    (b"\x89PNG", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"%PDF", "a PDF document"),
    (b"PK\x03\x04", "a ZIP archive (an .npz recording or an Excel .xlsx file?)"),
    (b"\x1f\x8b", "gzip-compressed (decompress it first)"),
    (b"\x93NUMPY", "a NumPy .npy array"),
    (b"\xd0\xcf\x11\xe0", "an old Microsoft Office document"),
)
_UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")
_CONTROL = re.compile(rb"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")
#: every byte but the control bytes: deleting these leaves only the control bytes (fast check)
_NOT_CONTROL = bytes(b for b in range(256) if not _CONTROL.match(bytes([b])))
#: the bytes of plain decimal numbers (and quotes, spaces, line ends): a block of only these, with a
#: delimiter, is parsed by the fast block parser; anything else (nan, inf, a word) takes the precise path
_PLAIN_BYTES = b'0123456789+-.eE" \t\n'
#: the delimiters that are not plain bytes
_DELIMITER_MARKS = tuple(d.encode("ascii") for d in DELIMITERS if d.encode("ascii") not in _PLAIN_BYTES)
#: the plain bytes with every delimiter: what :func:`screen` lets through
_PLAIN_ANY = _PLAIN_BYTES + b"".join(_DELIMITER_MARKS)
_KEY_VALUE = re.compile(r"^\s*([A-Za-z][\w \-]*?)\s*[:=]\s*(\S.*?)\s*$")
_LONGEST_CELL = 40
#: where np.loadtxt says it stopped ("... at row 12, column 3")
_FAST_PARSER_ROW = re.compile(r"at row (\d+)")


class LineMap:
    """The 1-based file line of each data row, stored as runs of consecutive lines (16 bytes a run).

    A file without comment or blank lines among its rows is one run, whatever its length.
    """

    def __init__(self) -> None:
        self._rows: list[int] = []  # first row of each run
        self._lines: list[int] = []  # its line
        self._count = 0
        self._arrays: tuple[NDArray[np.int64], NDArray[np.int64]] | None = None

    def append(self, lines: Sequence[int] | np.ndarray) -> None:
        """Add the lines of the next rows (increasing; a ``range`` is one run)."""
        if not len(lines):
            return
        if isinstance(lines, range) and lines.step == 1:
            if not (self._count and self[self._count - 1] + 1 == lines[0]):
                self._rows.append(self._count)
                self._lines.append(lines[0])
            self._count += len(lines)
            self._arrays = None
            return
        runs = np.asarray(lines, dtype=np.int64)
        breaks = np.flatnonzero(np.diff(runs) != 1) + 1
        starts = np.concatenate(([0], breaks))
        if self._count and self[self._count - 1] + 1 == runs[0]:
            starts = starts[1:]  # continues the last run
        self._rows.extend((starts + self._count).tolist())
        self._lines.extend(runs[starts].tolist())
        self._count += len(runs)
        self._arrays = None

    def drop_last(self) -> None:
        """Forget the last row."""
        self._count -= 1
        if self._rows and self._rows[-1] == self._count:
            self._rows.pop()
            self._lines.pop()
        self._arrays = None

    def take(self, rows: NDArray[np.int64]) -> LineMap:
        """The lines of ``rows`` (increasing row indices) as a new map (rows skipped: io.bad_rows)."""
        if self._arrays is None:
            self._arrays = (np.asarray(self._rows, np.int64), np.asarray(self._lines, np.int64))
        starts, lines = self._arrays
        run = np.searchsorted(starts, rows, side="right") - 1
        kept = LineMap()
        kept.append(lines[run] + np.asarray(rows, np.int64) - starts[run])
        return kept

    def __len__(self) -> int:
        return self._count

    def __getitem__(self, row: int) -> int:
        row = int(row)
        if row < 0:
            row += self._count
        if not 0 <= row < self._count:
            raise IndexError(f"row {row} of {self._count}")
        if self._arrays is None:
            self._arrays = (np.asarray(self._rows, np.int64), np.asarray(self._lines, np.int64))
        rows, lines = self._arrays
        run = int(np.searchsorted(rows, row, side="right")) - 1
        return int(lines[run] + row - rows[run])


@dataclass(frozen=True, eq=False)
class Table:
    """The numeric content of a recording file, before any meaning is given to its columns.

    Attributes
    ----------
    names : tuple of str
        Column names from the header row, in file order.
    values : ndarray, shape (rows, columns)
        Every data cell as float64 (NaN and inf are kept; the loader rejects them).
    lines : LineMap
        The 1-based physical line of each row (``lines[row]``).
    header_line : int
        The 1-based line of the header row.
    comments : tuple of str
        Text of the ``#`` comment lines, without the ``#``.
    metadata : dict
        ``key: value`` pairs found in comment lines (``# units: rad/s``): lower-case key ->
        (value, line).
    warnings : tuple of str
        Things a user should know (a dropped partial last line, a non-UTF-8 file).
    unterminated_last : bool
        The last row has no newline after it: a recorder may have been stopped mid-write.
    """

    names: tuple[str, ...]
    values: NDArray[np.float64]
    lines: LineMap
    header_line: int
    comments: tuple[str, ...] = ()
    metadata: dict[str, tuple[str, int]] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    unterminated_last: bool = False


class RowError(Exception):
    """A data line that does not parse; :meth:`at` adds the file and line."""

    def __init__(self, problem: str, column: str | None = None) -> None:
        super().__init__(problem)
        self.problem = problem
        self.column = column

    def at(self, source: str, line: int) -> str:
        """The message: ``FILE line N[, column 'c']: problem``."""
        column = "" if self.column is None else f", column '{self.column}'"
        return f"{source} line {line}{column}: {self.problem}"


def check_head(head: bytes, source: str) -> None:
    """Refuse a file whose first bytes show a known binary format or UTF-16/UTF-32 text."""
    for signature, what in _SIGNATURES:
        if head.startswith(signature):
            raise DataError(f"{source}: this is {what}, not a text recording")
    if head.startswith(_UTF16_BOMS) or (b"\x00" in head[:4096] and _looks_utf16(head[:4096])):
        raise DataError(f"{source}: the file is UTF-16 (or UTF-32) text; save it as UTF-8 or ASCII")


def screen(block: bytes, source: str, first_line: int) -> bool:
    """Refuse control bytes (binary data) in ``block``, whose first line is ``first_line``; whether it
    holds only :data:`_PLAIN_BYTES` and delimiters (then :func:`parse_block` need not look again).

    One ``bytes.translate`` pass over the block (~1.5 GB/s); the bytes it leaves, few in a plain
    recording, are the only ones looked at for control bytes."""
    rest = block.translate(None, _PLAIN_ANY)
    if not rest:
        return True
    junk = _CONTROL.search(block) if rest.translate(None, _NOT_CONTROL) else None
    if junk:
        line = first_line + block.count(b"\n", 0, junk.start())
        raise DataError(
            f"{source} line {line}: binary data (byte 0x{block[junk.start()]:02x}), not a text recording"
        )
    return False


def count_lines(block: bytes) -> int:
    """The line ends (``\\n``) in ``block`` (numpy's vectorised compare: ~3x ``bytes.count``)."""
    return int(np.count_nonzero(np.frombuffer(block, np.uint8) == ord("\n")))


def has_line_longer(block: bytes, limit: int) -> bool:
    """Whether a line of ``block`` is longer than ``limit`` bytes (``limit`` even).

    A line end in every aligned window of ``limit / 2`` bytes proves there is none (a run of
    ``limit`` bytes without one holds such a window whole); a few ``bytes.find`` then, only a
    block with a window without a line end is scanned line by line."""
    step = limit // 2
    if all(block.find(b"\n", start, start + step) >= 0 for start in range(0, len(block) - step + 1, step)):
        return False
    ends = np.flatnonzero(np.frombuffer(block, np.uint8) == ord("\n"))
    return int(np.diff(ends, prepend=-1, append=len(block)).max()) - 1 > limit


def _looks_utf16(head: bytes) -> bool:
    """NUL bytes in every other position: UTF-16 (or UTF-32) text without a byte-order mark."""
    even, odd = head[0::2], head[1::2]
    return max(even.count(0) / max(1, len(even)), odd.count(0) / max(1, len(odd))) > 0.3


def sniff_delimiter(header: str, first_row: str) -> str | None:
    """The delimiter that splits ``header`` and ``first_row`` into the same number of fields.

    Returns
    -------
    str or None
        One of :data:`DELIMITERS`, or None for runs of whitespace. A single-column file gets ``,``.
    """
    for delimiter in DELIMITERS:
        count = header.count(delimiter)
        if count and first_row.count(delimiter) == count:
            return delimiter
    if len(header.split()) > 1 and len(first_row.split()) == len(header.split()):
        return None
    for delimiter in DELIMITERS:  # rows disagree with the header: the row parser will say where
        if delimiter in header:
            return delimiter
    return None if len(header.split()) > 1 else ","


def _split(line: str, delimiter: str | None) -> list[str]:
    return line.split(delimiter) if delimiter is not None else line.split()


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return "_" not in text


def parse_row(line: str, delimiter: str | None, names: tuple[str, ...]) -> list[float]:
    """The numbers of one data line; raises :class:`RowError` saying what is wrong."""
    cells = _split(line, delimiter)
    if len(cells) != len(names):
        raise RowError(f"{len(cells)} fields where the header has {len(names)}")
    row = []
    for name, cell in zip(names, cells):
        text = cell.strip()
        if len(text) > 1 and text[0] == text[-1] == '"':
            text = text[1:-1].strip()  # exporters that quote every cell
        if not text:
            raise RowError("empty cell", name)
        if not _is_number(text):
            shown = text if len(text) <= _LONGEST_CELL else text[:_LONGEST_CELL] + "..."
            raise RowError(f"{shown!r} is not a number", name)
        row.append(float(text))
    return row


def _parse_precisely(
    rows: list[str],
    lines: Sequence[int],
    delimiter: str | None,
    names: tuple[str, ...],
    source: str,
    hint: int | None = None,
) -> NDArray[np.float64]:
    """Row-by-row parse, for when the fast one fails: the first bad line gives the message.

    ``hint`` is the row the fast parser stopped at (its numbering is 0- or 1-based depending on the
    error): the rows around it are tried first, so a bad line at the end of a long file is found at
    once. The rows before it parsed already.
    """
    if hint is not None:
        for index in range(max(0, hint - 1), min(len(rows), hint + 2)):
            try:
                parse_row(rows[index], delimiter, names)
            except RowError as exc:
                raise DataError(exc.at(source, lines[index])) from None
    values = np.empty((len(rows), len(names)))
    for index, line in enumerate(rows):
        try:
            values[index] = parse_row(line, delimiter, names)
        except RowError as exc:
            raise DataError(exc.at(source, lines[index])) from None
    return values


def check_ascii_cells(
    rows: list[str], lines: Sequence[int], delimiter: str | None, names: tuple[str, ...], source: str
) -> None:
    """Refuse the first data cell with a non-ASCII character: Python reads full-width or Arabic-Indic
    digits as numbers, but no instrument writes them, so such a cell is a mistake worth naming."""
    for index, row in enumerate(rows):
        if row.isascii():
            continue
        cells = _split(row, delimiter)
        column, cell = next(
            ((n, c) for n, c in zip(names, cells) if not c.isascii()),
            (None, next(c for c in cells if not c.isascii())),
        )
        shown = cell.strip()[:_LONGEST_CELL]
        where = "" if column is None else f", column '{column}'"
        raise DataError(
            f"{source} line {lines[index]}{where}: {shown!r} is not a number (non-ASCII characters; "
            "write digits 0-9)"
        )


def header_names(header: str, delimiter: str | None, source: str, line: int) -> tuple[str, ...]:
    names = tuple(cell.strip().strip("\"'").strip() for cell in _split(header, delimiter))
    if all(_is_number(name) for name in names):
        raise DataError(
            f"{source} line {line}: numbers where the header row should be; "
            "add a header such as 't,gyro1,gyro2,gyro3'"
        )
    seen: dict[str, str] = {}  # lower case -> the name as first written
    for position, name in enumerate(names, start=1):
        if not name:
            raise DataError(f"{source} line {line}: column {position} of the header has no name")
        first = seen.setdefault(name.lower(), name)
        if first is not name:
            same = "" if first == name else f" (as '{first}': case is ignored)"
            raise DataError(f"{source} line {line}: the column name '{name}' appears twice{same}")
    return names


#: what starts a comment line: ``#``, and ``//`` and ``%`` as other tools' logs write their preambles
COMMENT_MARKS = ("#", "//", "%")


def is_comment(line: str) -> bool:
    return line.lstrip().startswith(COMMENT_MARKS)


def comment_text(line: str) -> str:
    """A comment line without its mark and the spaces around."""
    stripped = line.strip()
    mark = next(m for m in COMMENT_MARKS if stripped.startswith(m))
    return stripped[len(mark) :].strip()


def is_data(line: str) -> bool:
    return bool(line.strip()) and not is_comment(line)


def commented_header(comment: str, first_row: str) -> str | None:
    """The names of a header written as a comment line, as in ``#timestamp [ns],w_x [rad s^-1],...``
    (the ASL/EuRoC datasets): ``comment``'s text when ``first_row`` is all numbers and ``comment``
    splits into as many names (none a number) as it has fields; None otherwise."""
    names = comment_text(comment)
    delimiter = sniff_delimiter(names, first_row)
    cells = [cell.strip() for cell in _split(first_row, delimiter)]
    fields = [cell.strip() for cell in _split(names, delimiter)]
    if len(cells) < 2 or len(fields) != len(cells) or not all(map(_is_number, cells)):
        return None
    return names if all(fields) and not any(map(_is_number, fields)) else None


def parse_rows(
    rows: list[str], lines: Sequence[int], delimiter: str | None, names: tuple[str, ...], source: str
) -> NDArray[np.float64] | None:
    """The numbers of data ``rows`` (at file ``lines``), shape (len(rows), len(names)).

    Returns None when a row is blank (only spaces): the caller filters the rows and tries again.

    Raises
    ------
    DataError
        At the first bad row: ragged, empty or non-numeric cells.
    """
    hint = None
    try:
        with warnings_module.catch_warnings():
            warnings_module.simplefilter("error")  # "input contained no data" and the like
            values = np.loadtxt(
                rows, delimiter=delimiter, dtype=np.float64, ndmin=2, comments=None, quotechar='"'
            )
        if values.shape == (len(rows), len(names)):
            return values
    except (ValueError, UserWarning) as exc:
        found = _FAST_PARSER_ROW.search(str(exc))
        hint = int(found.group(1)) if found else None
    if "" in map(str.strip, rows):
        return None
    return _parse_precisely(rows, lines, delimiter, names, source, hint)


def parse_block(
    data: bytes, delimiter: str | None, columns: int, rows: int, *, screened: bool = False
) -> NDArray[np.float64] | None:
    """The numbers of ``rows`` complete data lines (``data``, ASCII, each ending in ``\\n``) at C speed.

    pandas's C reader (3-6x ``np.loadtxt`` on a list of lines: 150 MB of 100 Hz rows in ~0.6 s)
    takes the blocks that are plainly well formed: only the bytes of decimal numbers, a delimiter,
    quotes and spaces. It is trusted only when it gives exactly ``rows`` x ``columns`` numbers and no
    NaN (a short row comes back padded with NaN, a word such as ``True`` never reaches it); anything
    else returns None, and :func:`parse_rows` parses the block and names its first bad line, so every
    check and message is the precise path's. Its conversions equal Python's ``float`` (the default,
    high-precision converter; compared on 9e5 numbers written with 12 to 25 digits, to the bit).
    ``screened``: :func:`screen` found only plain bytes and delimiters in ``data``, so only the
    other delimiters are looked for.
    """
    import pandas  # a dependency of statsmodels; imported only when a CSV is read

    own = b"" if delimiter is None else delimiter.encode("ascii")
    if screened:
        if any(mark in data for mark in _DELIMITER_MARKS if mark != own):
            return None
    elif data.translate(None, _PLAIN_BYTES + own):
        return None
    try:
        frame = pandas.read_csv(
            io.BytesIO(data),
            sep=r"\s+" if delimiter is None else delimiter,
            header=None,
            dtype=np.float64,
            na_filter=False,
            skip_blank_lines=False,
            quotechar='"',
            engine="c",
            low_memory=False,
        )
    except ValueError:  # pandas's ParserError and EmptyDataError are ValueErrors: the precise path says
        return None
    values = frame.to_numpy(dtype=np.float64)
    if values.shape != (rows, columns) or np.isnan(values).any():
        return None
    return values


def metadata(comments: list[tuple[int, str]]) -> dict[str, tuple[str, int]]:
    """``# key: value`` pairs of the comment lines ``(line, text)``; the first of a key wins."""
    found: dict[str, tuple[str, int]] = {}
    for line, text in comments:
        match = _KEY_VALUE.match(comment_text(text))
        if match:
            key = match.group(1).strip().lower().replace(" ", "_").replace("-", "_")
            found.setdefault(key, (match.group(2), line))
    return found
