"""The other deviations Stable32 and allantools users compare: modified Allan (MDEV), overlapping
Hadamard (HDEV) and total (TOTDEV), with noise types and 68.3 % confidence bounds.

All are computed from the same phase as :mod:`.deviation` (the cumulative sum of the rate with its
mean removed, in units of rate x samples), for averaging factor ``m`` and ``N`` phase points
(NIST SP 1065, Eqs. 14, 18 and 25):

    MVAR(m)   = sum_j (sum_{i=j}^{j+m-1} x[i+2m] - 2 x[i+m] + x[i])**2 / (2 m**4 (N - 3m + 1))
    HVAR(m)   = sum_i (x[i+3m] - 3 x[i+2m] + 3 x[i+m] - x[i])**2 / (6 m**2 (N - 3m))
    TOTVAR(m) = sum_{i=1}^{N-2} (x*[i-m] - 2 x*[i] + x*[i+m])**2 / (2 m**2 (N - 2))

where ``x*`` is the phase extended by reflection about both ends (``x*[-j] = 2 x[0] - x[j]``,
``x*[N-1+j] = 2 x[N-1] - x[N-1-j]``, j = 1 ... N-2). Each sum is O(N) per tau and runs over
cache-sized chunks: the MVAR inner sums come from a running sum of the second differences, carried
from chunk to chunk (never a double cumulative sum of the phase, which would lose digits on a record
with a rate drift). The Hadamard deviation is blind to a linear rate drift (rate ramp); the total
deviation has more degrees of freedom at long taus.

Tau grids are Stable32's (see :func:`.deviation.tau_grid`): named grids reach ``n // 4`` for MDEV
and HDEV, ``n // 2`` for TOTDEV (n rate samples); explicit taus may reach ``n // 3`` (MDEV, HDEV) or
``n // 2`` (TOTDEV).

Confidence (as Stable32): the noise type ``alpha`` is identified as for the Allan deviation (lag-1
autocorrelation, else the B1 ratio against the Allan variance at the same m). EDFs: Greenhall's
algorithm for MDEV (d = 2, F = 1, S = m) and HDEV (d = 3, F = m, S = m); for TOTDEV NIST SP 1065
Table 7, ``edf = b T/tau - c`` for white, flicker and random-walk FM (b, c = 1.50, 0; 1.17, 0.22;
0.93, 0.36), with T/tau = n / m (the record length in taus). Table 7 has no PM rows (alpha 1, 2),
where TOTVAR is the Allan variance in expectation; there Stable32's TOTDEV bounds match the simple
overlapping-ADEV EDFs of SP 1065 Table 5 (white PM ``(N+1)(N-2m) / (2(N-m))``, flicker PM
``exp(sqrt(ln((N-1)/2m) ln((2m+1)(N-1)/4)))``, N phase points), which are used. Stable32's TOTDEV
EDFs at small m on PHASE.DAT come out up to 1.6 % above ``b T/tau`` (a bound difference of about
1e-4 relative); the published formula is kept.
TOTDEV is not bias-corrected for FFM and RWFM (Stable32 does not correct it either).

Missing samples (NaN in rate data, a recording's gaps on its grid), as for the Allan deviation
(:mod:`.gapped`): MDEV and HDEV average each window over the samples present and skip every term
that touches a window under :data:`.gapped.MIN_PRESENT` full (HDEV: its 3 windows; MDEV: the 2m
windows of its double average, i.e. any of its 3m samples' windows). ``n`` counts the terms used;
the EDF is Greenhall's for a gap-free record with that many terms (``n + 3m - 1`` phase points for
MDEV, ``n + 3m`` for HDEV), as for the ADEV; the noise type is identified on the zero-filled
phase, as for the ADEV. On data without a missing sample they take the ordinary path, unchanged.
The total deviation is not defined with gaps (its reflection about the ends assumes one contiguous
record, and an average over the present samples would change its degrees of freedom, Table 7):
it is computed on the longest gap-free stretch and says so in ``AllanResult.note``.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from vgyro_gui.core.allan.confidence import chi2_bounds, greenhall_edf
from vgyro_gui.core.allan.deviation import (
    _CHUNK,
    AllanResult,
    _phase,
    _sum_of_squares,
    allan_deviation,
    tau_grid,
)
from vgyro_gui.core.allan.gapped import GappedPhase
from vgyro_gui.core.allan.noise_id import MIN_POINTS_ACF, identify_noise
from vgyro_gui.core.progress import ProgressCallback, report, scaled
from vgyro_gui.errors import DataError

DEVIATIONS = ("adev", "mdev", "hdev", "totdev")
"""What :func:`deviation` computes: overlapping Allan, modified Allan, overlapping Hadamard, total."""

LABELS = {
    "adev": "Allan deviation (overlapping)",
    "mdev": "modified Allan deviation",
    "hdev": "Hadamard deviation (overlapping)",
    "totdev": "total deviation",
}

# NIST SP 1065 Table 7: alpha -> (b, c) of the TOTDEV EDF
_TOTDEV_EDF = {0: (1.50, 0.0), -1: (1.17, 0.22), -2: (0.93, 0.36)}


def _third_difference(phase: np.ndarray, m: int, start: int, stop: int) -> np.ndarray:
    """``x[i+3m] - 3 x[i+2m] + 3 x[i+m] - x[i]`` for ``start <= i < stop`` (a new array)."""
    a = phase[start + 2 * m : stop + 2 * m] - phase[start + m : stop + m]
    a *= -3.0
    a += phase[start + 3 * m : stop + 3 * m]
    a -= phase[start:stop]
    return a


def _mvar_sum(phase: np.ndarray, m: int) -> float:
    """``sum_j S_j**2``, S_j the sum of the m second differences at lag m from j to j+m-1.

    ``S_0`` directly, then ``S_j = S_{j-1} + h[j-1]`` with ``h`` the third difference at lag m: a
    running sum of small numbers, carried from chunk to chunk.
    """
    terms = phase.size - 3 * m + 1
    carry = float(np.add.reduce(phase[2 * m : 3 * m] - 2.0 * phase[m : 2 * m] + phase[:m]))
    total = carry * carry
    for start in range(1, terms, _CHUNK):
        stop = min(start + _CHUNK, terms)
        s = _third_difference(phase, m, start - 1, stop - 1)
        np.cumsum(s, out=s)
        s += carry
        carry = float(s[-1])
        total += float(np.add.reduce(s * s))
    return total


def _hvar_sum(phase: np.ndarray, m: int) -> float:
    """``sum_i (x[i+3m] - 3 x[i+2m] + 3 x[i+m] - x[i])**2`` chunk by chunk."""
    terms = phase.size - 3 * m
    total = 0.0
    for start in range(0, terms, _CHUNK):
        h = _third_difference(phase, m, start, min(start + _CHUNK, terms))
        total += float(np.add.reduce(h * h))
    return total


def _gapped_mvar_sum(gapped: GappedPhase, m: int) -> tuple[float, int]:
    """``(sum_j S_j**2 over the used terms, their number)`` with gaps: ``S_j`` the sum over
    ``i = j .. j+m-1`` of ``d_i = ybar(i+m) - ybar(i)``, window means over the samples present, by the
    same carried running sum as :func:`_mvar_sum` (``d_i`` touching an under-filled window, i.e. an
    Allan term skipped, is set to 0 first: only skipped terms contain it). Chunk by chunk from the
    window means at ``j - 1``, ``j - 1 + m`` and ``j - 1 + 2m`` (``GappedPhase.lagged_means``): no
    array of the record's length. Comparable with :func:`_mvar_sum` / m**2."""
    terms = gapped.phase.size - 3 * m + 1
    differences = gapped.skipped_terms(m)  # d_i = 0 where the Allan term i is skipped
    skipped = gapped.skipped_terms(m, ((0, 2 * m - 1),), terms)
    first, second = (np.empty(min(_CHUNK, max(terms, m))) for _ in range(2))
    carry = 0.0  # S_0 = sum(d_0 .. d_m-1)
    for start in range(0, m, _CHUNK):
        stop = min(start + _CHUNK, m)
        d = gapped.window_means(m, start, stop, first)
        np.subtract(gapped.window_means(m, start + m, stop + m, second), d, out=d)
        differences.zero(d, start)
        carry += float(np.add.reduce(d))
    head = np.array([carry])
    skipped.zero(head, 0)
    total = float(head[0]) ** 2
    for start, (w0, w1, w2) in gapped.lagged_means(m, 1, terms, offset=-1):
        low = np.subtract(w1, w0, out=first[: w0.size])  # d_{j-1}
        differences.zero(low, start - 1)
        high = np.subtract(w2, w1, out=second[: w0.size])  # d_{j+m-1}
        differences.zero(high, start - 1 + m)
        np.subtract(high, low, out=high)
        np.cumsum(high, out=high)  # S_j = S_{j-1} + d_{j+m-1} - d_{j-1}
        high += carry
        carry = float(high[-1])
        skipped.zero(high, start)
        total += float(np.einsum("i,i->", high, high))
    return total, terms - skipped.total


