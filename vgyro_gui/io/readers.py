"""From a file's content to validated columns: CSV tables, ``.npz`` archives, JSON sidecars.

:class:`Source` is what a file says, before units, data type and rate are applied by
:mod:`.loader`. Checks shared by every format (finite numbers, t strictly increasing, integer seq)
happen here, with messages naming the file and the line (CSV) or row (``.npz``).
"""

from __future__ import annotations

import io
import zipfile
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from vgyro_gui.errors import DataError
from vgyro_gui.io.bad_rows import BadRows
from vgyro_gui.io.channel_names import check_gyro_names
from vgyro_gui.io.column_roles import assign_roles
from vgyro_gui.io.csv_parse import Table
from vgyro_gui.io.files import read_json

#: spellings of the metadata keys, in comments, .npz arrays and sidecars
_KEYS = {
    "units": "units",
    "unit": "units",
    "data_type": "data_type",
    "data": "data_type",
    "rate_hz": "rate_hz",
    "rate": "rate_hz",
    "sample_rate": "rate_hz",
    "missing": "missing",
}
#: the one value of the ``missing`` key: gyro cells that are NaN were not measured (vgyro writes it,
#: ``vgyro fuse --output`` with a gyro despiked); without it a NaN cell is refused as a corrupt value
MISSING_NAN = "nan"


#: gyro column names that look like a time column under another name

#: an .npz may expand to this many times its size (gyro samples are noise: they compress by less than
#: 3x, a constant column far more), and to NPZ_MIN_LIMIT bytes whatever its size
NPZ_MAX_EXPANSION = 50
NPZ_MIN_LIMIT = 64 << 20
#: a rate beyond this, deg/s, is outside physical sense (rate tables turn at ~1e4 deg/s at most;
#: MEMS gyros saturate below 1e4 deg/s): a unit mistake, a corrupt cell or a sensor's overflow marker
MAX_RATE_DEG_S = 1e6
#: a gyro whose every non-zero rate is below this, deg/s, is refused: no gyro resolves it (the best
#: fibre-optic gyros drift 3e-8 deg/s), so the units are wrong. The analysis itself keeps full
#: precision down to about 1e-70 deg/s (x^4 in the covariance nears the smallest double, 2e-308)
MIN_PEAK_DEG_S = 1e-30
#: the sample rates that make physical sense for a gyro recording, Hz
RATE_RANGE_HZ = (1e-3, 1e6)
#: any cell beyond this magnitude is refused before units are applied (converting it could overflow)
MAX_CELL = 1e100
#: |t| or |host_t| beyond this, s (3e12 years), cannot be a time in s, ms, us or ns since any epoch
MAX_TIME = 1e20
#: every integer up to 2**53 is exact in float64; a sequence number beyond it cannot be a frame counter
MAX_SEQ = 2**53
#: rows per block in the checks of large arrays (their temporaries stay a few MB)
_CHECK_ROWS = 1 << 16
#: the largest float32 (3.4e38): devices write it as an overflow or "no data" marker
FLOAT32_MAX = float(np.finfo(np.float32).max)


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
    #: the unit the time column's name declares ("s", "ms", "us", "ns"), None when it declares none
    time_unit: str | None = None
    #: another tool's time column (not vgyro's ``t``): stamps since an epoch, made to start at 0
    foreign_time: bool = False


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


