"""The checks of what :func:`~vgyro_gui.core.fusion.pipeline.fuse` is given: the data, the options,
the correlation, and whether the gyros' white noises can be told apart; the fewest samples a fusion
needs (:func:`samples_needed`); and its time budget: a fusion estimated by a measured cost model
(:func:`fusion_seconds`) to run past :data:`FUSION_BUDGET_S` is refused up front
(:func:`check_budget`), saying how many samples would fit."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vgyro_gui.core.fusion.arma import arma_samples_needed
from vgyro_gui.core.fusion.bandwidth import check_bandwidth
from vgyro_gui.core.fusion.options import ARMA_SELECTIONS, SELECTION_MAX_ORDER, FusionOptions
from vgyro_gui.core.fusion.terms import default_names
from vgyro_gui.core.fusion.tradeoff import SWEEP_HZ, SWEEP_MAX_SAMPLES
from vgyro_gui.errors import DataError

__all__ = [
    "check_budget",
    "check_distinct",
    "checked_correlation",
    "checked_input",
    "fusion_seconds",
    "samples_needed",
]


#: the most gyros fused in one run: the Kalman filter's state and covariance grow with them and its
#: work as their cube (3,000 samples, measured on 2 loaded cores: 16 gyros 41 s, 64 over 300 s)
MAX_FUSED_GYROS = 32


#: a fusion estimated (:func:`fusion_seconds`) to run longer than this is refused up front, s: on the
#: machine the model was measured on; an idle or faster one takes a few times less (the GUI runs it
#: with progress and Cancel, the CLI has neither: past half an hour, it is a silent hang to a user)
FUSION_BUDGET_S = 30 * 60
#: the cost model's terms, measured with ``fuse`` on simulated gyros (2 to 32 gyros, 3,000 to
#: 100,000 samples, terms estimated from the data, 2 cores shared with a load of 12 to 19): a fixed
#: part (imports, the ARMA fit, the dynamic check), s ...
_FIXED_S = 5.0
#: ... a part per gyro cubed (the per-gyro analysis, the filters' gains, the bandwidth search), s ...
_PER_GYRO3_S = 6e-4
#: ... and per sample: a constant part plus one per gyro cubed (the per-step gains of the exact
#: engine and the covariance updates), s. Measured: 32 gyros 39 s at 3,000 samples, 213 s at 30,000;
#: 16 gyros 10 s and 34 s; 2 gyros 5.6 s and 11.5 s at 100,000.
_PER_SAMPLE_S = 6e-5
_PER_SAMPLE_GYRO3_S = 2e-7
#: The constant part per sample holds for the first samples only, where the gains still move and the
#: engine runs step by step; past them the gains are constant or interpolated and a sample costs far
#: less (issue 32: the 12 h x 3 record at 1 kHz fuses in 3-5 min, and the model without this estimated
#: 47 min and refused it). Measured on 3 gyros at load 8-9: 300,000 samples 5.0 s, 10^6 11.3 s (wall),
#: 9e-6 s a sample between them; 4.3e7 samples in 3-5 min. Samples ...
_TRANSIENT_SAMPLES = 100_000
#: ... and the constant part per sample past them, s (the cube part is kept on every sample: no wide
#: array has been measured that long)
_PER_SAMPLE_LONG_S = 6e-6


def fusion_seconds(samples: int, gyros: int, options: FusionOptions | None = None) -> float:
    """The wall time :func:`~vgyro_gui.core.fusion.pipeline.fuse` is estimated to take on ``samples``
    rows of ``gyros`` gyros, s (the model and its measurements: the constants above); the trade-off
    sweep adds its :data:`~.tradeoff.SWEEP_HZ` reruns on at most :data:`~.tradeoff.SWEEP_MAX_SAMPLES`."""
    cube = float(gyros) ** 3

    def run(rows: int) -> float:
        early, late = min(rows, _TRANSIENT_SAMPLES), max(0, rows - _TRANSIENT_SAMPLES)
        return (
            _PER_GYRO3_S * cube
            + early * _PER_SAMPLE_S
            + late * _PER_SAMPLE_LONG_S
            + rows * _PER_SAMPLE_GYRO3_S * cube
        )

    sweep = (
        len(SWEEP_HZ) * run(min(samples, SWEEP_MAX_SAMPLES))
        if options is not None and options.tradeoff
        else 0
    )
    return _FIXED_S + run(samples) + sweep


def _duration(seconds: float) -> str:
    """``seconds`` in words: '40 min', '2.5 h', '3 days'."""
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h" if seconds < 172_800 else f"{seconds / 86400:.0f} days"


def check_budget(samples: int, gyros: int, options: FusionOptions) -> None:
    """Refuse a fusion estimated (:func:`fusion_seconds`) to run longer than :data:`FUSION_BUDGET_S`,
    in one line saying why and what to do: the samples that fit, or fewer gyros."""
    estimate = fusion_seconds(samples, gyros, options)
    if estimate <= FUSION_BUDGET_S:
        return
    fit = int(samples)
    while fit > 1 and fusion_seconds(fit, gyros, options) > FUSION_BUDGET_S:
        fit //= 2
    fewer = (
        f"the first {fit:,} samples (--samples {fit}, or the Samples box), "
        if fit >= samples_needed(options)
        else ""
    )
    raise DataError(
        f"fusion of {gyros} gyros x {samples:,} samples: estimated {_duration(estimate)}, more than the "
        f"{_duration(FUSION_BUDGET_S)} a fusion may take (its work grows with the samples and the cube of "
        f"the gyros); fuse {fewer}fewer gyros (--gyro-columns), or a recording decimated to a lower rate"
    )


def _largest_order(options: FusionOptions) -> tuple[int, int]:
    """The largest ARMA order the options fit: the fixed one, or the largest one selection tries."""
    return options.arma_order if options.arma_selection == "fixed" else SELECTION_MAX_ORDER


def samples_needed(options: FusionOptions) -> int:
    """Fewest samples :func:`fuse` accepts with ``options``: enough that the ARMA fit of VG1 after the
    warm-up gets the :func:`~vgyro_gui.core.fusion.arma.arma_samples_needed` of its largest order."""
    arma = arma_samples_needed(*_largest_order(options))
    fraction = min(max(options.warmup_fraction, 0.0), 0.9)
    samples = math.ceil(arma / (1.0 - fraction))
    while samples - int(fraction * samples) < arma:
        samples += 1
    return samples


def check_distinct(r: np.ndarray, rho: np.ndarray, names: Sequence[str]) -> None:
    """A DataError naming the most correlated pair when the white noises' covariance ``r`` is
    singular (two gyros with the same noise: one sensor recorded twice), which no filter can weigh."""
    try:
        np.linalg.cholesky(r)
    except np.linalg.LinAlgError:
        off = np.abs(rho - np.eye(len(rho)))
        i, j = (int(k) for k in np.unravel_index(int(np.argmax(off)), off.shape))
        raise DataError(
            f"{names[i]} and {names[j]} have the same noise (correlation {rho[i, j]:+.4f}): one sensor "
            "recorded twice? The filters cannot weigh them apart; fuse distinct gyros (--gyro-columns, "
            "or one ROS topic with --topic)"
        ) from None


def checked_correlation(rho: np.ndarray, n: int) -> np.ndarray:
    """``rho`` as an (n, n) float array, once checked to be a correlation matrix (a DataError
    otherwise)."""
    m = np.array(rho, dtype=float)
    if m.shape != (n, n):
        raise DataError(f"the correlation matrix must be {n} x {n}, got {m.shape}")
    if not np.all(np.isfinite(m)) or not np.allclose(m, m.T) or not np.allclose(np.diag(m), 1.0):
        raise DataError("the correlation matrix must be symmetric with a unit diagonal")
    if np.any(np.abs(m) > 1.0):
        raise DataError("correlation coefficients must lie in [-1, 1]")
    if np.min(np.linalg.eigvalsh(m)) < -1e-12:
        raise DataError("the correlation matrix is not positive semi-definite: no gyro array has it")
    return m


def checked_input(
    data: np.ndarray, rate_hz: float, names: Sequence[str] | None, options: FusionOptions
) -> tuple[np.ndarray, list[str]]:
    """``data`` as a float array and the gyro names (gyro1 .. gyron when not given), once checked
    against ``options``; a DataError naming the parameter otherwise."""
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] < 2:
        raise DataError(f"fusion needs at least 2 gyros, got data of shape {data.shape}")
    if data.shape[1] > MAX_FUSED_GYROS:
        raise DataError(
            f"fusion of {data.shape[1]} gyros: at most {MAX_FUSED_GYROS} are fused in one run (the filter's "
            "work grows as the cube of their number); fuse a subset"
        )
    check_budget(data.shape[0], data.shape[1], options)
    needed = samples_needed(options)
    if data.shape[0] < needed:
        raise DataError(
            f"fusion needs at least {needed} samples, got {data.shape[0]} (the ARMA fit of VG1 needs "
            f"{arma_samples_needed(*_largest_order(options))} after the "
            f"{options.warmup_fraction:.0%} warm-up)"
        )
    if np.any(np.isinf(data)):
        raise DataError("the data to fuse contain infinite values")
    complete = int(np.isfinite(data).all(axis=1).sum())
    if complete < needed:
        raise DataError(f"fusion needs at least {needed} samples of every gyro, got {complete}")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise DataError(f"the sample rate must be > 0 Hz, got {rate_hz}")
    if not 0.0 <= options.warmup_fraction < 0.9:
        raise DataError(f"the warm-up fraction must be in [0, 0.9), got {options.warmup_fraction}")
    if options.bandwidth_hz is not None:
        if options.omega_std is not None:
            raise DataError("give either the omega step or the bandwidth, not both")
        check_bandwidth(options.bandwidth_hz, rate_hz)
    if options.omega_std is not None and not (np.isfinite(options.omega_std) and options.omega_std > 0):
        raise DataError(f"omega std must be > 0 deg/s, got {options.omega_std}")
    if options.arma_selection not in ARMA_SELECTIONS:
        raise DataError(
            f"the ARMA order selection must be one of {ARMA_SELECTIONS}, got {options.arma_selection!r}"
        )
    names = list(names) if names is not None else default_names(data.shape[1])
    if len(names) != data.shape[1]:
        raise DataError(f"{len(names)} names for {data.shape[1]} gyros")
    return data, names
