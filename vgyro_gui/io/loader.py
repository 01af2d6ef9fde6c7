"""Reading gyro-array recordings (CSV/TSV/any delimiter, ``.npz``) into a validated :class:`Recording`.

Format (see GUIDE, "Recordings"): a header row, optional ``#`` comment lines, an optional time
column ``t`` (s since the first frame, strictly increasing; a gap shows as a jump), optional
``host_t`` and ``seq``, and every other column is a gyro. Units and data type come from the
arguments, else ``# units: rad/s`` / ``# data: angle`` / ``# rate_hz: 100`` comments, else the
JSON sidecar, else deg/s rate. A :class:`Recording` always holds rates in deg/s.

Sidecars: one name, ``FILE.csv.json`` (as the recorder and the writer make it). A ``FILE.json``
beside ``FILE.csv`` is read only when it holds the sidecar's marker key :data:`SIDECAR_MARKER`
(older vgyro sidecars under that name did not have it: rename them, or add the key); any other
``FILE.json``, valid JSON or not (``vgyro analyze FILE.csv --json > FILE.json``), is never read.

Auxiliary channels: columns whose names start with ``acc``, ``temp`` or ``mag`` (any case) are
accelerometer (m/s^2), temperature (degC) and magnetometer (uT) channels, kept as read in
``Recording.aux``, never counted as gyros; the file's units and data type apply to the gyros only.
DEVELOPERS.md ("io.loader") has the details.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from vgyro_gui.core.preprocess import (
    ANGLE_UNITS,
    RATE_UNITS,
    angle_to_rate,
    angle_unit,
    delta_angle_to_rate,
    normalize_data_type,
    normalize_units,
    to_deg_per_s,
)
from vgyro_gui.core.progress import ProgressCallback
from vgyro_gui.core.recording import Clock, Gap, Recording
from vgyro_gui.core.unit_sense import units_note
from vgyro_gui.errors import DataError
from vgyro_gui.io.bad_rows import BadRows
from vgyro_gui.io.clock import (
    IMPOSSIBLE_HZ,
    SLOW_CLOCK_HZ,
    TIME_UNITS,
    clock_notes,
    implied_time_unit,
    measure_clock,
)
from vgyro_gui.io.column_roles import AUX_PREFIXES, AUX_UNIT_FACTORS, aux_factor, aux_unit, split_name
from vgyro_gui.io.csv_stream import read_table
from vgyro_gui.io.files import open_bounded, read_json, recording_byte_limit
from vgyro_gui.io.gaps import find_gaps, gap_threshold, seq_positions
from vgyro_gui.io.readers import (
    Sidecar,
    Source,
    check_rate_hz,
    check_rates,
    drop_last_row,
    read_npz,
    read_sidecar,
    source_from_table,
)
from vgyro_gui.io.shape_limits import check_grid, check_gyro_columns

#: columns that are not gyros
#: a vgyro sidecar's own key (value: the sidecar format version); a FILE.json is read only with it
SIDECAR_MARKER = "vgyro_sidecar"
#: the sample rate assumed when nothing gives one
DEFAULT_RATE_HZ = 100.0
#: a declared rate further than this (relative) from the one t shows earns a warning
_RATE_MISMATCH = 0.01
#: what a too slow clock in s suggests
_TIME_UNIT_HINT = "; if it is in ms, us or ns, give --time-unit"

__all__ = [
    "AUX_PREFIXES",
    "DEFAULT_RATE_HZ",
    "SIDECAR_MARKER",
    "Recording",  # re-exported: GUIDE documents load_recording -> Recording here
    "aux_unit",
    "load_recording",
]


def load_recording(
    path: str | Path,
    *,
    units: str | None = None,
    data_type: str | None = None,
    rate_hz: float | None = None,
    min_samples: int = 2,
    time_unit: str | None = None,
    time_column: str | None = None,
    gyro_columns: Sequence[str] | None = None,
    progress: ProgressCallback | None = None,
    skip_bad_rows: bool = False,
) -> Recording:
    """Read and validate a recording.

    Parameters
    ----------
    path : str or Path
        A CSV/TSV (delimiter sniffed) or ``.npz`` file.
    units : str, optional
        ``deg/s``, ``rad/s`` or ``deg/h`` (``deg``/``rad`` for angle data); overrides the file.
    data_type : str, optional
        ``rate``, ``angle`` (integrated; differenced to N - 1 rates) or ``delta-angle``
        (per-sample increments; rate = delta * rate_hz); overrides the file.
    rate_hz : float, optional
        Sample rate in Hz; overrides the file. Otherwise a ``# rate_hz:`` comment, the sidecar,
        the mean rate over the gap-free stretches of t (:mod:`vgyro_gui.io.clock`), else 100 Hz
        with a warning.
    min_samples : int
        Fewest rate samples the caller's analysis can use.
    time_unit : {"s", "ms", "us", "ns"}, optional
        The unit of the time column (when not given: as its name declares, e.g. ``timestamp [ns]``,
        else seconds, else the unit seconds cannot be, :func:`~vgyro_gui.io.clock.implied_time_unit`).
    time_column, gyro_columns : optional
        Which column is the time (``"none"``: none) and which are the gyros, by name; by default
        they are found by their names (:mod:`vgyro_gui.io.column_roles`). CSV/TSV files only.
    progress : callable, optional
        Called with the fraction of a CSV file's bytes read; it cancels the load by raising
        :class:`~vgyro_gui.core.progress.Cancelled` or returning ``False`` (see
        :func:`vgyro_gui.io.csv_stream.read_table`). A CSV is read in blocks, its numbers held once
        (about their float64 size, ~2x at the peak); one too large for the memory available is
        refused up front.
    skip_bad_rows : bool
        Skip the rows that do not parse, hold a cell that is not a finite number or a time not
        after the rows before, with a warning naming how many and the first lines
        (:mod:`vgyro_gui.io.bad_rows`), instead of refusing the file. CSV/TSV files only.

    Raises
    ------
    DataError
        Naming the file, the line and the problem, for anything that makes the file unusable.
    """
    file = Path(path)
    name = str(path)
    if min_samples < 1:
        raise ValueError(f"min_samples must be at least 1, not {min_samples}")
    cut = False  # the last CSV row has no newline and is still in
    try:
        if file.suffix.lower() == ".npz":
            if time_column is not None or gyro_columns is not None:
                raise DataError(f"{name}: an .npz names its arrays; --time-column/--gyro-columns are for CSV")
            with open_bounded(file, recording_byte_limit(), "recording") as stream:
                source = read_npz(stream, name)
        else:
            bad = BadRows() if skip_bad_rows else None
            table = read_table(file, progress=progress, bad_rows=bad)
            source = source_from_table(
                table,
                name,
                list(table.warnings),
                time_column=time_column,
                gyro_columns=gyro_columns,
                bad_rows=bad,
            )
            if bad is not None and bad.count:
                source.warnings.append(bad.note(name))
            cut = table.unterminated_last and len(source.gyros) == len(table.lines)  # not yet dropped
            del table  # its memory is the source's gyros now (readers._own_memory)
    except MemoryError:
        raise DataError(f"{name}: not enough memory to load this recording") from None
    sidecar = _find_sidecar(file, source)
    if cut and sidecar is not None and len(source.gyros) > 1:
        drop_last_row(source, "vgyro ends every row it writes with a newline: this one was cut short")
    aux = split_aux(source)
    time_unit = time_unit or source.time_unit or _implied_time_unit(source)  # as given, declared, implied
    if time_unit is not None:
        source = _scaled_time(source, time_unit, name)
    if source.foreign_time:
        source = _from_first_stamp(source)
    return _build(file, name, source, sidecar, units, data_type, rate_hz, min_samples, aux)


def _scaled_time(source: Source, time_unit: str, name: str) -> Source:
    """``source`` with its ``t`` column converted from ``time_unit`` to seconds."""
    if time_unit not in TIME_UNITS:
        raise DataError(f"{name}: unknown time unit {time_unit!r}: use one of {', '.join(TIME_UNITS)}")
    if source.t is None:
        raise DataError(f"{name}: a time unit was given but the file has no t column")
    return replace(source, t=np.asarray(source.t, dtype=np.float64) * TIME_UNITS[time_unit])


def _implied_time_unit(source: Source) -> str | None:
    """The unit t must be in when seconds give no gyro's rate (:func:`~vgyro_gui.io.clock.implied_time_unit`),
    with a note; None (seconds) otherwise.

    The clock is measured only when the overall rate (gaps included, so never above the gap-free one)
    is no gyro's in seconds: a file in seconds is not walked twice (:func:`_sample_rate` measures it)."""
    t = source.t
    if t is None or len(t) < 2 or (len(t) - 1) / float(t[-1] - t[0]) >= IMPOSSIBLE_HZ:
        return None
    clock = measure_clock(t)
    implied = None if clock is None else implied_time_unit(clock)
    if clock is not None and implied is not None:
        rate = clock.rate_hz / TIME_UNITS[implied]
        source.warnings.append(
            f"{source.name}: t read in {implied}, the one unit that gives a gyro's rate ({rate:.6g} Hz; "
            f"in s, {clock.rate_hz:.3g} Hz): give --time-unit if it is another"
        )
    return implied


