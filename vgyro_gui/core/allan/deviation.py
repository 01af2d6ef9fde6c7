"""Overlapping Allan deviation with Stable32's tau grids, noise identification and confidence bounds.

The deviation is computed from the cumulative sum of the rate (the angle, in units of rate x samples):
for averaging factor ``m`` and phase ``x`` of N points,

    AVAR(m tau0) = sum_k (x[k+2m] - 2 x[k+m] + x[k])**2 / (2 m**2 (N - 2m))

with ``N - 2m`` terms (Stable32's ``#`` column). The mean rate is removed before the sum (it leaves the
second differences unchanged) so that long series keep float64 precision, and the sum of squares runs
over cache-sized chunks, O(N) per tau.

Missing samples: rate data may hold NaN for samples missing from the regular grid (a recording's
gaps, see ``core.recording.Recording.on_grid``). Then each term averages its two windows over the
samples present and terms with a window less than 90 % full are skipped
(:mod:`vgyro_gui.core.allan.gapped` documents the rule and its bias); ``n`` counts the terms used,
the EDF is Greenhall's for a gap-free record with that many terms (``n + 2m`` phase points), and a
tau with no usable term is left out. Data without NaN take the ordinary path, unchanged.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.allan.confidence import chi2_bounds, greenhall_edf
from vgyro_gui.core.allan.gapped import GappedPhase
from vgyro_gui.core.allan.noise_id import identify_noise
from vgyro_gui.core.progress import ProgressCallback, report
from vgyro_gui.errors import DataError

DATA_TYPES = ("rate", "angle")
GRIDS = ("octave", "decade", "all", "log")
LOG_POINTS_PER_DECADE = 10
MIN_RATE_SAMPLES = 4
"""Fewest rate samples (angle samples - 1) analysed: the largest grid tau is a quarter of the record."""

_CHUNK = 1 << 15  # elements per chunk of the sum of squares: two work buffers stay in L2 cache


@dataclass(frozen=True)
class AllanResult:
    """Overlapping Allan deviation at a set of averaging times, with Stable32's columns.

    Attributes
    ----------
    tau : ndarray
        Averaging times in s (``m / rate``).
    m : ndarray
        Averaging factors (ints).
    adev : ndarray
        Overlapping Allan deviation, in the rate's units (deg/s for a gyro in deg/s).
    n : ndarray
        Number of terms in the sum (Stable32's ``#``).
    alpha : ndarray or None
        Noise type per tau (2 white PM, 1 flicker PM, 0 white FM, -1 flicker FM, -2 random-walk FM).
    lo, hi : ndarray or None
        68.3 % confidence bounds of ``adev``, same units.
    edf : ndarray or None
        Equivalent degrees of freedom behind the bounds.
    kind : str
        Which deviation ``adev`` holds: "adev" here; "mdev", "hdev" or "totdev" from
        :func:`vgyro_gui.core.allan.deviations.deviation`.
    note : str
        What the user should know about how it was computed ("" if nothing), e.g. that a total
        deviation of data with gaps used only their longest gap-free stretch.
    """

    tau: np.ndarray
    m: np.ndarray
    adev: np.ndarray
    n: np.ndarray
    alpha: np.ndarray | None = None
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    edf: np.ndarray | None = None
    kind: str = "adev"
    note: str = ""


def _grid_points(name: str, largest: int) -> np.ndarray:
    """Averaging factors of a named grid, from 1 up to ``largest``."""
    if name == "all":
        return np.arange(1, largest + 1)
    if name == "octave":
        return 2 ** np.arange(largest.bit_length())
    if name == "decade":
        decades = 10 ** np.arange(len(str(largest)))  # 1, 10, ... up to largest's number of digits
        points = np.outer(decades, [1, 2, 4]).ravel()
        return points[points <= largest]
    match = re.fullmatch(r"log(?::(\d+))?", name)
    if match is None:
        raise DataError(f"unknown tau grid {name!r}: use one of {', '.join(GRIDS)}, 'log:N' or taus in s")
    per_decade = int(match.group(1) or LOG_POINTS_PER_DECADE)
    if per_decade < 1:
        raise DataError(f"tau grid {name!r}: points per decade must be at least 1")
    if per_decade > largest * math.log(10):  # steps of 10^(1/N) below 1 up to largest: every m
        return np.arange(1, largest + 1)  # (log:100000000 built 10^8 points for 205 s first)
    exponents = np.arange(int(per_decade * math.log10(largest)) + 2) / per_decade
    points = np.unique(np.round(10.0**exponents).astype(np.int64))
    return points[points <= largest]


def tau_grid(
    n_samples: int, rate: float, taus: str | np.ndarray = "octave", largest: int | None = None
) -> np.ndarray:
    """Averaging factors ``m`` for a record of ``n_samples`` rate samples at ``rate`` Hz.

    Parameters
    ----------
    n_samples : int
        Number of rate samples (angle samples - 1).
    rate : float
        Sample rate in Hz.
    taus : str or array_like
        "octave" (1, 2, 4, ...), "decade" (1, 2, 4, 10, 20, 40, ...), "all" (every m), "log" (about
        10 points per decade; "log:N" for N per decade), all up to ``n_samples // 4`` as in Stable32;
        or averaging times in s, rounded to the nearest m, which may go up to ``n_samples // 2``
        (the largest m with one term in the sum).
    largest : int, optional
        The largest m of a named grid instead of ``n_samples // 4`` (the total deviation's grids
        reach ``n_samples // 2``, as in Stable32).

    Returns
    -------
    ndarray
        Sorted, unique averaging factors (int64).
    """
    if n_samples < MIN_RATE_SAMPLES:
        raise DataError(
            f"the Allan deviation needs at least {MIN_RATE_SAMPLES} rate samples, got {n_samples}"
        )
    if isinstance(taus, str):
        top = int(n_samples) // 4 if largest is None else int(largest)
        return _grid_points(taus, top).astype(np.int64)
    seconds = np.asarray(taus, dtype=float).ravel()
    if seconds.size == 0 or not np.all(np.isfinite(seconds)):
        raise DataError("the averaging times must be a non-empty list of finite numbers of seconds")
    m = np.unique(np.round(seconds * rate).astype(np.int64))
    if m[0] < 1:
        raise DataError(f"averaging time {seconds.min():g} s is shorter than one sample (1/{rate:g} s)")
    if m[-1] > n_samples // 2:
        raise DataError(
            f"averaging time {seconds.max():g} s is longer than half the record "
            f"({n_samples // 2 / rate:g} s at most for {n_samples} samples)"
        )
    return m


def _phase(data: np.ndarray, rate: float, data_type: str) -> np.ndarray | GappedPhase:
    """Validated cumulative phase in units of rate x samples, without its linear trend.

    Rate data with NaN (missing samples) give a :class:`GappedPhase` instead.
    """
    if data_type not in DATA_TYPES:
        raise DataError(f"unknown data type {data_type!r}: use 'rate' or 'angle'")
    if not (isinstance(rate, int | float | np.number) and math.isfinite(rate) and rate > 0):
        raise DataError(f"the sample rate must be a positive number of Hz, got {rate!r}")
    values = np.asarray(data, dtype=np.float64)
    if values.ndim != 1:
        raise DataError(
            f"the Allan deviation takes one gyro (1-D data), got an array of shape {values.shape}"
        )
    n_rate = values.size - (data_type == "angle")
    if n_rate < MIN_RATE_SAMPLES:
        raise DataError(
            f"the Allan deviation needs at least {MIN_RATE_SAMPLES + (data_type == 'angle')} "
            f"{data_type} samples, got {values.size}"
        )
    # One pass finds data without NaN or infinity (their sum is finite) and gives the mean: the
    # checks for gaps and bad samples cost nothing more on clean data.
    with np.errstate(over="ignore"):  # an overflow is checked for below
        total = float(np.add.reduce(values))
    if not math.isfinite(total):
        gapped = _unclean(values, data_type)
        if gapped is not None:
            return gapped
    phase = np.empty(n_rate + 1)
    phase[0] = 0.0
    if data_type == "rate":  # in place: no second record-length array
        mean = total / values.size if math.isfinite(total) else float(values.mean())
        np.subtract(values, mean, out=phase[1:])
        np.cumsum(phase[1:], out=phase[1:])
    else:  # x * rate, minus the line through its ends
        slope = (values[-1] - values[0]) / n_rate
        np.multiply(values - values[0] - slope * np.arange(n_rate + 1), rate, out=phase)
    return phase


def _unclean(values: np.ndarray, data_type: str) -> GappedPhase | None:
    """The checks of data whose sum is not finite: a :class:`DataError` for infinite samples (and NaN
    in angle data), the :class:`GappedPhase` of rate data with NaN, ``None`` for finite samples whose
    sum overflowed."""
    bad = np.flatnonzero(~np.isfinite(values) if data_type == "angle" else np.isinf(values))
    if bad.size:
        raise DataError(f"sample {bad[0]} is {values[bad[0]]} ({bad.size} samples are not finite numbers)")
    missing = np.isnan(values) if data_type == "rate" else None
    if missing is None or not missing.any():
        return None
    gapped = GappedPhase(values, missing)
    if gapped.present < MIN_RATE_SAMPLES:
        raise DataError(
            f"the Allan deviation needs at least {MIN_RATE_SAMPLES} rate samples, "
            f"got {gapped.present} (and {values.size - gapped.present} missing)"
        )
    return gapped


def _sum_of_squares(phase: np.ndarray, m: int, first: np.ndarray, second: np.ndarray) -> float:
    """``sum((x[k+2m] - 2 x[k+m] + x[k])**2)`` over all k, chunk by chunk in the given buffers."""
    terms = phase.size - 2 * m
    total = 0.0
    for start in range(0, terms, _CHUNK):
        stop = min(start + _CHUNK, terms)
        a, b = first[: stop - start], second[: stop - start]
        np.subtract(phase[start + 2 * m : stop + 2 * m], phase[start + m : stop + m], out=a)
        np.subtract(phase[start + m : stop + m], phase[start:stop], out=b)
        np.subtract(a, b, out=a)
        np.multiply(a, a, out=a)  # not np.dot: threaded BLAS stalls on a busy machine for such sizes
        total += float(np.add.reduce(a))
    return total


def allan_deviation(
    data: np.ndarray,
    rate: float,
    taus: str | np.ndarray = "octave",
    data_type: str = "rate",
    confidence: bool = True,
    progress: ProgressCallback | None = None,
) -> AllanResult:
    """Overlapping Allan deviation of one gyro, with Stable32's noise types and 68.3 % bounds.

    Parameters
    ----------
    data : array_like
        1-D rate samples (e.g. deg/s) for ``data_type="rate"``, or integrated angle samples (e.g. deg)
        for ``data_type="angle"``; the deviation is of the rate in both cases (deg/s).
    rate : float
        Sample rate in Hz.
    taus : str or array_like
        Tau grid name or averaging times in s, see :func:`tau_grid`.
    data_type : {"rate", "angle"}
        What ``data`` holds.
    confidence : bool
        Identify the noise type and compute the EDF and bounds at each tau (about as long again as the
        deviation itself on long records); with False only ``tau, m, adev, n`` are filled.
    progress : callable, optional
        Called with the fraction done after each tau; raise ``Cancelled`` from it to stop.

    Returns
    -------
    AllanResult

    Raises
    ------
    DataError
        Data not 1-D, not finite, too short, or a bad ``rate``, ``taus`` or ``data_type``.

    Notes
    -----
    ``alpha`` comes from the lag-1 autocorrelation where at least 30 averaged points remain, else from
    the B1 ratio (white, flicker or random-walk FM only); at explicit taus beyond a third of the record,
    where neither applies, the alpha of the next shorter tau is used (0 if there is none). The bounds
    use Greenhall's EDF for that alpha and the chi-square distribution at 68.3 %.
    """
    read = _phase(data, rate, data_type)
    gapped = read if isinstance(read, GappedPhase) else None
    phase = read.phase if isinstance(read, GappedPhase) else read
    m = tau_grid(phase.size - 1, rate, taus)
    n = phase.size - 2 * m
    adev = np.empty(m.size)
    alpha = np.empty(m.size, dtype=np.int64)
    edf = np.empty(m.size)
    first, second = np.empty(min(_CHUNK, int(n[0]))), np.empty(min(_CHUNK, int(n[0])))
    previous_alpha = 0  # white FM where no method applies before any tau was identified
    for i, mi in enumerate(m.tolist()):
        if gapped is None:
            total = _sum_of_squares(phase, mi, first, second)
        else:
            total, n[i] = gapped.sum_of_squares(mi)
        avar = total / (2.0 * mi * mi * n[i]) if n[i] else math.nan
        adev[i] = math.sqrt(avar)
        if confidence and n[i]:
            identified = identify_noise(phase, mi, avar, data_type)
            previous_alpha = alpha[i] = previous_alpha if identified is None else identified
            edf[i] = greenhall_edf(int(alpha[i]), mi, int(n[i]) + 2 * mi)
        report(progress, (i + 1) / m.size)
    keep = n > 0  # with gaps, a tau may have no usable term
    if not keep.all():
        m, n, adev, alpha, edf = m[keep], n[keep], adev[keep], alpha[keep], edf[keep]
        if m.size == 0:
            raise DataError("the Allan deviation has no usable term: the data are more gap than samples")
    tau = m / float(rate)
    if not confidence:
        return AllanResult(tau=tau, m=m, adev=adev, n=n)
    lo, hi = chi2_bounds(adev, edf)
    return AllanResult(tau=tau, m=m, adev=adev, n=n, alpha=alpha, lo=lo, hi=hi, edf=edf)
