"""How large a recording may be: its regular sample grid and its gyro columns, checked by the
loaders before any analysis allocates or loops.

**Grid.** A gap of ``k`` missing samples becomes ``k`` NaN rows on the grid every analysis uses
(:meth:`vgyro_gui.core.recording.Recording.on_grid`). A clock that jumps (a device that synced its
time to the Unix epoch mid-run: 1.7e9 s) or a sequence counter that jumps by 2^40 would ask for
terabytes. The grid may have at most :data:`GRID_FACTOR` times the samples present plus
:data:`GRID_EXTRA` slots:

- the factor: a recording that holds less than a tenth of its span is mostly gap, and an Allan
  deviation over it keeps only the terms of its short pieces; a long pause between two sessions
  (2 h, a 12 h night, 2 h) is 3x and passes;
- the constant: a short file may still have one long pause, up to 1,000,000 samples (2.8 h at
  100 Hz, 8 MB a gyro).

Past that the file is refused with a :class:`~vgyro_gui.errors.DataError` naming the line of the
largest jump, in the loader and whenever a recording's grid is built (memory for the refusal stays
that of the file's columns).

**Gyro columns.** Each gyro is analysed on its own (Allan deviation, noise fit, spike and stuck
checks: 0.1-0.4 s each on a short file, measured) and the fusion's Kalman filter carries an n x n
covariance: a file of 20,000 columns would run for hours. At most :data:`MAX_GYROS` gyro columns
are read (a 64-IMU array's 192 axes fit); :func:`check_gyro_columns` refuses more in one line.
A text file's header is refused before its rows are parsed when it has more than
:data:`MAX_COLUMNS` columns (:func:`check_columns`): four per gyro (a 9-axis IMU brings 3.3 channels
per gyro axis: acc, mag and temp) and ``t``, ``host_t``, ``seq``; 20,000 columns are refused at once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from vgyro_gui.errors import DataError
from vgyro_gui.io.gaps import Gap

#: the most gyro columns a recording may have (see the module docstring)
MAX_GYROS = 256
#: the most columns of a text recording (see the module docstring)
MAX_COLUMNS = 4 * MAX_GYROS + 3
#: the grid may have this many times the samples present ...
GRID_FACTOR = 10
#: ... plus this many slots
GRID_EXTRA = 1_000_000


def grid_limit(samples: int) -> int:
    """The most slots the regular grid of a recording of ``samples`` samples may have."""
    return GRID_FACTOR * int(samples) + GRID_EXTRA


def check_grid(
    samples: int,
    gaps: Sequence[Gap],
    rate_hz: float,
    name: str,
    locate: Callable[[int], str] | None = None,
) -> None:
    """Refuse a recording whose gaps would make its regular grid larger than :func:`grid_limit`.

    Parameters
    ----------
    samples : int
        Rows present.
    gaps : sequence of Gap
        Its gaps (``missing`` samples before row ``index``).
    rate_hz : float
        Nominal sample rate, Hz (for the message).
    name : str
        The file, for the message.
    locate : callable, optional
        ``locate(row)`` names the file line of a row ("line 812"); else the row is named.

    Raises
    ------
    DataError
        One line: the file, the line of the largest jump, its size and the limit.
    """
    missing = sum(gap.missing for gap in gaps)
    size = int(samples) + missing
    if size <= grid_limit(samples):
        return
    worst = max(gaps, key=lambda gap: gap.missing)
    where = locate(worst.index) if locate is not None else f"row {worst.index + 1}"
    raise DataError(
        f"{name} {where}: the time jumps from {worst.t_before:.9g} s to {worst.t_after:.9g} s "
        f"({worst.missing} samples missing at {rate_hz:g} Hz); the regular grid would have {size} slots, "
        f"more than {GRID_FACTOR} x the {samples} samples + {GRID_EXTRA}: a clock or counter jump? "
        "cut the file there or fix its time column"
    )


def check_gyro_columns(count: int, name: str) -> None:
    """Refuse a recording of more than :data:`MAX_GYROS` gyro columns (one line naming ``name``)."""
    if count > MAX_GYROS:
        raise DataError(
            f"{name}: {count} gyro columns, more than the {MAX_GYROS} vgyro analyses in one run; "
            "split the file, or name the other columns acc*, temp* or mag* if they are not gyros"
        )


def check_columns(count: int, name: str, line: int) -> None:
    """Refuse a header of more than :data:`MAX_COLUMNS` columns (one line naming the file and line)."""
    if count > MAX_COLUMNS:
        raise DataError(
            f"{name} line {line}: {count} columns, more than the {MAX_COLUMNS} a recording of at most "
            f"{MAX_GYROS} gyros may have; split the file"
        )
