"""The figures every fusion output is judged by: 1-sigma, the Allan deviation with its ARW and
bias-instability levels, the dynamic RMS and the bandwidth.

Levels read from an output's Allan deviation (octave grid), in the customary units:

- **ARW level** N (deg/h^0.5): sigma(tau) sqrt(tau) at the shortest tau of the grid at or above
  max(1 s, 1 / bandwidth) where the output's own curve is white: its local slope is -1/2 +-
  :data:`WHITE_SLOPE_TOLERANCE` over the octave on either side (both neighbouring points of the
  octave grid). A low-pass of bandwidth f_c leaves white noise as N / sqrt(tau) for
  tau >> 1 / (2 pi f_c); from tau = 1 / f_c on, the first-order low-pass's curve is within a few per
  cent of it. For an output with no bandwidth (a raw gyro, the plain mean) the search starts at 1 s,
  as IEEE Std 952 reads N. Where no tau from there on is white (the curve is drift, bias instability
  or the filter's smoothing there), N is None and the output's ``note`` says why: a level read off a
  curve that is not white is not an angle random walk (read at 1 / bandwidth, it showed every VG
  worse than the plain mean).
- **Bias-instability level** B (deg/h): the lowest point of the Allan deviation from that same
  max(1 s, 1 / bandwidth) on, divided by sqrt(2 ln 2 / pi) = 0.664 (the flicker floor's level), only
  when it is a real minimum: the curve falls to it and rises after it. Below 1 / bandwidth the curve
  shows the filter's smoothing, not the noise. On an output whose curve still falls at the longest
  tau (or only rises from the first tau read) B is None and the ``note`` says so.

How sure a 1-sigma is: a filtered output's samples are not independent. A first-order low-pass of
bandwidth f_c turns white noise into a sequence of correlation time 1 / (2 pi f_c), and the sample
variance of such a sequence over T seconds varies as that of about ``N_eff = 2 pi f_c T`` independent
samples (Bartlett: var(s^2) = 2 sigma^4 sum_k rho_k^2 / N, and sum_k rho_k^2 = rate / (2 pi f_c) for
that correlation); an unfiltered output's are its N samples. The 1-sigma's relative standard error is
then ``1 / sqrt(2 (N_eff - 1))`` (:func:`std_rel_error`). VG1's omega is exactly such a low-pass once
its gain has converged (:mod:`.bandwidth`); for VG2 and the full-model VG, of higher order, the figure
uses their -3 dB bandwidth the same way, an approximation. Beyond :data:`DOUBTFUL_STD_ERROR` the
1-sigma is reported as doubtful (:mod:`.diagnosis`): the record is short for the bandwidth.

Missing samples (NaN, gaps) are left out of the 1-sigma; the Allan deviation gets the series with its
NaN (the gap-tolerant estimate of :func:`~vgyro_gui.core.allan.deviation.allan_deviation`, issue 13);
where it refuses NaN or gives no finite value, the samples present are joined into one series (an
approximation: each gap then shortens the time axis).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation
from vgyro_gui.core.noise.terms import FLICKER_FACTOR, TERM_INFO
from vgyro_gui.errors import DataError

#: how far from -1/2 a white stretch's local slope may be (the issue's +-0.1: the octave estimates'
#: own scatter at a few thousand terms is some 0.02; a bias-instability floor's -0.3 is not white)
WHITE_SLOPE_TOLERANCE = 0.1

#: samples per block of :func:`present_std` (0.5 MB of float64)
STD_BLOCK = 1 << 16

DOUBTFUL_STD_ERROR = 0.10
"""Relative standard error of a 1-sigma beyond which it is doubtful: it is then not known to two
digits, and cannot tell VG1 from VG2 apart at the ratios the paper reports (1.42-1.52 hardly, less
than 1.1 not at all)."""


@dataclass(frozen=True)
class OutputMetrics:
    """One output's figures. Rates in deg/s.

    Attributes
    ----------
    std : 1-sigma after the warm-up, over the samples present, deg/s.
    arw_deg_rh, arw_tau_s : the ARW level N (deg/h^0.5) and the tau it was read at (s).
    bi_deg_h, bi_tau_s : the bias-instability level B (deg/h) and the tau of the curve's minimum (s).
    bandwidth_hz : -3 dB bandwidth of the output (``None`` for an unfiltered one).
    dynamic_rms : RMS error on the turntable profile, deg/s (``None`` without the dynamic check).
    independent_samples : about how many independent samples ``std`` rests on (:func:`independent_samples`).
    note : why a level is None ("" when both were read).
    """

    std: float
    arw_deg_rh: float | None
    arw_tau_s: float | None
    bi_deg_h: float | None
    bi_tau_s: float | None
    bandwidth_hz: float | None = None
    dynamic_rms: float | None = None
    independent_samples: float = math.nan
    note: str = ""

    @property
    def std_rel_error(self) -> float:
        """Relative standard error of ``std`` (:func:`std_rel_error`)."""
        return std_rel_error(self.independent_samples)

    @property
    def doubtful(self) -> bool:
        """Whether ``std`` is less sure than :data:`DOUBTFUL_STD_ERROR` (NaN counts as sure: unknown)."""
        return bool(self.std_rel_error > DOUBTFUL_STD_ERROR)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form, units in the keys."""
        return {
            "std": self.std,
            "independent_samples": self.independent_samples,
            "std_rel_error": self.std_rel_error if math.isfinite(self.std_rel_error) else None,
            "arw_deg_rh": self.arw_deg_rh,
            "arw_tau_s": self.arw_tau_s,
            "bi_deg_h": self.bi_deg_h,
            "bi_tau_s": self.bi_tau_s,
            "bandwidth_hz": self.bandwidth_hz,
            "dynamic_rms": self.dynamic_rms,
            "note": self.note,
        }