def source_from_table(
    table: Table,
    name: str,
    warnings: list[str],
    *,
    time_column: str | None = None,
    gyro_columns: Sequence[str] | None = None,
    bad_rows: BadRows | None = None,
) -> Source:
    """Give the columns of a parsed CSV their roles (:func:`~vgyro_gui.io.column_roles.assign_roles`)
    and validate them.

    Parameters
    ----------
    table : Table
        From :func:`vgyro_gui.io.csv_parse.parse_table`.
    name : str
        The file name, for messages.
    warnings : list of str
        Warnings so far (from decoding); the table's and the roles' notes are added.
    time_column, gyro_columns : optional
        The time column's name (``"none"``: no time column) and the gyro columns' names, as the user
        says; by default the roles come from the names.
    bad_rows : BadRows, optional
        Rows with a cell not finite or a time not increasing are skipped and counted there
        (:mod:`vgyro_gui.io.bad_rows`) instead of refusing the file.
    """
    where = f"{name} line {table.header_line}"
    asked = [column.lower() for column in gyro_columns or ()]
    repeated = sorted({column for column in asked if asked.count(column) > 1})
    if repeated:
        raise DataError(
            f"{name}: the gyro columns asked for name {', '.join(repeated)} twice (give each once)"
        )
    try:
        roles = assign_roles(table.names, time_column=time_column, gyro_columns=gyro_columns)
    except KeyError as exc:
        raise DataError(f"{where}: {exc.args[0]}") from None
    channels = sorted(roles.gyros + roles.aux) if gyro_columns is None else roles.gyros + roles.aux
    if not channels:  # auxiliary channels alone: io.loader.split_aux says so
        raise DataError(
            f"{where}: no gyro column (the columns are {', '.join(table.names)}; every column but "
            "the time, host_t and seq columns and the accelerometer, temperature or magnetometer "
            "channels is a gyro)"
        )

    def column(index: int | None) -> NDArray[np.float64] | None:
        return None if index is None else table.values[:, index]

    metadata = _canonical({k: (v, f"line {line}") for k, (v, line) in table.metadata.items()})
    read = [i for i in range(len(table.names)) if i not in roles.ignored]  # a left-out column may hold NaN
    if bad_rows is not None:
        nan_ok = roles.gyros if metadata.get("missing", ("",))[0].strip().lower() == MISSING_NAN else []
        table = bad_rows.drop_unusable(table, read, roles.time, nan_ok, MAX_CELL)
    source = Source(
        name=name,
        names=tuple(roles.names[i] for i in channels),
        gyros=table.values[:, _columns(channels)],
        locate=lambda row: f"line {table.lines[row]}",
        t=column(roles.time),
        host_t=column(roles.host_time),
        metadata=metadata,
        comments=table.comments,
        warnings=[*warnings, *table.warnings, *(f"{where}: {note}" for note in roles.notes)],
        time_unit=roles.time_unit,
        foreign_time=roles.time is not None and table.names[roles.time].strip().lower() != "t",
    )
    if roles.rate_units is None and any(roles.gyro_units):
        _each_in_its_unit(table, roles, where, source.warnings)
    if roles.rate_units is not None:
        declared = metadata.setdefault(
            "units", (roles.rate_units, f"line {table.header_line} (column names)")
        )
        if declared[0] != roles.rate_units:
            source.warnings.append(
                f"{name}: the units are {declared[0]} by {declared[1]}; "
                f"the column names say {roles.rate_units}"
            )
    if declares_missing(source):
        gyros = list(roles.gyros)
        check_finite(source, table.values, table.names, columns=[i for i in read if i not in gyros])
        check_finite(source, table.values, table.names, gyros, missing_ok=True)
    else:
        check_finite(source, table.values, table.names, columns=None if not roles.ignored else read)
    if roles.seq is not None:
        source.seq = integer_column(source, table.values[:, roles.seq], table.names[roles.seq])
    check_time(source, table.unterminated_last)
    if roles.time is None:  # a time under a name vgyro does not know is then likely among the "gyros"
        _warn_of_clocks(source, table.names, roles.gyros, table.values)
    _own_memory(source, table.values, channels)
    return source


