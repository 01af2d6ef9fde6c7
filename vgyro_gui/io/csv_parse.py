"""Reading the text of a recording: encoding checks, comments, header, delimiter, the numeric block.

The numeric block is parsed by ``np.loadtxt`` (fast). When that fails, a precise row-by-row parser
finds the first bad line and says what is wrong with it. Line numbers in messages are the 1-based
physical lines of the file. No knowledge of what the columns mean: that is :mod:`.loader`'s job.
"""

from __future__ import annotations

import re
import warnings as warnings_module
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
_KEY_VALUE = re.compile(r"^\s*([A-Za-z][\w \-]*?)\s*[:=]\s*(\S.*?)\s*$")
_LONGEST_CELL = 40
#: where np.loadtxt says it stopped ("... at row 12, column 3")
_FAST_PARSER_ROW = re.compile(r"at row (\d+)")


@dataclass(frozen=True, eq=False)
class Table:
    """The numeric content of a recording file, before any meaning is given to its columns.

    Attributes
    ----------
    names : tuple of str
        Column names from the header row, in file order.
    values : ndarray, shape (rows, columns)
        Every data cell as float64 (NaN and inf are kept; the loader rejects them).
    lines : ndarray of int64, shape (rows,)
        The 1-based physical line of each row.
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
    lines: NDArray[np.int64]
    header_line: int
    comments: tuple[str, ...] = ()
    metadata: dict[str, tuple[str, int]] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    unterminated_last: bool = False


class _RowError(Exception):
    """A data line that does not parse; :meth:`at` adds the file and line."""

    def __init__(self, problem: str, column: str | None = None) -> None:
        super().__init__(problem)
        self.problem = problem
        self.column = column

    def at(self, source: str, line: int) -> str:
        """The message: ``FILE line N[, column 'c']: problem``."""
        column = "" if self.column is None else f", column '{self.column}'"
        return f"{source} line {line}{column}: {self.problem}"


def decode_text(data: bytes, source: str) -> tuple[str, list[str]]:
    """The text of a recording file, newlines normalised to ``\\n``.

    Parameters
    ----------
    data : bytes
        The whole file.
    source : str
        The file name, for messages.

    Returns
    -------
    text : str
    warnings : list of str

    Raises
    ------
    DataError
        For an empty file, UTF-16/UTF-32 text, a known binary format or control bytes.
    """
    if not data or data.isspace():
        raise DataError(f"{source}: the file is empty")
    for signature, what in _SIGNATURES:
        if data.startswith(signature):
            raise DataError(f"{source}: this is {what}, not a text recording")
    if data.startswith(_UTF16_BOMS) or (b"\x00" in data[:4096] and _looks_utf16(data[:4096])):
        raise DataError(f"{source}: the file is UTF-16 (or UTF-32) text; save it as UTF-8 or ASCII")
    junk = _CONTROL.search(data) if data.translate(None, _NOT_CONTROL) else None
    if junk:
        line = data.count(b"\n", 0, junk.start()) + 1
        byte = data[junk.start()]
        raise DataError(f"{source} line {line}: binary data (byte 0x{byte:02x}), not a text recording")
    warnings = []
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        warnings.append(f"{source} is not UTF-8 (line {line}, byte 0x{data[exc.start]:02x}): read as Latin-1")
        text = data.decode("latin-1")
    if "\n" not in text:
        text = text.replace("\r", "\n")  # classic Mac line ends
    return (text.replace("\r\n", "\n") if "\r" in text else text), warnings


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


def _parse_row(line: str, delimiter: str | None, names: tuple[str, ...]) -> list[float]:
    """The numbers of one data line; raises :class:`_RowError` saying what is wrong."""
    cells = _split(line, delimiter)
    if len(cells) != len(names):
        raise _RowError(f"{len(cells)} fields where the header has {len(names)}")
    row = []
    for name, cell in zip(names, cells):
        text = cell.strip()
        if len(text) > 1 and text[0] == text[-1] == '"':
            text = text[1:-1].strip()  # exporters that quote every cell
        if not text:
            raise _RowError("empty cell", name)
        if not _is_number(text):
            shown = text if len(text) <= _LONGEST_CELL else text[:_LONGEST_CELL] + "..."
            raise _RowError(f"{shown!r} is not a number", name)
        row.append(float(text))
    return row


def _parse_precisely(
    rows: list[str],
    lines: NDArray[np.int64],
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
                _parse_row(rows[index], delimiter, names)
            except _RowError as exc:
                raise DataError(exc.at(source, lines[index])) from None
    values = np.empty((len(rows), len(names)))
    for index, line in enumerate(rows):
        try:
            values[index] = _parse_row(line, delimiter, names)
        except _RowError as exc:
            raise DataError(exc.at(source, lines[index])) from None
    return values


def _check_ascii_cells(
    rows: list[str], lines: NDArray[np.int64], delimiter: str | None, names: tuple[str, ...], source: str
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


def _header_names(header: str, delimiter: str | None, source: str, line: int) -> tuple[str, ...]:
    names = tuple(cell.strip().strip("\"'").strip() for cell in _split(header, delimiter))
    if all(_is_number(name) for name in names):
        raise DataError(
            f"{source} line {line}: numbers where the header row should be; "
            "add a header such as 't,gyro1,gyro2,gyro3'"
        )
    for position, name in enumerate(names, start=1):
        if not name:
            raise DataError(f"{source} line {line}: column {position} of the header has no name")
        first = [n.lower() for n in names].index(name.lower())
        if first != position - 1:
            same = "" if names[first] == name else f" (as '{names[first]}': case is ignored)"
            raise DataError(f"{source} line {line}: the column name '{name}' appears twice{same}")
    return names


#: what starts a comment line: ``#``, and ``//`` and ``%`` as other tools' logs write their preambles
COMMENT_MARKS = ("#", "//", "%")


def _is_comment(line: str) -> bool:
    return line.lstrip().startswith(COMMENT_MARKS)


def _comment_text(line: str) -> str:
    """A comment line without its mark and the spaces around."""
    stripped = line.strip()
    mark = next(m for m in COMMENT_MARKS if stripped.startswith(m))
    return stripped[len(mark) :].strip()


def _is_data(line: str) -> bool:
    return bool(line.strip()) and not _is_comment(line)


def _commented_header(physical: list[str], first_row: int) -> int | None:
    """The index of a comment line that is the header, as in ``#timestamp [ns],w_x [rad s^-1],...``
    (ASL/EuRoC datasets): the last comment line above a first row of numbers, when it splits into as
    many names as that row has fields. None when there is none."""
    row = physical[first_row]
    if not all(_is_number(cell.strip()) for cell in _split(row, sniff_delimiter(row, row))):
        return None
    above = next((i for i in range(first_row - 1, -1, -1) if physical[i].strip()), None)
    if above is None or not _is_comment(physical[above]):
        return None
    names = _comment_text(physical[above])
    delimiter = sniff_delimiter(names, row)
    cells = [cell.strip() for cell in _split(names, delimiter)]
    fits = len(cells) == len(_split(row, delimiter)) > 1
    return above if fits and not any(_is_number(cell) for cell in cells) and all(cells) else None


def _data_rows(
    physical: list[str], start: int, filtered: bool
) -> tuple[list[str], NDArray[np.int64], list[int]]:
    """Data lines from index ``start`` on: (their text, their 1-based lines, comment line indices).

    Unfiltered (a body known to hold no ``#`` and no empty line) is the fast case for long files.
    """
    if not filtered:
        rows = physical[start:]
        return rows, np.arange(start + 1, start + 1 + len(rows), dtype=np.int64), []
    keep = [i for i in range(start, len(physical)) if _is_data(physical[i])]
    comments = [i for i in range(start, len(physical)) if _is_comment(physical[i])]
    return [physical[i] for i in keep], np.asarray(keep, dtype=np.int64) + 1, comments


def parse_table(text: str, source: str, *, filtered: bool = False) -> Table:
    """Parse the text of a recording (see :func:`decode_text`) into a :class:`Table`.

    Parameters
    ----------
    text : str
        The file's text, newlines normalised.
    source : str
        The file name, for messages.
    filtered : bool
        Look at every line for comments and blank lines. Without it, a body with no ``#`` and no
        empty line is taken whole (fast); if that fails to parse, the parse is redone filtered.

    Raises
    ------
    DataError
        Naming the file and line: no header, header only, ragged rows, empty or non-numeric cells.
        A partial last line without a newline is dropped with a warning instead.
    """
    physical = text.split("\n")
    unterminated = not text.endswith("\n")
    if not unterminated:
        physical.pop()  # the empty string after the final newline
    header_index = next((i for i, line in enumerate(physical) if _is_data(line)), None)
    if header_index is None:
        raise DataError(f"{source}: no header and no data, only comment lines")
    first_row = header_index + 1
    commented = _commented_header(physical, header_index)
    if commented is not None:  # the names in a comment line, the numbers start at once
        header_index, first_row = commented, header_index
    header_text = physical[header_index] if commented is None else _comment_text(physical[header_index])
    header_line = header_index + 1
    if not filtered:
        body_offset = sum(len(physical[i]) + 1 for i in range(first_row)) - 1  # at the header's \n
        filtered = text.find("#", body_offset) >= 0 or text.find("\n\n", body_offset) >= 0
    rows, lines, body_comments = _data_rows(physical, first_row, filtered)
    if not rows:
        raise DataError(f"{source}: header only (line {header_line}), no data rows")
    delimiter = sniff_delimiter(header_text, rows[0])
    names = _header_names(header_text, delimiter, source, header_line)
    if delimiter != "," and "," in rows[0]:
        rows = [row.replace(",", ".") for row in rows]  # decimal commas
    warnings = []
    if unterminated and lines[-1] == len(physical):
        try:
            _parse_row(rows[-1], delimiter, names)
        except _RowError as exc:
            detail = exc.problem if exc.column is None else f"column '{exc.column}': {exc.problem}"
            warnings.append(f"{source} line {lines[-1]}: incomplete last line dropped ({detail})")
            rows.pop()
            lines = lines[:-1]
            if not rows:
                raise DataError(
                    f"{source}: header only (line {header_line}); its one data line is incomplete"
                ) from None
    if not text.isascii():
        _check_ascii_cells(rows, lines, delimiter, names, source)
    hint = None
    try:
        with warnings_module.catch_warnings():
            warnings_module.simplefilter("error")  # "input contained no data" and the like
            values = np.loadtxt(
                rows, delimiter=delimiter, dtype=np.float64, ndmin=2, comments=None, quotechar='"'
            )
    except (ValueError, UserWarning) as exc:
        values = None
        found = _FAST_PARSER_ROW.search(str(exc))
        hint = int(found.group(1)) if found else None
    if values is None or values.shape != (len(rows), len(names)):
        if not filtered and "" in map(str.strip, rows):  # lines of blanks: look at every line
            return parse_table(text, source, filtered=True)
        values = _parse_precisely(rows, lines, delimiter, names, source, hint)
    comment_lines = [i for i in range(header_index) if physical[i].strip()] + body_comments
    return Table(
        names=names,
        values=values,
        lines=lines,
        header_line=header_line,
        comments=tuple(_comment_text(physical[i]) for i in comment_lines),
        metadata=_metadata(physical, comment_lines),
        warnings=tuple(warnings),
        unterminated_last=unterminated and lines[-1] == len(physical),
    )


def _metadata(physical: list[str], comment_lines: list[int]) -> dict[str, tuple[str, int]]:
    """``# key: value`` pairs of the comment lines; the first of a key wins."""
    found: dict[str, tuple[str, int]] = {}
    for index in comment_lines:
        match = _KEY_VALUE.match(_comment_text(physical[index]))
        if match:
            key = match.group(1).strip().lower().replace(" ", "_").replace("-", "_")
            found.setdefault(key, (match.group(2), index + 1))
    return found
