"""The noise coefficients the virtual gyroscopes are built from: estimated, resolved, or given as edited.

:func:`estimate_terms` runs the noise-term analysis (its joint fit, as ``vgyro analyze``) on each gyro;
:func:`resolve_terms` picks the values of N, K and Q with the documented fallbacks;
:func:`checked_terms` accepts coefficients given as they are (e.g. edited in the Fusion tab).
:mod:`vgyro_gui.core.fusion.pipeline` re-exports these names.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vgyro_gui.core.analysis import AnalysisSettings, RecordingAnalysis, analyze_array
from vgyro_gui.core.noise.terms import TERM_INFO, Coefficient, NoiseTerms
from vgyro_gui.core.progress import ProgressCallback
from vgyro_gui.errors import DataError


@dataclass(frozen=True)
class GyroTermsUsed:
    """The coefficients one gyro's rows of Q' and R are built from, in their customary units.

    ``sources`` maps "N", "K", "Q" to how each value was obtained: "fit", "upper bound" (not
    identified: the 2-sigma upper bound is used), "not identified" (Q left out of R), "not available"
    (K: no value and no bound; 0 is used), or whatever a caller that edits them says ("edited").
    ``B_deg_h`` is the bias instability (deg/h) when identified, for the full-noise-model VG only.
    ``fit_rejected``: the values come from a joint fit whose noise model was rejected (its chi-square
    says it does not describe the gyro's Allan deviation), so the filters built on them are doubtful.
    """

    name: str
    N_deg_rh: float
    K_deg_h15: float
    Q_deg: float | None
    sources: dict[str, str] = field(default_factory=dict)
    B_deg_h: float | None = None
    fit_rejected: bool = False


def default_names(n: int) -> list[str]:
    """gyro1 .. gyron."""
    return [f"gyro{i + 1}" for i in range(n)]


def estimate_terms(
    data: np.ndarray,
    rate_hz: float,
    detrend_order: int | None = None,
    progress: ProgressCallback | None = None,
    names: Sequence[str] | None = None,
) -> tuple[NoiseTerms, ...]:
    """Each gyro's IEEE Std 952 terms from the noise-term analysis (its joint fit, as ``vgyro analyze``).

    Parameters
    ----------
    data : (N, n) array_like
        Rates in deg/s.
    rate_hz : float
        Sample rate in Hz.
    detrend_order : int, optional
        The analysis's own detrend setting: ``None`` (no detrend) by default.
    progress : callable, optional
        Fraction done; raise ``Cancelled`` from it to stop.
    names : sequence of str, optional
        Gyro names for the error messages (default gyro1 .. gyron).

    Raises
    ------
    DataError
        A gyro whose rate is constant (no noise to fit), naming it; or too few samples.
    """
    analysis = terms_analysis(data, rate_hz, detrend_order, progress, names)
    return tuple(g.joint.terms for g in analysis.gyros)


def terms_analysis(
    data: np.ndarray,
    rate_hz: float,
    detrend_order: int | None = None,
    progress: ProgressCallback | None = None,
    names: Sequence[str] | None = None,
) -> RecordingAnalysis:
    """The noise-term analysis :func:`estimate_terms` reads the terms from (with the array's
    correlation, of the data detrended at the paper's order 3); same parameters and errors."""
    data = np.asarray(data, dtype=float)
    names = list(names) if names is not None else default_names(data.shape[1])
    return analyze_array(data, rate_hz, names, AnalysisSettings(detrend_order=detrend_order), progress)


def resolve_terms(names: Sequence[str], terms: Sequence[NoiseTerms]) -> tuple[GyroTermsUsed, ...]:
    """Pick the value of N, K and Q for each gyro, with the documented fallbacks.

    N and K: the fitted value, else the 2-sigma upper bound; N must be one of these (a
    :class:`DataError` otherwise), K falls back to 0. Q: only an identified value enters R.
    """
    used = []
    for name, t in zip(names, terms):
        sources = {}
        n_value, sources["N"] = _value_or_bound(t.angle_random_walk)
        if n_value is None:
            raise DataError(f"{name}: the angle random walk N has neither a value nor an upper bound")
        k_value, sources["K"] = _value_or_bound(t.rate_random_walk)
        if k_value is None:
            k_value, sources["K"] = 0.0, "not available"
        q_value = t.quantization.value
        sources["Q"] = "fit" if q_value is not None else "not identified"
        b_value = t.bias_instability.value
        used.append(GyroTermsUsed(name, float(n_value), float(k_value), q_value, sources, b_value))
    return tuple(used)


def checked_terms(
    names: Sequence[str], terms: Sequence[NoiseTerms | GyroTermsUsed]
) -> tuple[GyroTermsUsed, ...]:
    """The coefficients to build the models from: :class:`NoiseTerms` resolved by :func:`resolve_terms`,
    :class:`GyroTermsUsed` taken as given once checked (N > 0, K >= 0, Q >= 0 or ``None``, finite).

    Raises
    ------
    DataError
        A count that does not match ``names``, or a given coefficient the filters cannot use.
    """
    if len(terms) != len(names):
        raise DataError(f"noise terms for {len(terms)} gyros given, but the data have {len(names)}")
    used: list[GyroTermsUsed] = []
    for name, t in zip(names, terms):
        if isinstance(t, NoiseTerms):
            used.extend(resolve_terms([name], [t]))
            continue
        for symbol, value, low_ok in (
            (TERM_INFO["angle_random_walk"].symbol, t.N_deg_rh, False),
            (TERM_INFO["rate_random_walk"].symbol, t.K_deg_h15, True),
            (TERM_INFO["quantization"].symbol, t.Q_deg, True),
        ):
            if value is not None and not (math.isfinite(value) and (value > 0 or (low_ok and value == 0))):
                bound = ">= 0" if low_ok else "> 0"
                raise DataError(f"{t.name}: {symbol} must be a finite number {bound}, got {value}")
        used.append(t)
    return tuple(used)


def default_omega_std(terms: Sequence[GyroTermsUsed], period: float) -> float:
    """K_min sqrt(T) in deg/s: omega may wander as fast as the quietest gyro's bias, no faster.

    The paper obtains sigma'^2 "by Allan variance" like the sigma_i^2 of Q'; on static data the true
    rate should drift no more than the best gyro's rate random walk, so that is the step given to omega.
    """
    k = min(t.K_deg_h15 for t in terms) / TERM_INFO["rate_random_walk"].to_customary
    return float(k * np.sqrt(period))


def _value_or_bound(c: Coefficient) -> tuple[float | None, str]:
    if c.value is not None:
        return c.value, "fit"
    if c.upper_bound is not None:
        return c.upper_bound, "upper bound"
    return None, "not available"