def _own_memory(source: Source, values: NDArray[np.float64], channels: list[int]) -> None:
    """Give ``source``'s time columns arrays of their own and its channels (columns ``channels`` of
    ``values``, the table the reader made) the table's memory, compacted in place: then nothing holds
    the table's other columns, and the time column is let go by whoever drops it (``vgyro fuse``
    without ``--output``: 0.35 GB of 12 h at 1 kHz). The channels end C-contiguous, as an .npz's.

    The rows are moved block by block towards the start (a row's channels never land beyond its own
    place) and the array is then shrunk to them (``realloc``: the tail goes back to the system), so
    the memory held never grows beyond the table and the time columns' copies. A table that is not
    an array's own contiguous memory, or whose channels are every column, is left as it is."""
    rows, columns = len(source.gyros), values.shape[1]  # the rows kept (check_time may drop the last)
    for key in ("t", "host_t"):
        column = getattr(source, key)
        if column is not None and np.may_share_memory(column, values):
            setattr(source, key, column.copy())
    kept = len(channels)
    if kept == columns or not np.may_share_memory(source.gyros, values):
        return  # the whole table, or a copy of its channels already (columns not side by side)
    if values.base is not None or not values.flags.c_contiguous or not values.flags.owndata:
        return
    first = channels[0]  # a view of the table: its columns side by side (_columns)
    flat = values.reshape(-1)
    for start in _row_blocks(rows):
        block = values[
            start : min(rows, start + _CHECK_ROWS), first : first + kept
        ].copy()  # then overwritten
        flat[start * kept : start * kept + block.size] = block.reshape(-1)
    del flat
    source.gyros = np.empty((0, kept))  # no view of the table left while it shrinks
    values.resize((rows * kept,), refcheck=False)
    source.gyros = values.reshape(rows, kept)


def _each_in_its_unit(table: Table, roles, where: str, warnings: list[str]) -> None:
    """Gyro columns whose names declare different rate units: each converted to deg/s in place (and
    ``roles.rate_units`` set to it); a DataError when some declare a unit and others none (a column
    read in the wrong unit is off by 57.3)."""
    from vgyro_gui.core.preprocess import to_deg_per_s

    names = [table.names[i] for i in roles.gyros]
    bare = [n for n, u in zip(names, roles.gyro_units) if u is None]
    if bare:
        declared = ", ".join(f"'{n}'" for n, u in zip(names, roles.gyro_units) if u is not None)
        raise DataError(
            f"{where}: the gyro columns {declared} declare their units but {', '.join(map(repr, bare))} "
            "not: say each gyro column's unit in its name (e.g. 'gz [deg/s]'), or choose the columns "
            "with --gyro-columns"
        )
    for i, unit in zip(roles.gyros, roles.gyro_units):
        table.values[:, i] = to_deg_per_s(table.values[:, i], unit)
    roles.rate_units = "deg/s"
    said = ", ".join(f"'{n}' in {u}" for n, u in zip(names, roles.gyro_units))
    warnings.append(f"{where}: the gyro columns declare different units ({said}): each converted to deg/s")


#: rows from which a gyro column rising at every row is taken for a clock (a static rate does not)
CLOCK_ROWS = 100


def _warn_of_clocks(source: Source, names: tuple[str, ...], gyros: list[int], values: NDArray) -> None:
    """A warning for each gyro column that rises at every one of its (at least :data:`CLOCK_ROWS`)
    rows: a time or a counter named in a way vgyro does not know, not a rate."""
    if len(values) < CLOCK_ROWS:
        return
    for i in gyros:
        column = values[:, i]
        if np.all(column[1:] > column[:-1]):
            source.warnings.append(
                f"{source.name}: column '{names[i]}' rises at every row, as a clock or a counter does, "
                f"yet is read as a gyro: if it is the time, say --time-column '{names[i]}'"
            )


def _columns(indices: list[int]) -> slice | list[int]:
    """A slice for consecutive column ``indices`` (so that taking them is a view, not a copy)."""
    if indices == list(range(indices[0], indices[-1] + 1)):
        return slice(indices[0], indices[-1] + 1)
    return indices


def _row_blocks(rows: int) -> range:
    """Starts of the row blocks the checks of large arrays go through (bounded temporaries)."""
    return range(0, rows, _CHECK_ROWS)