def present_std(x: np.ndarray) -> float:
    """Standard deviation over the finite samples of ``x`` (N,) (NaN when none), in two passes over
    blocks of :data:`STD_BLOCK` samples (the mean, then the squares about it): no array of the
    record's size (``np.std`` makes one, ``x - mean``: 0.35 GB for 12 h at 1 kHz). The blocks' sums
    differ from numpy's whole-array pairwise sum in rounding only (some 1e-16 relative each, a few
    thousand blocks at most)."""
    count, total = 0, 0.0
    for block in _finite_blocks(x):
        count += block.size
        total += float(np.add.reduce(block))
    if not count:
        return math.nan
    mean = total / count
    squares = 0.0
    for block in _finite_blocks(x):
        deviation = block - mean
        np.multiply(deviation, deviation, out=deviation)
        squares += float(np.add.reduce(deviation))
    return math.sqrt(squares / count)


def _finite_blocks(x: np.ndarray) -> Iterator[np.ndarray]:
    """The finite samples of ``x`` (N,), :data:`STD_BLOCK` of its samples at a time."""
    for start in range(0, x.shape[0], STD_BLOCK):
        block = x[start : start + STD_BLOCK]
        yield block if np.isfinite(np.add.reduce(block)) else block[np.isfinite(block)]


def independent_samples(present: int, rate_hz: float, bandwidth_hz: float | None) -> float:
    """About how many independent samples a 1-sigma over ``present`` samples at ``rate_hz`` rests on:
    ``2 pi f_c T`` for an output of -3 dB bandwidth ``bandwidth_hz`` = f_c over T = present / rate s, at
    most ``present``; ``present`` for an unfiltered output (``bandwidth_hz`` None). See the module notes."""
    if not bandwidth_hz:
        return float(present)
    return float(min(present, 2.0 * math.pi * bandwidth_hz * present / rate_hz))


def std_rel_error(n_eff: float) -> float:
    """Relative standard error of the standard deviation of ``n_eff`` independent normal samples,
    ``1 / sqrt(2 (n_eff - 1))`` (inf for 1 or fewer, NaN for NaN)."""
    if math.isnan(n_eff):
        return math.nan
    return 1.0 / math.sqrt(2.0 * (n_eff - 1.0)) if n_eff > 1.0 else math.inf


def samples_for(rel_error: float) -> float:
    """The independent samples that give a 1-sigma the relative standard error ``rel_error`` (the
    inverse of :func:`std_rel_error`)."""
    return 1.0 + 0.5 / rel_error**2


def output_allan(x: np.ndarray, rate_hz: float) -> AllanResult:
    """The octave Allan deviation of one output (see the module docstring for gaps)."""
    if np.all(np.isfinite(x)):
        return allan_deviation(x, rate_hz, confidence=False)
    try:
        result = allan_deviation(x, rate_hz, confidence=False)
    except DataError:  # an Allan deviation that does not take gaps
        result = None
    if result is not None and np.any(np.isfinite(result.adev)):
        return result
    return allan_deviation(x[np.isfinite(x)], rate_hz, confidence=False)