def _gapped_hvar_sum(gapped: GappedPhase, m: int) -> tuple[float, int]:
    """``(sum of (ybar(i+2m) - 2 ybar(i+m) + ybar(i))**2 over the used terms, their number)`` with
    gaps (window means over the samples present), chunk by chunk (``GappedPhase.lagged_means``);
    comparable with :func:`_hvar_sum` / m**2."""
    terms = gapped.phase.size - 3 * m
    skipped = gapped.skipped_terms(m, ((0, 0), (m, m), (2 * m, 2 * m)), terms)
    work = np.empty(min(_CHUNK, terms))
    total = 0.0
    for start, (w0, w1, w2) in gapped.lagged_means(m, 0, terms):
        t = np.multiply(w1, -2.0, out=work[: w0.size])
        t += w2
        t += w0
        skipped.zero(t, start)
        total += float(np.einsum("i,i->", t, t))
    return total, terms - skipped.total


def _longest_run(values: np.ndarray) -> tuple[int, int]:
    """``(start, stop)`` of the longest run of non-NaN ``values``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[1], np.isnan(values).astype(np.int8), [1]])))
    starts, stops = edges[::2], edges[1::2]  # present runs: a fall to 0, then a rise to 1
    longest = int(np.argmax(stops - starts))
    return int(starts[longest]), int(stops[longest])


def _reflected(phase: np.ndarray) -> np.ndarray:
    """The phase extended by N-2 reflected points at each end (SP 1065, TOTVAR)."""
    n = phase.size
    left = 2.0 * phase[0] - phase[n - 2 : 0 : -1]  # x*[-j] for j = N-2 ... 1
    right = 2.0 * phase[-1] - phase[-2:0:-1]  # x*[N-1+j] for j = 1 ... N-2
    return np.concatenate([left, phase, right])


def _totvar_sum(extended: np.ndarray, n_phase: int, m: int) -> float:
    """``sum_{i=1}^{N-2} (x*[i-m] - 2 x*[i] + x*[i+m])**2`` on the reflected phase."""
    offset = n_phase - 2  # index of x[0] in ``extended``
    first, last = offset + 1, offset + n_phase - 1  # x[1] .. x[N-2], exclusive end
    total = 0.0
    for start in range(first, last, _CHUNK):
        stop = min(start + _CHUNK, last)
        a = extended[start - m : stop - m] + extended[start + m : stop + m]
        a -= 2.0 * extended[start:stop]
        total += float(np.add.reduce(a * a))
    return total


def _totdev_edf(alpha: int, m: int, n_phase: int) -> float:
    """SP 1065 Table 7 for the FM noises, its Table 5 simple formulas for PM (see the module notes)."""
    if alpha in _TOTDEV_EDF:
        b, c = _TOTDEV_EDF[alpha]
        return b * (n_phase - 1) / m - c
    n = float(n_phase)
    if alpha == 2:
        return (n + 1.0) * (n - 2.0 * m) / (2.0 * (n - m))
    return math.exp(math.sqrt(math.log((n - 1.0) / (2.0 * m)) * math.log((2.0 * m + 1.0) * (n - 1.0) / 4.0)))


def _largest_m(kind: str, n_samples: int) -> int:
    return n_samples // 2 if kind == "totdev" else n_samples // 3


def deviation(
    data: np.ndarray,
    rate: float,
    kind: str = "adev",
    taus: str | np.ndarray = "octave",
    data_type: str = "rate",
    confidence: bool = True,
    progress: ProgressCallback | None = None,
) -> AllanResult:
    """One of the :data:`DEVIATIONS` of one gyro, with Stable32's noise types and 68.3 % bounds.

    Parameters
    ----------
    data : array_like
        1-D rate samples (e.g. deg/s) for ``data_type="rate"``, or integrated angle (e.g. deg) for
        ``"angle"``; the deviation is of the rate in both cases (deg/s).
    rate : float
        Sample rate in Hz.
    kind : {"adev", "mdev", "hdev", "totdev"}
        Overlapping Allan (:func:`.deviation.allan_deviation`), modified Allan, overlapping Hadamard
        or total deviation.
    taus : str or array_like
        Tau grid name or averaging times in s (see the module docstring for the limits).
    data_type : {"rate", "angle"}
        What ``data`` holds.
    confidence : bool
        Identify the noise type and compute the EDF and bounds at each tau.
    progress : callable, optional
        Called with the fraction done after each tau; raise ``Cancelled`` from it to stop.

    Returns
    -------
    AllanResult
        With ``kind`` set; ``adev`` holds the chosen deviation, ``n`` the number of terms of its sum
        (Stable32's ``#``: N-3m+1, N-3m and N-2 for N phase points).

    Raises
    ------
    DataError
        An unknown ``kind``, or what :func:`.deviation.allan_deviation` refuses.
    """
    if kind not in DEVIATIONS:
        raise DataError(f"unknown deviation {kind!r}: use one of {', '.join(DEVIATIONS)}")
    if kind == "adev":
        return allan_deviation(data, rate, taus, data_type, confidence, progress)
    read = _phase(data, rate, data_type)
    gapped = read if isinstance(read, GappedPhase) else None
    if gapped is not None and kind == "totdev":
        return _totdev_of_longest_run(np.asarray(data, dtype=np.float64), rate, taus, confidence, progress)
    phase = read.phase if isinstance(read, GappedPhase) else read
    n_samples, n_phase = phase.size - 1, phase.size
    largest = _largest_m(kind, n_samples)
    m = tau_grid(n_samples, rate, taus, largest=n_samples // 2 if kind == "totdev" else None)
    if m[-1] > largest:
        raise DataError(
            f"averaging time {m[-1] / rate:g} s is too long for the {LABELS[kind]} "
            f"({largest / rate:g} s at most for {n_samples} samples)"
        )
    extended = _reflected(phase) if kind == "totdev" else phase  # (read for "totdev" only)
    values = np.empty(m.size)
    n = np.empty(m.size, dtype=np.int64)
    alpha = np.zeros(m.size, dtype=np.int64)
    edf = np.empty(m.size)
    previous_alpha = 0
    buffers = np.empty(min(_CHUNK, n_samples)), np.empty(min(_CHUNK, n_samples))
    for i, mi in enumerate(m.tolist()):
        if kind == "mdev":
            if gapped is None:
                n[i] = n_phase - 3 * mi + 1
                var = _mvar_sum(phase, mi) / (2.0 * mi**4 * n[i])
            else:
                total, n[i] = _gapped_mvar_sum(gapped, mi)
                var = total / (2.0 * mi * mi * n[i]) if n[i] else math.nan
        elif kind == "hdev":
            if gapped is None:
                n[i] = n_phase - 3 * mi
                var = _hvar_sum(phase, mi) / (6.0 * mi * mi * n[i])
            else:
                total, n[i] = _gapped_hvar_sum(gapped, mi)
                var = total / (6.0 * n[i]) if n[i] else math.nan
        else:
            n[i] = n_phase - 2
            var = _totvar_sum(extended, n_phase, mi) / (2.0 * mi * mi * n[i])
        values[i] = math.sqrt(var)
        if confidence and n[i]:
            avar = 0.0  # the B1 ratio needs the Allan variance: only where the ACF method does not apply
            if n_samples // mi < MIN_POINTS_ACF:
                if gapped is None:
                    avar = _sum_of_squares(phase, mi, *buffers) / (2.0 * mi * mi * (n_phase - 2 * mi))
                else:
                    squares, used = gapped.sum_of_squares(mi)
                    avar = squares / (2.0 * mi * mi * used) if used else 0.0
            identified = identify_noise(phase, mi, avar, data_type)
            previous_alpha = alpha[i] = previous_alpha if identified is None else identified
            a = int(alpha[i])
            if kind == "mdev":  # with gaps: a gap-free record with as many terms
                edf[i] = greenhall_edf(a, mi, int(n[i]) + 3 * mi - 1, d=2, modified=True)
            elif kind == "hdev":
                edf[i] = greenhall_edf(a, mi, int(n[i]) + 3 * mi, d=3)
            else:
                edf[i] = _totdev_edf(a, mi, n_phase)
        report(progress, (i + 1) / m.size)
    keep = n > 0  # with gaps, a tau may have no usable term
    if not keep.all():
        m, n, values, alpha, edf = m[keep], n[keep], values[keep], alpha[keep], edf[keep]
        if m.size == 0:
            raise DataError(f"the {LABELS[kind]} has no usable term: the data are more gap than samples")
    tau = m / float(rate)
    if not confidence:
        return AllanResult(tau=tau, m=m, adev=values, n=n, kind=kind)
    lo, hi = chi2_bounds(values, edf)
    return AllanResult(tau=tau, m=m, adev=values, n=n, alpha=alpha, lo=lo, hi=hi, edf=edf, kind=kind)


def _totdev_of_longest_run(
    values: np.ndarray,
    rate: float,
    taus: str | np.ndarray,
    confidence: bool,
    progress: ProgressCallback | None,
) -> AllanResult:
    """TOTDEV of rate ``values`` with NaN: of their longest gap-free stretch, with a note saying so."""
    start, stop = _longest_run(values)
    result = deviation(values[start:stop], rate, "totdev", taus, "rate", confidence, progress)
    present = int(np.count_nonzero(~np.isnan(values)))
    note = (
        f"total deviation of the longest gap-free stretch only: {stop - start:,} of {present:,} samples "
        f"(t = {start / rate:g} to {stop / rate:g} s from the start); it is not defined across gaps"
    )
    return replace(result, note=note)


def deviation_curves(
    data: np.ndarray,
    rate: float,
    kinds: tuple[str, ...] = DEVIATIONS,
    taus: str | np.ndarray = "octave",
    progress: ProgressCallback | None = None,
) -> dict[str, AllanResult]:
    """Each of ``kinds`` of one gyro's rate ``data`` (deg/s) at ``rate`` Hz, with bounds: kind -> result."""
    curves = {}
    for i, kind in enumerate(kinds):
        curves[kind] = deviation(
            data, rate, kind, taus, progress=scaled(progress, i / len(kinds), (i + 1) / len(kinds))
        )
    return curves
