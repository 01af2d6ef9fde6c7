"""Preprocessing of gyro records before the Allan analysis (the paper, Section 2).

Unit conversion to deg/s, integrated angle or per-sample delta-angle to rate, polynomial detrending,
mean removal and sample ranges. Pure numpy: no file or device I/O.

Detrending and the noise terms
------------------------------
The paper removes a third-order polynomial before its Allan analysis. A fitted polynomial also removes
the long-tau power that carries rate random walk (K) and rate ramp (R): measured on 2 h of simulated
data at the paper's Table 1 levels, a cubic detrend turned K = 52 deg/h^1.5 into 12. The noise-term
analysis therefore does not detrend unless asked; callers that offer a detrend order must say what it
does to K and R. Order 0 (mean removal) leaves every Allan term unchanged.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

core.preprocess

```python
RATE_UNITS = ("deg/s", "rad/s", "deg/h"); ANGLE_UNITS = ("deg", "rad"); DATA_TYPES = ("rate", "angle",
    "delta-angle")
normalize_units(units) -> str          # canonical spelling (aliases dps, deg/sec, deg/hr, °/s...);
    DataError if unknown
normalize_data_type(name) -> str       # "rate" | "angle" | "delta-angle" (delta_angle accepted)
angle_unit(units) -> "deg" | "rad"     # the angle part: deg/s, deg/h -> deg; rad/s -> rad
to_deg_per_s(values, units)            # rates -> deg/s; angles (deg, rad) -> deg; new float64 array
angle_to_rate(angle, rate_hz)          # integrated angle -> rate (N-1 samples), along axis 0
delta_angle_to_rate(delta, rate_hz)    # per-sample angle increments -> rate (N samples)
detrend(data, order)                   # least-squares polynomial along axis 0, order 0..5 (0 = mean
    removal)
remove_mean(data)                      # data - mean along axis 0
sample_range(data, start=None, stop=None)   # data[start:stop] with bounds checked (DataError)
```
Bad parameters raise `DataError`. `detrend` fits Legendre polynomials on the sample index scaled to
[-1, 1], accumulated in blocks of 65,536 rows (well conditioned, bounded memory); samples are taken as
evenly spaced. It cuts K and R (module docstring: a cubic turned K = 52 into 12 deg/h^1.5 on 2 h).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vgyro_gui.core.display_units import RATE_SCALE
from vgyro_gui.errors import DataError

#: rate units a recording may be in; the program works in deg/s.
RATE_UNITS = ("deg/s", "rad/s", "deg/h")
#: angle units, for integrated-angle and delta-angle data.
ANGLE_UNITS = ("deg", "rad")
#: what a column holds: a rate, an integrated angle, or per-sample angle increments.
DATA_TYPES = ("rate", "angle", "delta-angle")
#: highest polynomial order :func:`detrend` accepts.
MAX_DETREND_ORDER = 5

_DEG_PER_RAD = 180.0 / math.pi
#: factor from each unit to deg/s (rates) or deg (angles)
_SCALE = {
    "deg/s": 1.0,
    "rad/s": _DEG_PER_RAD,
    "deg/h": 1.0 / RATE_SCALE["deg/h"],
    "deg": 1.0,
    "rad": _DEG_PER_RAD,
}
_UNIT_ALIASES = {
    "dps": "deg/s",
    "deg/sec": "deg/s",
    "°/s": "deg/s",
    "rad/sec": "rad/s",
    "rps": "rad/s",
    "deg/hr": "deg/h",
    "°/h": "deg/h",
    "degrees": "deg",
    "°": "deg",
    "radians": "rad",
}
_DATA_TYPE_ALIASES = {"delta_angle": "delta-angle", "delta angle": "delta-angle", "deltaangle": "delta-angle"}
#: rows per block when fitting a polynomial, to bound memory on long records; small enough that the
#: block products (basis^T basis, basis^T data) stay single-threaded in OpenBLAS: with 2^16 rows they
#: went multi-threaded and stalled on a loaded 2-core machine (8 h x 3 at 100 Hz, order 3: 0.64 s of
#: CPU and 1.7 s wall against 0.18 s and 0.38 s; the residuals agree to 2e-15 of the largest)
_BLOCK_ROWS = 1 << 14


def normalize_units(units: str) -> str:
    """The canonical spelling of ``units`` (one of :data:`RATE_UNITS` or :data:`ANGLE_UNITS`).

    Accepts common aliases (``dps``, ``deg/sec``, ``deg/hr``, ``°/s``...), case-insensitively.

    Raises
    ------
    DataError
        For a unit this program does not know.
    """
    key = str(units).strip().lower().replace(" ", "")
    key = _UNIT_ALIASES.get(key, key)
    if key not in _SCALE:
        known = ", ".join(RATE_UNITS + ANGLE_UNITS)
        raise DataError(f"unknown units '{units}' (use one of {known})")
    return key


def normalize_data_type(data_type: str) -> str:
    """The canonical spelling of ``data_type``: ``rate``, ``angle`` or ``delta-angle``.

    Raises
    ------
    DataError
        For anything else.
    """
    key = str(data_type).strip().lower()
    key = _DATA_TYPE_ALIASES.get(key, key)
    if key not in DATA_TYPES:
        raise DataError(f"unknown data type '{data_type}' (use rate, angle or delta-angle)")
    return key


def angle_unit(units: str) -> str:
    """The angle part of ``units``: ``deg`` for deg/s, deg/h and deg; ``rad`` for rad/s and rad.

    Integrated-angle and delta-angle data are in angle units; a rate unit given for them names
    the angle unit only (deg/s and deg/h both mean degrees).
    """
    return normalize_units(units).split("/")[0]


def to_deg_per_s(values: ArrayLike, units: str) -> NDArray[np.float64]:
    """Convert rates to deg/s, or angles to deg.

    Parameters
    ----------
    values : array_like
        Rates in ``units`` (deg/s, rad/s, deg/h) or angles (deg, rad).
    units : str
        The unit of ``values`` (aliases as in :func:`normalize_units`).

    Returns
    -------
    ndarray of float64
        A new array in deg/s (rates) or deg (angles), same shape.
    """
    scale = _SCALE[normalize_units(units)]
    return np.asarray(values, dtype=np.float64) * scale


def _check_rate(rate_hz: float) -> float:
    rate = float(rate_hz)
    if not (math.isfinite(rate) and rate > 0):
        raise DataError(f"sample rate must be a positive number of Hz, not {rate_hz!r}")
    return rate


def angle_to_rate(angle: ArrayLike, rate_hz: float) -> NDArray[np.float64]:
    """Rate from an integrated angle by first differences along axis 0.

    Parameters
    ----------
    angle : array_like, shape (N,) or (N, n)
        Integrated angle, e.g. in deg.
    rate_hz : float
        Sample rate in Hz.

    Returns
    -------
    ndarray, shape (N - 1,) or (N - 1, n)
        ``(angle[i + 1] - angle[i]) * rate_hz``, e.g. in deg/s.
    """
    rate = _check_rate(rate_hz)
    return np.diff(np.asarray(angle, dtype=np.float64), axis=0) * rate


def delta_angle_to_rate(delta: ArrayLike, rate_hz: float) -> NDArray[np.float64]:
    """Rate from per-sample angle increments: ``delta * rate_hz`` (same number of samples).

    Parameters
    ----------
    delta : array_like, shape (N,) or (N, n)
        Angle increment of each sample, e.g. in deg.
    rate_hz : float
        Sample rate in Hz.

    Returns
    -------
    ndarray of float64, same shape
        Mean rate over each sample interval, e.g. in deg/s.
    """
    return np.asarray(delta, dtype=np.float64) * _check_rate(rate_hz)


def remove_mean(data: ArrayLike) -> NDArray[np.float64]:
    """``data`` minus its mean along axis 0 (a new float64 array, same shape and units)."""
    values = np.asarray(data, dtype=np.float64)
    if values.shape[0] == 0:
        raise DataError("cannot remove the mean of an empty record")
    return values - values.mean(axis=0)


def _legendre_basis(start: int, stop: int, n: int, order: int) -> NDArray[np.float64]:
    """Legendre polynomials 0..order at samples start..stop of n, the index mapped onto [-1, 1].

    Nearly orthogonal on that grid, so the normal equations stay well conditioned (condition number
    about 2 * order + 1) whatever the record length.
    """
    x = np.arange(start, stop) * (2.0 / (n - 1)) - 1.0
    return np.asarray(np.polynomial.legendre.legvander(x, order), dtype=np.float64)


def _checked_order(order: int) -> int:
    """``order`` as an int if it is a detrend order (0 to :data:`MAX_DETREND_ORDER`), else a DataError."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
        raise DataError(f"detrend order must be an integer from 0 to {MAX_DETREND_ORDER}, not {order!r}")
    if not 0 <= int(order) <= MAX_DETREND_ORDER:
        raise DataError(f"detrend order must be from 0 to {MAX_DETREND_ORDER}, not {order}")
    return int(order)