def _from_first_stamp(source: Source) -> Source:
    """``source`` with t counted from its first sample (as vgyro's ``t``), the first stamp in a comment."""
    t = source.t
    assert t is not None  # only sources with a time column
    first = float(t[0])
    return replace(source, t=t - first, comments=(*source.comments, f"first stamp: {first:.9f} s"))


def _sample_rate(
    name: str,
    t: NDArray | None,
    value: str | float | None,
    where: str,
    warnings: list[str],
    threshold: float | None = None,
) -> tuple[float, Clock | None]:
    """The sample rate [Hz] from a declared ``value`` or else the clock of ``t`` (``threshold``: the
    gap threshold of its steps, when known), and that clock.

    Appends to ``warnings``: a declared rate more than 1 % off the clock's, strong jitter, a clock
    so slow that t is probably not in seconds, or no rate at all (100 Hz assumed).
    """
    clock = measure_clock(t, threshold) if t is not None else None
    if clock is not None:
        warnings.extend(clock_notes(name, clock, declared=value is not None))
    if value is not None:
        rate = _rate(value, where)
        if clock is not None and abs(clock.rate_hz / rate - 1.0) > _RATE_MISMATCH:
            warnings.append(f"{name}: the rate is {rate:g} Hz from {where}, t shows {clock.rate_hz:.6g} Hz")
        return rate, clock
    if clock is not None:
        where = f"{name}: t (in s{'' if clock.rate_hz >= SLOW_CLOCK_HZ else _TIME_UNIT_HINT})"
        return check_rate_hz(clock.rate_hz, where), clock
    warnings.append(
        f"{name}: no sample rate given and no t column to measure it: assuming {DEFAULT_RATE_HZ:g} Hz"
    )
    return DEFAULT_RATE_HZ, None