def _slope_at(log_tau: np.ndarray, log_adev: np.ndarray, i: int) -> float:
    """The curve's log-log slope from point ``i - 1`` to ``i + 1`` (an octave either side of tau on
    the octave grid); NaN at the ends."""
    if i < 1 or i + 1 >= log_tau.size:
        return math.nan
    return float((log_adev[i + 1] - log_adev[i - 1]) / (log_tau[i + 1] - log_tau[i - 1]))


def levels(
    allan: AllanResult, bandwidth_hz: float | None
) -> tuple[float | None, float | None, float | None, float | None, str]:
    """(N deg/h^0.5, its tau s, B deg/h, its tau s, note) read from ``allan`` (module docstring); a
    level not read is None and ``note`` says why ("" when both were read)."""
    tau, adev = np.asarray(allan.tau), np.asarray(allan.adev)
    ok = np.isfinite(adev) & (adev > 0)
    tau, adev = tau[ok], adev[ok]
    read_at = max(1.0, 1.0 / bandwidth_hz) if bandwidth_hz else 1.0
    later = np.flatnonzero(tau >= read_at * (1 - 1e-9))
    if later.size == 0:
        return (
            None,
            None,
            None,
            None,
            f"no ARW or bias-instability level: the record is too short for an Allan deviation from "
            f"tau = {read_at:.3g} s on",
        )
    log_tau, log_adev = np.log(tau), np.log(adev)
    notes = []
    slopes = np.array([_slope_at(log_tau, log_adev, int(i)) for i in later])
    white = later[np.abs(slopes + 0.5) <= WHITE_SLOPE_TOLERANCE]
    n_level = n_tau = None
    if white.size:
        i = int(white[0])
        n_level, n_tau = (
            float(adev[i] * math.sqrt(tau[i]) * TERM_INFO["angle_random_walk"].to_customary),
            float(tau[i]),
        )
    else:
        shown = ", ".join(f"{s:+.2f} at {t:.3g} s" for s, t in zip(slopes, tau[later]) if np.isfinite(s))
        notes.append(
            f"no ARW level: its Allan deviation is not white from tau = {read_at:.3g} s on (local slope "
            f"-1/2 +- {WHITE_SLOPE_TOLERANCE:g} over an octave either side; "
            f"{shown or 'too few taus there to tell'})"
        )
    first = int(later[0])
    j = first + int(np.argmin(adev[first:]))  # below 1 / bandwidth the curve is the filter's, not the noise's
    b_level = b_tau = None
    if first < j < tau.size - 1:
        b_level, b_tau = (
            float(adev[j] / FLICKER_FACTOR * TERM_INFO["bias_instability"].to_customary),
            float(tau[j]),
        )
    elif j == tau.size - 1:
        notes.append(
            f"no bias-instability level: its Allan deviation still falls at the longest tau, "
            f"{tau[j]:.3g} s (no minimum reached)"
        )
    else:
        notes.append(
            f"no bias-instability level: its Allan deviation rises from tau = {read_at:.3g} s on "
            "(its minimum, if any, lies below where the output's filter lets it be read)"
        )
    return n_level, n_tau, b_level, b_tau, "; ".join(notes)


def output_metrics(
    x: np.ndarray,
    rate_hz: float,
    warmup: int,
    bandwidth_hz: float | None = None,
    dynamic_rms: float | None = None,
    read_at_hz: float | None = None,
) -> tuple[OutputMetrics, AllanResult]:
    """The :class:`OutputMetrics` of output ``x`` and its Allan deviation; the ARW level is read for
    ``read_at_hz`` when given (a smoothed VG: its filter's bandwidth), else for ``bandwidth_hz``."""
    allan = output_allan(x, rate_hz)
    filtered_hz = read_at_hz if read_at_hz is not None else bandwidth_hz
    arw, arw_tau, bi, bi_tau, note = levels(allan, filtered_hz)
    used = x[warmup:]
    n_eff = independent_samples(int(np.count_nonzero(np.isfinite(used))), rate_hz, filtered_hz)
    metrics = OutputMetrics(
        present_std(used), arw, arw_tau, bi, bi_tau, bandwidth_hz, dynamic_rms, n_eff, note
    )
    return metrics, allan
