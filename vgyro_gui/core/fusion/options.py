"""What :func:`~vgyro_gui.core.fusion.pipeline.fuse` takes and gives: its options, its result and the
partial outputs it shows while it runs (re-exported by :mod:`vgyro_gui.core.fusion.pipeline`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from vgyro_gui.core.allan.deviation import AllanResult
from vgyro_gui.core.fusion.arma import ArmaFit
from vgyro_gui.core.fusion.comparison import Comparison
from vgyro_gui.core.fusion.dynamic import DynamicCheck
from vgyro_gui.core.fusion.metrics import OutputMetrics
from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.core.fusion.tradeoff import Tradeoff
from vgyro_gui.core.kalman.filter import LinearGaussianModel

#: fewest samples the pipeline accepts with the default options: the ARMA(2, 1) fit of VG1 needs
#: 10 (LONG_AR_ORDER + p + q) = 230 samples after the 10 % warm-up, so 256 in all (see
#: checks.samples_needed)
MIN_SAMPLES = 256
#: the largest order ``arma_selection`` "aic" / "bic" tries (select_order's max_p, max_q)
SELECTION_MAX_ORDER = (3, 2)
#: the filters run in about this many blocks (``on_partial`` is called after each)
PARTIALS_PER_FILTER = 16
#: smallest block of the stream, samples (fewer partials on short records)
MIN_PARTIAL_BLOCK = 2_000
#: values of ``FusionOptions.arma_selection``
ARMA_SELECTIONS = ("fixed", "aic", "bic")


@dataclass(frozen=True)
class FusionOptions:
    """Settings of :func:`fuse`.

    Attributes
    ----------
    detrend_order : polynomial order removed from the data to fuse (the paper: 3); ``None`` keeps it.
    noise_detrend_order : order removed before the noise analysis; ``None`` (default) keeps the data
        as recorded, so that the rate random walk is not cut away.
    arma_order : (p, q) of the ARMA model of VG1's output (the paper: (2, 1)).
    arma_method : ``"ls"`` (the paper's two-stage least squares) or ``"mle"``.
    arma_selection : ``"fixed"`` (default: ``arma_order``), or ``"aic"`` / ``"bic"``: the best order by
        that criterion over p <= 3, q <= 2 (:func:`~vgyro_gui.core.fusion.arma.select_order`).
    omega_std : per-step standard deviation of omega's random walk, deg/s; ``None`` (default): the
        rate random walk of the quietest gyro, K_min sqrt(T) (see :func:`default_omega_std`).
    warmup_fraction : leading fraction of the samples left out of the 1-sigma and RMS metrics.
    quantization_in_r : add each gyro's identified quantization variance 2 Q^2 / T^2 to R.
    dynamic : also run the dynamic check (a turntable profile through the same filters).
    bandwidth_hz : the -3 dB bandwidth (Hz) each virtual gyroscope is tuned to, by a root find of its own
        omega step on its converged filter (:mod:`~vgyro_gui.core.fusion.bandwidth`); exclusive with
        ``omega_std``. ``None`` (default): the omega step of ``omega_std`` (or its default) for both VGs,
        and the comparison methods at VG1's bandwidth.
    compare : also compute the comparison at equal bandwidth (low-passed plain and weighted means, the
        full-noise-model VG; :mod:`~vgyro_gui.core.fusion.comparison`).
    smooth : also compute the RTS-smoothed VG1 and VG2 (the whole record; never instead of the filters).
    keep_outputs : keep every output's series in the result (``FusionResult.mean``, ``vg1``, ``vg2``
        and ``outputs``: the GUI plots them); ``False`` keeps only their metrics (the series are let go
        as soon as they are measured: the mean and VG1 before VG2 runs), which bounds memory on long
        records (``vgyro fuse``: the 12 h x 3 record at 1 kHz holds 3 x 0.35 GB less).
    keep_further : with ``keep_outputs``, also keep ``outputs``' series (the comparison's and the smoothed
        VGs'); ``False`` keeps their metrics and Allan deviations only, under the same keys (the Fusion
        tab draws those, not the series: 3 x 0.35 GB less on the 12 h record).
    tradeoff : also compute the trade-off sweep (each method's 1-sigma over a sweep of bandwidths,
        :mod:`~vgyro_gui.core.fusion.tradeoff`).
    """

    detrend_order: int | None = 3
    noise_detrend_order: int | None = None
    arma_order: tuple[int, int] = (2, 1)
    arma_method: str = "ls"
    arma_selection: str = "fixed"
    omega_std: float | None = None
    warmup_fraction: float = 0.1
    quantization_in_r: bool = True
    dynamic: bool = True
    bandwidth_hz: float | None = None
    compare: bool = True
    smooth: bool = False
    keep_outputs: bool = True
    keep_further: bool = True
    tradeoff: bool = False


@dataclass(frozen=True, eq=False)
class PartialFusion:
    """The outputs so far, handed to ``fuse(..., on_partial=...)`` while a filter runs. Rates in deg/s.

    Attributes
    ----------
    stage : ``"vg1"`` or ``"vg2"``, the filter running.
    fused : (N, n) the detrended data being fused (the very array of the result's ``fused``).
    vg1 : (k,) VG1's omega state for the first k samples (all N once VG1 is done).
    vg2 : (k,) VG2's omega state for the first k samples, ``None`` while VG1 runs.
    warmup_samples, rate_hz : as in :class:`FusionResult`.

    ``vg1`` and ``vg2`` are read-only views of the run's buffers; their values do not change later.
    """

    stage: str
    fused: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray | None
    warmup_samples: int
    rate_hz: float


PartialCallback = Callable[[PartialFusion], None]


@dataclass(frozen=True, eq=False)
class FusionResult:
    """Everything :func:`fuse` computed. Rates in deg/s, 1-sigma after the warm-up.

    Attributes
    ----------
    names, rate_hz, samples, warmup_samples : the inputs and the warm-up length.
    fused : (N, n) the detrended data that were fused.
    mean, vg1, vg2 : (N,) the plain mean of the gyros, VG1's and VG2's omega state; empty (0,) without
        ``FusionOptions.keep_outputs`` (their metrics are in ``metrics`` and ``allan``).
    single_std, mean_std, vg1_std, vg2_std, ratio : the paper's metrics; ratio = vg1_std / vg2_std.
    arma : the ARMA fit of VG1's output used by VG2.
    arma_selection : how its order was chosen (``FusionOptions.arma_selection``); ``arma_scores``
        maps each (p, q) tried by automatic selection to its AIC or BIC (empty when fixed).
    omega_std : per-step std of omega's random walk used, deg/s; ``omega_std_source`` says why.
    quantization_in_r : whether R holds the identified quantization variances.
    terms : the coefficients used per gyro; ``correlation`` the n x n rho, ``correlation_given``
        whether it was given to :func:`fuse` (else computed from the data).
    vg1_model, vg2_model : the two Kalman models.
    allan : Allan deviation (octave) of each output, keyed by gyro name, "mean", "vg1", "vg2" and the
        keys of ``outputs``.
    dynamic : the dynamic check, or ``None`` when not asked.
    vg1_bandwidth_hz, vg2_bandwidth_hz : each VG's -3 dB bandwidth (common rate to omega, relative to
        its gain at DC, from its converged gain); ``vg2_omega_std`` VG2's omega step (``omega_std`` is
        VG1's; they differ when tuned to a bandwidth).
    bandwidth_hz : the bandwidth of the comparison (``FusionOptions.bandwidth_hz``, else VG1's).
    outputs : the further outputs (N,), keyed "mean_lowpass", "weighted_mean_lowpass", "full_model"
        (with ``compare``) and "vg1_smoothed", "vg2_smoothed" (with ``smooth``); NaN in gaps; empty
        without ``keep_outputs``.
    metrics : :class:`~vgyro_gui.core.fusion.metrics.OutputMetrics` of "mean", "vg1", "vg2" and every key
        of ``outputs``.
    comparison : how the comparison methods were built (weights, Gauss-Markov states, models), or
        ``None`` without ``compare``.
    missing_rows, missing_cells : rows with no gyro measured, and single missing values in rows with
        some (gaps, NaN in ``fused``).
    tradeoff : the trade-off sweep (with ``FusionOptions.tradeoff``), else ``None``.
    """

    names: tuple[str, ...]
    rate_hz: float
    samples: int
    warmup_samples: int
    fused: np.ndarray
    mean: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray
    single_std: tuple[float, ...]
    mean_std: float
    vg1_std: float
    vg2_std: float
    ratio: float
    arma: ArmaFit
    arma_selection: str
    arma_scores: dict[tuple[int, int], float]
    omega_std: float
    omega_std_source: str
    quantization_in_r: bool
    terms: tuple[GyroTermsUsed, ...]
    correlation: np.ndarray
    correlation_given: bool
    vg1_model: LinearGaussianModel
    vg2_model: LinearGaussianModel
    allan: dict[str, AllanResult]
    dynamic: DynamicCheck | None
    vg1_bandwidth_hz: float = float("nan")
    vg2_bandwidth_hz: float = float("nan")
    vg2_omega_std: float = float("nan")
    bandwidth_hz: float = float("nan")
    outputs: dict[str, np.ndarray] = field(default_factory=dict)
    metrics: dict[str, OutputMetrics] = field(default_factory=dict)
    comparison: Comparison | None = None
    missing_rows: int = 0
    missing_cells: int = 0
    tradeoff: Tradeoff | None = None