def detrend(data: ArrayLike, order: int, overwrite: bool = False) -> NDArray[np.float64]:
    """Remove a least-squares polynomial of ``order`` along axis 0, column by column.

    The fit uses Legendre polynomials on the sample index scaled to [-1, 1], accumulated block by
    block: well conditioned for every order up to 5 and for any record length, with memory bounded
    by the block size. Samples are taken as evenly spaced. See the module note: detrending lowers
    the rate random walk (K) and rate ramp (R) found afterwards.

    Parameters
    ----------
    data : array_like, shape (N,) or (N, n)
        Evenly spaced samples (any units; the result keeps them).
    order : int
        Polynomial order, 0 to 5; 0 removes the mean.
    overwrite : bool
        Write the residual over ``data`` (a float64 array) and return it: no second array.

    Returns
    -------
    ndarray of float64, same shape
        The residual after the fit.

    Raises
    ------
    DataError
        If ``order`` is outside 0..5 or there are not more samples than the order.
    """
    order = _checked_order(order)
    values = np.asarray(data, dtype=np.float64)
    n = values.shape[0]
    if n <= order:
        raise DataError(f"a detrend of order {order} needs at least {order + 1} samples, got {n}")
    if order == 0:
        if overwrite:
            values -= values.mean(axis=0)
            return values
        return remove_mean(values)
    return _residual(values, order, overwrite=overwrite)