def _marker(value: float) -> str:
    """An explanation of a value that is float32's largest (a device's overflow marker)."""
    return (
        " (float32's largest value: a sensor's overflow or no-data marker?)"
        if (abs(abs(value) / FLOAT32_MAX - 1.0) < 1e-3)
        else ""
    )


def declares_missing(source: Source) -> bool:
    """Whether the file declares NaN gyro cells as values not measured (``missing: nan``)."""
    declared = source.metadata.get("missing")
    return declared is not None and declared[0].strip().lower() == MISSING_NAN


def check_finite(
    source: Source,
    values: NDArray[np.float64],
    names: tuple[str, ...],
    columns: list[int] | None = None,
    *,
    missing_ok: bool = False,
) -> None:
    """Raise a DataError at the first NaN, infinity or cell beyond :data:`MAX_CELL` (row-major), in
    every column or in ``columns`` only (indices).

    With ``missing_ok`` (the gyro columns of a file that declares ``missing: nan``) a NaN cell is a
    value not measured, counted in a note, but a row with no value at all is refused (a gap is a row
    left out)."""
    columns = list(range(values.shape[1])) if columns is None else columns
    nan_cells = 0
    for start in _row_blocks(len(values)):
        block = values[start : start + _CHECK_ROWS][:, _columns(columns)]
        bad = ~(np.abs(block) <= MAX_CELL)
        if missing_ok:
            missing = np.isnan(block)
            bad &= ~missing
            empty = np.flatnonzero(missing.all(axis=1))
            if empty.size and not bad[: empty[0] + 1].any():
                raise DataError(
                    f"{source.name} {source.locate(start + int(empty[0]))}: no gyro has a value (nan in "
                    "every gyro column): a sample not measured at all is a row left out"
                )
            nan_cells += int(missing.sum())
        if bad.any():
            row, col = np.argwhere(bad)[0]
            _refuse_cell(source, block[row, col], start + row, names[columns[col]])
    if nan_cells:
        source.warnings.append(
            f"{source.name}: {nan_cells:,} gyro value{'s' if nan_cells > 1 else ''} not measured "
            f"(nan, as the file declares by 'missing: nan'): the statistics skip them"
        )


def _refuse_cell(source: Source, value: float, row: int, name: str) -> None:
    problem = (
        "is not a finite number"
        if not np.isfinite(value)
        else f"is outside physical sense (|value| above {MAX_CELL:g})"
    )
    raise DataError(
        f"{source.name} {source.locate(row)}, column '{name}': {value:g} {problem}{_marker(value)}"
    )


def integer_column(source: Source, values: NDArray[np.float64], name: str) -> NDArray[np.int64]:
    """A column that must hold whole numbers below 2**53 in magnitude (the sequence counter)."""
    big = np.flatnonzero(np.abs(values) > MAX_SEQ)
    if len(big):
        row = big[0]
        raise DataError(
            f"{source.name} {source.locate(row)}, column '{name}': {values[row]:g} is beyond 2^53, "
            "which no frame counter reaches (float64 no longer holds every whole number there)"
        )
    fraction = np.flatnonzero(values != np.rint(values))
    if len(fraction):
        row = fraction[0]
        raise DataError(
            f"{source.name} {source.locate(row)}, column '{name}': {values[row]} is not a whole number"
        )
    seq = values.astype(np.int64)
    repeated = np.flatnonzero(np.diff(seq) == 0)
    if len(repeated):
        row = int(repeated[0]) + 1
        raise DataError(
            f"{source.name} {source.locate(row)}, column '{name}': {seq[row]} repeats the sequence "
            f"number of {source.locate(row - 1)} (a frame recorded twice?)"
        )
    return seq


