"""From a file's content to validated columns: CSV tables, ``.npz`` archives, JSON sidecars.

:class:`Source` is what a file says, before units, data type and rate are applied by
:mod:`.loader`. Checks shared by every format (finite numbers, t strictly increasing, integer seq)
happen here, with messages naming the file and the line (CSV) or row (``.npz``).
"""

from __future__ import annotations

import io
import json
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vgyro_gui.errors import DataError
from vgyro_gui.io.csv_parse import Table

#: spellings of the metadata keys, in comments, .npz arrays and sidecars
_KEYS = {
    "units": "units",
    "unit": "units",
    "data_type": "data_type",
    "data": "data_type",
    "rate_hz": "rate_hz",
    "rate": "rate_hz",
    "sample_rate": "rate_hz",
}


#: gyro column names that look like a time column under another name
_TIME_LIKE = ("t_s", "t(s)", "t [s]", "timestamp", "seconds")


@dataclass
class Source:
    """The columns of a recording file and what it declares about them (internal, mutable)."""

    name: str
    names: tuple[str, ...]
    gyros: NDArray[np.float64]
    locate: Callable[[int], str]
    t: NDArray[np.float64] | None = None
    host_t: NDArray[np.float64] | None = None
    seq: NDArray[np.int64] | None = None
    #: canonical key -> (value, where: "line 3" or "array 'units'")
    metadata: dict[str, tuple[str, str]] = field(default_factory=dict)
    comments: tuple[str, ...] = ()
    warnings: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Sidecar:
    """The known keys of a ``FILE.json`` beside a recording (units, data_type, rate_hz)."""

    path: str
    values: dict[str, object]


def _canonical(metadata: dict[str, tuple[str, str]]) -> dict[str, tuple[str, str]]:
    found: dict[str, tuple[str, str]] = {}
    for key, value in metadata.items():
        if key in _KEYS:
            found.setdefault(_KEYS[key], value)
    return found


def source_from_table(table: Table, name: str, special: tuple[str, ...], warnings: list[str]) -> Source:
    """Give the columns of a parsed CSV their roles and validate them.

    Parameters
    ----------
    table : Table
        From :func:`vgyro_gui.io.csv_parse.parse_table`.
    name : str
        The file name, for messages.
    special : tuple of str
        The names of the time, host-time and sequence columns (in that order), matched
        case-insensitively; every other column is a gyro.
    warnings : list of str
        Warnings so far (from decoding); the table's are added.
    """
    lowered = [column.lower() for column in table.names]
    roles = {role: lowered.index(role) if role in lowered else None for role in special}
    gyro_columns = [i for i, column in enumerate(lowered) if column not in special]
    if not gyro_columns:
        raise DataError(
            f"{name} line {table.header_line}: no gyro column (the columns are "
            f"{', '.join(table.names)}; every column but {', '.join(special)} is a gyro)"
        )

    def column(role: str) -> NDArray[np.float64] | None:
        index = roles[role]
        return None if index is None else table.values[:, index]

    t_name, host_name, seq_name = special
    source = Source(
        name=name,
        names=tuple(table.names[i] for i in gyro_columns),
        gyros=table.values[:, gyro_columns],
        locate=lambda row: f"line {table.lines[row]}",
        t=column(t_name),
        host_t=column(host_name),
        metadata=_canonical({k: (v, f"line {line}") for k, (v, line) in table.metadata.items()}),
        comments=table.comments,
        warnings=[*warnings, *table.warnings],
    )
    for gyro in source.names:
        if gyro.lower().startswith("time") or gyro.lower() in _TIME_LIKE:
            source.warnings.append(
                f"{name} line {table.header_line}: column '{gyro}' is read as a gyro; "
                "call the time column 't' (seconds) to use it as time"
            )
    check_finite(source, table.values, table.names)
    seq = column(seq_name)
    if seq is not None:
        source.seq = integer_column(source, seq, table.names[roles[seq_name]])
    check_time(source, table.unterminated_last)
    return source


def check_finite(source: Source, values: NDArray[np.float64], names: tuple[str, ...]) -> None:
    """Raise a DataError at the first NaN or infinity (row-major order)."""
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataError(
            f"{source.name} {source.locate(row)}, column '{names[col]}': "
            f"{values[row, col]} is not a finite number"
        )


def integer_column(source: Source, values: NDArray[np.float64], name: str) -> NDArray[np.int64]:
    """A column that must hold whole numbers (the sequence counter)."""
    fraction = np.flatnonzero(values != np.rint(values))
    if len(fraction):
        row = fraction[0]
        raise DataError(
            f"{source.name} {source.locate(row)}, column '{name}': {values[row]} is not a whole number"
        )
    return values.astype(np.int64)