def sidecar_path(path: str | os.PathLike[str]) -> Path:
    """The sidecar vgyro writes for a recording: ``FILE.csv.json`` next to ``FILE.csv``."""
    path = Path(path)
    return path.with_name(path.name + ".json")


def sidecar_candidates(path: Path) -> tuple[Path, ...]:
    """Where a recording's JSON sidecar may be: ``FILE.csv.json``, then ``FILE.json`` (with the marker)."""
    if path.suffix.lower() == ".json":
        return ()
    return (sidecar_path(path), path.with_suffix(".json"))


def _find_sidecar(file: Path, source: Source) -> Sidecar | None:
    """``FILE.csv.json`` if there is one, else ``FILE.json`` when it holds :data:`SIDECAR_MARKER`."""
    own, other = sidecar_candidates(file) or (None, None)
    if own is None:
        return None
    sidecar = read_sidecar(own, source)
    if sidecar is None and other is not None and _has_marker(other):
        sidecar = read_sidecar(other, source)
    return sidecar


def _has_marker(path: Path) -> bool:
    """Whether ``path`` is a JSON object with the sidecar marker; anything else is quietly not a sidecar."""
    try:  # bounded: a FIFO or a device beside the recording is not read (io.files)
        content = read_json(path, "sidecar")
    except DataError:
        return False
    return isinstance(content, dict) and SIDECAR_MARKER in content