def check_rate_hz(rate: float, where: str) -> float:
    """``rate`` if it is a sample rate within :data:`RATE_RANGE_HZ`; a DataError saying so otherwise."""
    low, high = RATE_RANGE_HZ
    if not low <= rate <= high:
        raise DataError(
            f"{where}: a sample rate of {rate:g} Hz is outside physical sense "
            f"({low:g} to {high:g} Hz expected)"
        )
    return rate


def check_rates(
    name: str, rates: NDArray[np.float64], names: tuple[str, ...], locate: Callable[[int], str]
) -> None:
    """Refuse rates (deg/s) outside physical sense: beyond :data:`MAX_RATE_DEG_S`, or a gyro whose every
    non-zero value is below :data:`MIN_PEAK_DEG_S`.

    ``locate(row)`` names the file line or row of rate ``row``.
    """
    if rates.size == 0:
        return
    # max |rate| of each gyro, without a temporary |rates|; column by column, as numpy's axis-0
    # reduction of an (N, 3) array runs 3 elements at a time (10x slower: 0.3 s at 2.9e6 x 3)
    peak = np.array([max(rates[:, col].max(), -rates[:, col].min()) for col in range(rates.shape[1])])
    for col in np.flatnonzero(peak > MAX_RATE_DEG_S):
        row = int(np.argmax(np.abs(rates[:, col]) > MAX_RATE_DEG_S))
        value = float(rates[row, col])
        raise DataError(
            f"{name} {locate(row)}, column '{names[col]}': {value:g} deg/s is outside physical sense "
            f"(|rate| up to {MAX_RATE_DEG_S:g} deg/s expected; check the units and data type){_marker(value)}"
        )
    for col in np.flatnonzero((peak > 0) & (peak < MIN_PEAK_DEG_S)):
        raise DataError(
            f"{name}, column '{names[col]}': every rate is below {MIN_PEAK_DEG_S:g} deg/s in magnitude "
            f"(the largest is {peak[col]:g}), finer than any gyro resolves: check the units"
        )


def drop_last_row(source: Source, why: str) -> None:
    """Drop ``source``'s last row, an incomplete last line, with a warning saying ``why``."""
    source.warnings.append(
        f"{source.name} {source.locate(len(source.gyros) - 1)}: incomplete last line dropped ({why})"
    )
    for attribute in ("t", "host_t", "seq", "gyros"):
        value = getattr(source, attribute)
        if value is not None:
            setattr(source, attribute, value[:-1])


def check_time(source: Source, unterminated_last: bool = False) -> None:
    """t must increase strictly; a bad last row without a newline is dropped with a warning."""
    for key in ("t", "host_t"):
        column = getattr(source, key)
        if column is None:
            continue
        huge = np.flatnonzero(np.abs(column) > MAX_TIME)
        if len(huge):
            raise DataError(
                f"{source.name} {source.locate(huge[0])}, column '{key}': {column[huge[0]]:g} is not a "
                f"time (|{key}| up to {MAX_TIME:g} s expected)"
            )
    if source.t is None or len(source.t) < 2:
        return
    bad = np.flatnonzero(np.diff(source.t) <= 0)
    if len(bad) == 0:
        return
    row = int(bad[0]) + 1
    if unterminated_last and row == len(source.t) - 1:
        drop_last_row(source, "its t does not increase")
        return
    unit = source.time_unit or "s"  # the column's own unit: the values are still as written
    raise DataError(
        f"{source.name} {source.locate(row)}: t = {source.t[row]:g} {unit} is not after "
        f"t = {source.t[row - 1]:g} {unit} on {source.locate(row - 1)} (t must increase strictly; a clock "
        "that wraps, jumps back or repeats can be left out with --time-column none --rate HZ)"
    )