def check_time(source: Source, unterminated_last: bool = False) -> None:
    """t must increase strictly; a bad last row without a newline is dropped with a warning."""
    if source.t is None or len(source.t) < 2:
        return
    bad = np.flatnonzero(np.diff(source.t) <= 0)
    if len(bad) == 0:
        return
    row = int(bad[0]) + 1
    if unterminated_last and row == len(source.t) - 1:
        source.warnings.append(
            f"{source.name} {source.locate(row)}: incomplete last line dropped (its t does not increase)"
        )
        for attribute in ("t", "host_t", "seq", "gyros"):
            value = getattr(source, attribute)
            if value is not None:
                setattr(source, attribute, value[:-1])
        return
    raise DataError(
        f"{source.name} {source.locate(row)}: t = {source.t[row]:g} s is not after "
        f"t = {source.t[row - 1]:g} s on {source.locate(row - 1)} (t must increase strictly)"
    )


def _npz_text(array: np.ndarray) -> str:
    return str(array.item() if array.ndim == 0 else array.tolist())


def read_npz(data: bytes, name: str) -> Source:
    """A :class:`Source` from the bytes of an ``.npz``: arrays ``gyros`` (N x n or N), optional
    ``t``, ``host_t``, ``seq``, ``names``, ``units``, ``data_type``, ``rate_hz``, ``comments``."""
    try:
        archive = np.load(io.BytesIO(data), allow_pickle=False)
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise DataError(f"{name}: a single NumPy array, not an .npz archive with a 'gyros' array")
        with archive:
            arrays = {key: archive[key] for key in archive.files}
    except (zipfile.BadZipFile, zlib.error, ValueError, OSError, EOFError) as exc:
        raise DataError(f"{name}: not a valid .npz archive ({exc})") from None
    if "gyros" not in arrays:
        raise DataError(
            f"{name}: no 'gyros' array (the archive holds {', '.join(sorted(arrays)) or 'nothing'})"
        )
    gyros = arrays["gyros"]
    if gyros.ndim == 1:
        gyros = gyros[:, None]
    if gyros.ndim != 2 or gyros.shape[1] == 0 or not np.issubdtype(gyros.dtype, np.number):
        raise DataError(f"{name}: 'gyros' must be an N x n array of numbers, not {gyros.dtype} {gyros.shape}")
    gyros = gyros.astype(np.float64)
    names = tuple(str(v) for v in arrays["names"].ravel()) if "names" in arrays else ()
    if not names:
        names = tuple(f"gyro{i + 1}" for i in range(gyros.shape[1]))
    if len(names) != gyros.shape[1]:
        raise DataError(f"{name}: 'names' has {len(names)} entries for {gyros.shape[1]} gyro columns")
    source = Source(
        name=name,
        names=names,
        gyros=gyros,
        locate=lambda row: f"row {row + 1}",
        metadata={
            _KEYS[key]: (_npz_text(arrays[key]), f"array '{key}'")
            for key in ("units", "data_type", "rate_hz")
            if key in arrays
        },
        comments=tuple(str(v) for v in arrays["comments"].ravel()) if "comments" in arrays else (),
    )
    columns = {}
    for key in ("t", "host_t", "seq"):
        if key in arrays:
            column = arrays[key]
            if column.shape != (len(gyros),) or not np.issubdtype(column.dtype, np.number):
                raise DataError(
                    f"{name}: '{key}' must be {len(gyros)} numbers, not {column.dtype} {column.shape}"
                )
            columns[key] = column.astype(np.float64)
    check_finite(source, gyros, names)
    for key, column in columns.items():
        check_finite(source, column[:, None], (key,))
    source.t = columns.get("t")
    source.host_t = columns.get("host_t")
    if "seq" in columns:
        source.seq = integer_column(source, columns["seq"], "seq")
    check_time(source)
    return source


def read_sidecar(path: Path, source: Source) -> Sidecar | None:
    """The known keys of the JSON sidecar at ``path``, or None when there is none.

    A sidecar that is not valid JSON (a recorder killed while writing it) is ignored with a warning
    in ``source.warnings``: the recording itself still loads. Unknown keys are ignored.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError) as exc:
        source.warnings.append(f"{path}: sidecar ignored ({exc})")
        return None
    try:
        content = json.loads(text)
    except json.JSONDecodeError as exc:
        source.warnings.append(f"{path} line {exc.lineno}: sidecar ignored, not valid JSON ({exc.msg})")
        return None
    if not isinstance(content, dict):
        source.warnings.append(f"{path}: sidecar ignored, not a JSON object")
        return None
    values: dict[str, object] = {}
    for key, value in content.items():
        if key in _KEYS and value is not None:
            values.setdefault(_KEYS[key], value)
    return Sidecar(str(path), values)