def detrend_present(data: ArrayLike, order: int, overwrite: bool = False) -> NDArray[np.float64]:
    """:func:`detrend` of each column over its finite samples, at their own sample indices (so a gap
    shifts nothing: the polynomial is that of the whole span); NaN stay NaN. With ``overwrite`` (a
    writeable float64 array) the residual is written over ``data`` and returned: the same numbers
    without a second array of the record's size (``vgyro fuse`` of an overnight record).

    Raises
    ------
    DataError
        As :func:`detrend`, or when a column has no more finite samples than the order.
    """
    values = np.asarray(data, dtype=np.float64)
    present = np.isfinite(values)
    if present.all():
        return detrend(values, order, overwrite)
    order = _checked_order(order)
    least = int(present.reshape(values.shape[0], -1).sum(axis=0).min())
    if least <= order:
        raise DataError(f"a detrend of order {order} needs at least {order + 1} samples, got {least}")
    return _residual(values, order, present, overwrite)


def detrended_blocks(data: ArrayLike, order: int | None) -> Iterator[NDArray[np.float64]]:
    """:func:`detrend`'s residual of evenly spaced ``data`` (N, n), a block of rows at a time (``None``:
    the mean removed, as :func:`remove_mean`): the same numbers without an array of the record's size,
    for statistics summed over the rows (:func:`vgyro_gui.core.correlation.correlation_matrix`)."""
    values = np.asarray(data, dtype=np.float64)
    if order is None or _checked_order(order) == 0:
        mean = values.mean(axis=0)
        for start in range(0, values.shape[0], _BLOCK_ROWS):
            yield values[start : start + _BLOCK_ROWS] - mean
        return
    rows = values.shape[0]
    if rows <= order:
        raise DataError(f"a detrend of order {order} needs at least {order + 1} samples, got {rows}")
    for _, block in _residual_blocks(values.reshape(values.shape[0], -1), int(order), None):
        yield block


def _residual(
    values: NDArray[np.float64], order: int, present: np.ndarray | None = None, overwrite: bool = False
) -> NDArray[np.float64]:
    """``values`` (N, ...) minus each column's least-squares Legendre polynomial of ``order``, fitted
    block by block (over the ``present`` samples only when given); with ``overwrite`` written over
    ``values`` (each block after the fit over all of them, so no block is read once overwritten)."""
    n = values.shape[0]
    columns = values.reshape(n, -1)
    residual = columns if overwrite and np.shares_memory(columns, values) else np.empty_like(columns)
    for start, block in _residual_blocks(columns, order, None if present is None else present.reshape(n, -1)):
        residual[start : start + len(block)] = block
    return residual.reshape(values.shape)


def _residual_blocks(
    columns: NDArray[np.float64], order: int, mask: np.ndarray | None
) -> Iterator[tuple[int, NDArray[np.float64]]]:
    """``(start, rows)``: ``columns`` (N, n) minus each column's least-squares Legendre polynomial of
    ``order`` (fitted over the ``mask`` samples only when given), a block of rows at a time."""
    n = columns.shape[0]
    size = order + 1
    gram = np.zeros((size, size) if mask is None else (columns.shape[1], size, size))
    moment = np.zeros((size, columns.shape[1]))
    for start in range(0, n, _BLOCK_ROWS):
        stop = min(n, start + _BLOCK_ROWS)
        basis = _legendre_basis(start, stop, n, order)
        if mask is None:
            gram += basis.T @ basis
            moment += basis.T @ columns[start:stop]
        else:
            here = mask[start:stop]
            for j in range(columns.shape[1]):
                gram[j] += basis[here[:, j]].T @ basis[here[:, j]]
            moment += basis.T @ np.where(here, columns[start:stop], 0.0)
    if mask is None:
        coefficients = np.linalg.solve(gram, moment)
    else:
        coefficients = np.linalg.solve(gram, moment.T[:, :, None])[:, :, 0].T
    for start in range(0, n, _BLOCK_ROWS):
        stop = min(n, start + _BLOCK_ROWS)
        basis = _legendre_basis(start, stop, n, order)
        yield start, columns[start:stop] - basis @ coefficients


def sample_range(data: ArrayLike, start: int | None = None, stop: int | None = None) -> NDArray[np.float64]:
    """Samples ``start`` to ``stop`` (exclusive) along axis 0, as a view where possible.

    Parameters
    ----------
    data : array_like, shape (N, ...)
    start, stop : int or None
        Sample indices, 0 <= start < stop <= N; None means the beginning or the end.

    Raises
    ------
    DataError
        For an empty or out-of-bounds range.
    """
    values = np.asarray(data, dtype=np.float64)
    n = values.shape[0]
    first = 0 if start is None else int(start)
    last = n if stop is None else int(stop)
    if not 0 <= first < last <= n:
        raise DataError(f"sample range {first}..{last} is empty or outside the record's 0..{n} samples")
    return values[first:last]