def split_aux(source: Source) -> dict[str, NDArray[np.float64]]:
    """Take the auxiliary columns out of ``source``'s gyros; DataError if no gyro column is left."""
    is_aux = [aux_unit(n) is not None for n in source.names]
    if not any(is_aux):
        return {}
    aux = {}
    for i, name in enumerate(source.names):
        if not is_aux[i]:
            continue
        try:
            factor, unit = aux_factor(name)
        except ValueError as exc:
            raise DataError(f"{source.name}: {exc}") from None
        if unit is None:
            aux[name] = source.gyros[:, i]
            continue
        # in its channel's unit now: the unit leaves the name
        aux[split_name(name).stem] = source.gyros[:, i] * factor
        if factor != 1.0:
            source.warnings.append(
                f"{source.name}: column '{name}' converted from {unit} to {aux_unit(name)}"
            )
    _check_gravity(source, aux)
    keep = [i for i, flag in enumerate(is_aux) if not flag]
    if not keep:
        raise DataError(
            f"{source.name}: no gyro column (the columns {', '.join(aux)} are accelerometer, "
            "temperature or magnetometer channels)"
        )
    source.names = tuple(source.names[i] for i in keep)
    source.gyros = source.gyros[:, keep]
    return aux


def _check_gravity(source: Source, aux: dict[str, NDArray[np.float64]]) -> None:
    """A warning when an accelerometer triad (m/s^2) averages about 1 instead of 9.81: at rest it
    measures gravity, so it is in g (a 9.8x error in its noise terms) unless its name says so."""
    triad = [values for name, values in aux.items() if aux_unit(name) == "m/s^2"][:3]
    if len(triad) < 3 or not len(triad[0]):
        return
    magnitude = float(np.linalg.norm([np.nanmean(values) for values in triad]))
    if 0.5 < magnitude < 2.0:
        source.warnings.append(
            f"{source.name}: the accelerometer averages {magnitude:.3g} in m/s^2, where gravity alone is "
            f"{AUX_UNIT_FACTORS['acc']['g']}: are they in g? Say it in their names (e.g. 'acc_x [g]')"
        )


def _choose(
    key: str, argument: str | float | None, source: Source, sidecar: Sidecar | None
) -> tuple[str | float | None, str]:
    """The value of ``key`` from the argument, the file or the sidecar, with where it came from."""
    in_file = source.metadata.get(key)
    in_sidecar = None if sidecar is None else sidecar.values.get(key)
    if argument is not None:
        if in_file is not None and not _same(argument, in_file[0]):
            said = f"{in_file[0]} as {in_file[1]} says"
            source.warnings.append(f"{source.name}: {key} {argument} as given, not {said}")
        return argument, f"{source.name} ({key} given)"
    if in_file is not None:
        if in_sidecar is not None and not _same(in_sidecar, in_file[0]):
            source.warnings.append(
                f"{source.name}: {key} is {in_file[0]} in the file, {in_sidecar} in the sidecar"
            )
        return in_file[0], f"{source.name} {in_file[1]}"
    if sidecar is not None and in_sidecar is not None:
        return in_sidecar, sidecar.path  # type: ignore[return-value]  # a sidecar value is a str or number
    return None, ""


def _count(number: int, noun: str) -> str:
    return f"{number} {noun}{'' if number == 1 else 's'}"


def _same(first: object, second: object) -> bool:
    """Whether two declared values agree (numbers numerically, words case-insensitively)."""
    try:
        return float(first) == float(second)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return str(first).strip().lower() == str(second).strip().lower()


def _parsed(where: str, parse: Callable[[str], str], value: object) -> str:
    try:
        return parse(str(value))
    except DataError as exc:
        raise DataError(f"{where}: {exc}") from None


def _units_for(kind: str, units: str, where: str) -> str:
    """The unit to convert the columns with: rate units for rates, the angle part for angles."""
    if kind != "rate":
        return angle_unit(units)
    if units in ANGLE_UNITS:
        raise DataError(f"{where}: {units} is an angle unit; rate data is in {', '.join(RATE_UNITS)}")
    return units


def _rate(value: str | float, where: str) -> float:
    try:
        rate = float(value)
    except (TypeError, ValueError):
        rate = math.nan
    if not (math.isfinite(rate) and rate > 0):
        raise DataError(f"{where}: the sample rate must be a positive number of Hz, not {value!r}")
    return check_rate_hz(rate, where)