def _check_npz_sizes(stream: BinaryIO, name: str) -> None:
    """Refuse an archive that would expand beyond :data:`NPZ_MAX_EXPANSION` times its size (with
    :data:`NPZ_MIN_LIMIT` allowed to any), or whose arrays claim more bytes than their members hold,
    before anything is decompressed; the stream is left at its start."""
    start = stream.tell()
    size = stream.seek(0, io.SEEK_END) - start
    stream.seek(start)
    if not zipfile.is_zipfile(stream):
        stream.seek(start)
        return  # np.load says what it is
    stream.seek(start)
    with zipfile.ZipFile(stream) as archive:
        members = archive.infolist()
        total = sum(m.file_size for m in members)
        limit = max(NPZ_MIN_LIMIT, NPZ_MAX_EXPANSION * size)
        if total > limit:
            raise DataError(
                f"{name}: the archive would expand to {total:,} bytes, over {limit:,} "
                f"({NPZ_MAX_EXPANSION}x its size): refused as a decompression bomb"
            )
        for member in members:
            with archive.open(member) as entry:
                try:
                    version = np.lib.format.read_magic(entry)
                    header = {(1, 0): np.lib.format.read_array_header_1_0}.get(
                        version, np.lib.format.read_array_header_2_0
                    )
                    shape, _, dtype = header(entry)
                except (ValueError, TypeError):
                    continue  # not an array: np.load says so
            claimed = int(np.prod(shape, dtype=object)) * dtype.itemsize
            if claimed > member.file_size:
                raise DataError(
                    f"{name}: array '{member.filename}' claims {claimed:,} bytes, its member holds "
                    f"{member.file_size:,}: a corrupt archive"
                )
    stream.seek(start)


def _npz_text(array: np.ndarray) -> str:
    return str(array.item() if array.ndim == 0 else array.tolist())


def read_npz(data: bytes | BinaryIO, name: str) -> Source:
    """A :class:`Source` from an ``.npz`` (its bytes, or the open file: its arrays are then read from
    the file one by one, not through a copy of the whole file): arrays ``gyros`` (N x n or N),
    optional ``t``, ``host_t``, ``seq``, ``names``, ``units``, ``data_type``, ``rate_hz``, ``comments``."""
    stream = io.BytesIO(data) if isinstance(data, bytes) else data
    try:
        _check_npz_sizes(stream, name)
        archive = np.load(stream, allow_pickle=False)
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
    for key, array in arrays.items():
        if np.iscomplexobj(array):
            raise DataError(f"{name}: '{key}' holds complex numbers; a recording holds real values")
    gyros = arrays["gyros"]
    if gyros.ndim == 1:
        gyros = gyros[:, None]
    if gyros.ndim != 2 or gyros.shape[1] == 0 or not np.issubdtype(gyros.dtype, np.number):
        raise DataError(f"{name}: 'gyros' must be an N x n array of numbers, not {gyros.dtype} {gyros.shape}")
    gyros = gyros.astype(np.float64, copy=False)
    names = tuple(str(v) for v in arrays["names"].ravel()) if "names" in arrays else ()
    if not names:
        names = tuple(f"gyro{i + 1}" for i in range(gyros.shape[1]))
    if len(names) != gyros.shape[1]:
        raise DataError(f"{name}: 'names' has {len(names)} entries for {gyros.shape[1]} gyro columns")
    check_gyro_names(names, f"{name}: 'names'")
    source = Source(
        name=name,
        names=names,
        gyros=gyros,
        locate=lambda row: f"row {row + 1}",
        metadata={
            _KEYS[key]: (_npz_text(arrays[key]), f"array '{key}'")
            for key in ("units", "data_type", "rate_hz", "missing")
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
    if declares_missing(source):
        check_finite(source, gyros, names, missing_ok=True)
    else:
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
    if not path.exists():
        return None
    try:
        content = read_json(path, "sidecar")
    except DataError as exc:
        source.warnings.append(f"sidecar ignored: {exc}")
        return None
    if not isinstance(content, dict):
        source.warnings.append(f"{path}: sidecar ignored, not a JSON object")
        return None
    values: dict[str, object] = {}
    for key, value in content.items():
        if key in _KEYS and value is not None:
            values.setdefault(_KEYS[key], value)
    return Sidecar(str(path), values)
