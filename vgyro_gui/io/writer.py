"""Writing a whole recording at once (simulations, exports, the bundled sample) in the format
:func:`vgyro_gui.io.loader.load_recording` reads.

CSV (``.csv``, comma) and TSV (``.tsv``/``.tab``/``.txt``, tab): ``#`` comment lines with
``units``, ``data`` and ``rate_hz``, the header ``t[,host_t][,seq],gyro1,...``, one row per sample
(t to 1 ns, host_t to 1 us, gyros to 12 significant digits). ``.npz``: the arrays exactly.
Files are written through :mod:`vgyro_gui.io.outputs` (a temporary name renamed into place, so a
reader never sees half a file; a stream written through). Live,
crash-safe recording is :mod:`vgyro_gui.acquisition.recorder`'s job.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vgyro_gui.core.preprocess import normalize_data_type, normalize_units
from vgyro_gui.errors import DataError
from vgyro_gui.io.channel_names import column_name_problem, repeated_name
from vgyro_gui.io.loader import SIDECAR_MARKER, sidecar_path
from vgyro_gui.io.outputs import own_descriptor, write_output
from vgyro_gui.io.readers import MISSING_NAN

#: file extension -> delimiter (None: a NumPy .npz archive)
FORMATS: dict[str, str | None] = {".csv": ",", ".tsv": "\t", ".tab": "\t", ".txt": "\t", ".npz": None}
_ROWS_PER_CHUNK = 50_000
_RESERVED = ("t", "host_t", "seq")


def _column(values: ArrayLike | None, rows: int, what: str) -> NDArray[np.float64] | None:
    if values is None:
        return None
    column = np.asarray(values, dtype=np.float64)
    if column.shape != (rows,):
        raise ValueError(f"{what} has shape {column.shape}, expected ({rows},)")
    return column


def _gyro_names(names: Sequence[str] | None, count: int) -> tuple[str, ...]:
    """The column names after ``t``: each one a header cell the reader splits and strips back to
    itself, none a column the writer adds (:mod:`vgyro_gui.io.channel_names`; ``acc*``-like names
    are written as given and read back as those channels)."""
    chosen = tuple(f"gyro{i + 1}" for i in range(count)) if names is None else tuple(map(str, names))
    if len(chosen) != count:
        raise ValueError(f"{len(chosen)} names for {count} gyro columns")
    for name in chosen:
        problem = column_name_problem(name) or (name.lower() in _RESERVED and "a column the writer adds")
        if problem:
            raise ValueError(f"unusable gyro column name {name!r}: {problem}")
    if (again := repeated_name(chosen)) is not None:
        raise ValueError(f"the column names repeat {again!r} (case is ignored)")
    return chosen


def write_recording(
    path: str | os.PathLike[str],
    t: ArrayLike | None,
    gyros: ArrayLike,
    names: Sequence[str] | None = None,
    units: str = "deg/s",
    data_type: str = "rate",
    comments: Iterable[str] = (),
    sidecar: Mapping[str, Any] | None = None,
    *,
    rate_hz: float | None = None,
    host_t: ArrayLike | None = None,
    seq: ArrayLike | None = None,
    missing: bool = False,
) -> Path:
    """Write a recording to CSV, TSV or ``.npz``, chosen by the extension of ``path``.

    Parameters
    ----------
    path : str or PathLike
        ``.csv``, ``.tsv`` (also ``.tab``, ``.txt``) or ``.npz``; an existing file is replaced.
    t : array_like, shape (N,), or None
        Sample times in s, strictly increasing. None writes no time column (then give
        ``rate_hz``).
    gyros : array_like, shape (N, n) or (N,)
        One column per gyro, in ``units``.
    names : sequence of str, optional
        Gyro column names; default ``gyro1``...
    units : str
        ``deg/s``, ``rad/s``, ``deg/h`` (``deg``/``rad`` for angle data).
    data_type : str
        ``rate``, ``angle`` or ``delta-angle``.
    comments : iterable of str
        Extra comment lines (CSV: ``# ...`` lines; ``.npz``: a ``comments`` array).
    sidecar : mapping, optional
        Written as JSON to ``FILE.csv.json`` beside the recording (:func:`sidecar_path`).
    rate_hz : float, optional
        Nominal sample rate in Hz, stored as ``# rate_hz:`` (or an array in ``.npz``).
    host_t, seq : array_like, shape (N,), optional
        Host arrival times (s) and frame sequence numbers.
    missing : bool
        Allow NaN in ``gyros`` (a value not measured, e.g. a despiked gyro in ``vgyro fuse --output``;
        CSV ``nan``), declared in the file when there are any (``# missing: nan``, an ``.npz``'s
        ``missing`` array) so that the loader reads them back; infinite values are refused either way.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    DataError
        For an unknown extension or a file that cannot be written.
    ValueError
        For inconsistent arrays or unusable column names.
    """
    target = Path(path)
    delimiter = recording_delimiter(target)
    values = np.asarray(gyros, dtype=np.float64)
    values = values.reshape(len(values), -1) if values.ndim == 1 else values
    if values.ndim != 2 or values.shape[1] == 0:
        raise ValueError(f"gyros has shape {values.shape}, expected (N, n)")
    rows = len(values)
    columns = {
        key: column
        for key, column in (
            ("t", _column(t, rows, "t")),
            ("host_t", _column(host_t, rows, "host_t")),
            ("seq", _column(seq, rows, "seq")),
        )
        if column is not None
    }
    for key, column in (("gyros", values), *columns.items()):
        bad = np.isinf(column) if missing and key == "gyros" else ~np.isfinite(column)
        if np.any(bad):
            raise ValueError(f"{key} holds NaN or infinite values, which a recording cannot")
    if "t" in columns and np.any(np.diff(columns["t"]) <= 0):
        raise ValueError("t must increase strictly")
    meta: dict[str, Any] = {"units": normalize_units(units), "data_type": normalize_data_type(data_type)}
    if rate_hz is not None:
        meta["rate_hz"] = float(rate_hz)
    if missing and np.isnan(values).any():
        meta["missing"] = MISSING_NAN
    gyro_names = _gyro_names(names, values.shape[1])
    notes = [line for comment in comments for line in str(comment).splitlines()]
    if delimiter is None:
        _atomic(target, lambda out: _write_npz(out, columns, values, gyro_names, meta, notes), binary=True)
    else:
        _atomic(target, lambda out: _write_text(out, delimiter, columns, values, gyro_names, meta, notes))
    if sidecar is not None and own_descriptor(target) is None:  # stdout has no file beside it
        text = json.dumps({SIDECAR_MARKER: 1, **sidecar}, indent=1) + "\n"
        _atomic(sidecar_path(target), lambda out: out.write(text))
    return target


def recording_delimiter(path: Path) -> str | None:
    """The column delimiter of the recording format ``path``'s extension names (None: ``.npz``);
    ``-`` (stdout) is CSV.

    Raises
    ------
    DataError
        For an extension that is not a recording format.
    """
    suffix = ".csv" if str(path) == "-" else path.suffix.lower()
    if suffix not in FORMATS:
        raise DataError(f"{path}: unknown recording format '{suffix}' (use {', '.join(FORMATS)})")
    return FORMATS[suffix]


def _atomic(target: Path, write: Any, binary: bool = False) -> None:
    """Call ``write(file)`` on the output ``target`` (:func:`~vgyro_gui.io.outputs.write_output`)."""
    write_output(target, write, binary=binary, what="recording")


def _write_text(
    out: IO[str],
    delimiter: str,
    columns: dict[str, NDArray[np.float64]],
    values: NDArray[np.float64],
    names: tuple[str, ...],
    meta: dict[str, Any],
    notes: list[str],
) -> None:
    row_format = text_header(out, delimiter, list(columns), names, meta, notes)
    text_rows(out, row_format, np.column_stack([*columns.values(), values]))


def text_header(
    out: IO[str],
    delimiter: str,
    keys: list[str],
    names: Sequence[str],
    meta: dict[str, Any],
    notes: list[str],
) -> str:
    """Write a text recording's comment lines and header (columns ``keys`` then ``names``); returns the
    row format for :func:`text_rows`."""
    out.write("# vgyro recording\n")
    out.write(f"# units: {meta['units']}\n# data: {meta['data_type']}\n")
    if "rate_hz" in meta:
        out.write(f"# rate_hz: {meta['rate_hz']:.17g}\n")
    if "missing" in meta:
        out.write(f"# missing: {meta['missing']}\n")
    out.writelines(f"# {note}\n" for note in notes)
    out.write(delimiter.join([*keys, *names]) + "\n")
    formats = {"t": "%.9f", "host_t": "%.6f", "seq": "%d"}
    return delimiter.join([*(formats[key] for key in keys), *["%.12g"] * len(names)]) + "\n"


def text_rows(out: IO[str], row_format: str, table: NDArray[np.float64]) -> None:
    """Write the rows of ``table`` in ``row_format`` (from :func:`text_header`)."""
    for start in range(0, len(table), _ROWS_PER_CHUNK):
        chunk = table[start : start + _ROWS_PER_CHUNK]
        out.write((row_format * len(chunk)) % tuple(chunk.ravel().tolist()))  # one % per chunk: fast


def _write_npz(
    out: IO[bytes],
    columns: dict[str, NDArray[np.float64]],
    values: NDArray[np.float64],
    names: tuple[str, ...],
    meta: dict[str, Any],
    notes: list[str],
) -> None:
    arrays: dict[str, np.ndarray] = {key: column for key, column in columns.items()}
    if "seq" in arrays:
        arrays["seq"] = arrays["seq"].astype(np.int64)
    arrays["gyros"] = values
    np.savez(out, **arrays, **npz_metadata(names, meta, notes))  # type: ignore[arg-type]  # numpy stub: savez(**arrays)


def npz_metadata(names: Sequence[str], meta: dict[str, Any], notes: list[str]) -> dict[str, np.ndarray]:
    """The small arrays of a recording's ``.npz`` beside its columns: ``names``, the ``meta`` keys
    (units, data_type, rate_hz, missing) and ``comments`` when there are notes."""
    arrays = {"names": np.array(names, dtype=str), **{key: np.array(value) for key, value in meta.items()}}
    if notes:
        arrays["comments"] = np.array(notes, dtype=str)
    return arrays