def _build(
    file: Path,
    name: str,
    source: Source,
    sidecar: Sidecar | None,
    units: str | None,
    data_type: str | None,
    rate_hz: float | None,
    min_samples: int,
    aux: dict[str, NDArray[np.float64]],
) -> Recording:
    value, units_where = _choose("units", units, source, sidecar)
    unit = _parsed(units_where, normalize_units, value or "deg/s")
    value, where = _choose("data_type", data_type, source, sidecar)
    kind = _parsed(where, normalize_data_type, value or "rate")
    scale_unit = _units_for(kind, unit, units_where or name)
    rows = len(source.gyros)
    check_gyro_columns(len(source.names), name)
    needed = min_samples + (1 if kind == "angle" else 0)
    if rows < needed:
        raise DataError(f"{name}: {_count(rows, 'data row')}, the analysis needs at least {needed}")
    t = source.t
    # the steps' gap threshold once, for the clock and the gaps (two quantiles of the steps: 0.05 s at 8 h)
    threshold = None if t is None or len(t) < 2 else gap_threshold(np.diff(t))
    value, where = _choose("rate_hz", rate_hz, source, sidecar)
    rate, clock = _sample_rate(name, t, value, where, source.warnings, threshold)
    regular = t is None and source.seq is None  # the rows are the grid: no gap to look for
    if t is None:  # the positions as float64 divided in place: one array of the record's length
        t = np.arange(rows, dtype=np.float64) if source.seq is None else seq_positions(source.seq) * 1.0
        t /= rate
    gaps = () if regular else find_gaps(t, source.seq, 1.0 / rate, threshold)
    check_grid(rows, gaps, rate, name, source.locate)  # a clock or counter jump: refused before any grid
    values = _in_deg_per_s(source.gyros, scale_unit)
    host_t, seq = source.host_t, source.seq
    if kind == "delta-angle":
        values = delta_angle_to_rate(values, rate)
    elif kind == "angle":
        values, keep = _angle_rates(values, rate, gaps)
        t = t[keep]
        host_t = None if host_t is None else host_t[keep]
        seq = None if seq is None else seq[keep]
        aux = {k: v[keep] for k, v in aux.items()}  # the channel at the end of each interval
        gaps = find_gaps(t, seq, 1.0 / rate)  # in rate rows: each gap also lost the interval across it
    if len(values) < min_samples:
        raise DataError(
            f"{name}: {_count(len(values), 'rate sample')}, the analysis needs at least {min_samples}"
        )
    locate = source.locate if kind != "angle" else lambda row: source.locate(int(keep[row]))
    check_rates(name, values, source.names, locate)
    if not units_where and kind == "rate":  # nothing declared the units: do the levels look like deg/s?
        note = units_note(values, rate, source.names, name)
        if note:
            source.warnings.append(note)
    return Recording(
        path=file,
        t=t,
        gyros=values,
        names=source.names,
        rate_hz=rate,
        host_t=host_t,
        seq=seq,
        gaps=gaps,
        units=unit,
        data_type=kind,
        comments=source.comments,
        warnings=tuple(source.warnings),
        clock=clock,
        aux=aux,
    )


def _in_deg_per_s(values: NDArray[np.float64], units: str) -> NDArray[np.float64]:
    """``values`` (the loader's own array) converted to deg/s or deg in place: no second copy."""
    scale = float(to_deg_per_s(np.ones(1), units)[0])
    if scale != 1.0:
        values *= scale  # the same products as to_deg_per_s's values * scale
    return values


def _angle_rates(
    angle: NDArray[np.float64], rate_hz: float, gaps: tuple[Gap, ...]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Rates from integrated angles, differenced within gap-free stretches only.

    Returns the rates and ``keep``: rate ``k`` is the mean over the interval that ends at angle row
    ``keep[k]``. An interval across a gap is dropped (it would average the rate over the gap).
    """
    bounds = [0, *(gap.index for gap in gaps), len(angle)]
    stretches = list(zip(bounds[:-1], bounds[1:]))
    rates = np.concatenate([angle_to_rate(angle[start:stop], rate_hz) for start, stop in stretches])
    keep = np.concatenate([np.arange(start + 1, stop) for start, stop in stretches])
    return rates, keep
