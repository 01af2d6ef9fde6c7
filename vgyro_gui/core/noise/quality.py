"""Does a noise model describe the curve? Goodness of fit, the curve's band, the sensor's bandwidth.

Rejection threshold
    A fit is rejected when the p-value of its chi-square (the upper tail of the chi-square
    distribution with its degrees of freedom) is below :data:`P_REJECT` = 0.001: a model that is
    right is then rejected once in a thousand fits, and a metrologist's 3-sigma doubt (two-sided
    3.3 sigma) is needed to reject it. The same level sets the curve's band (:data:`Z_BAND`, the
    two-sided 99.9 % limits of each point) and the one-sided slope test of the bandwidth
    (:data:`Z_SLOPE`). Nothing here is tuned to a recording: all three follow from that one level.

Consequences of a rejection (in :func:`~vgyro_gui.core.noise.fit.fit_joint`)
    The uncertainties are scaled by ``sqrt(chi2 / dof)`` (the quasi-likelihood dispersion, as a
    least-squares fit with unknown error scale does) and the detection and bound thresholds by
    ``chi2 / dof``; an identified term whose own contribution lies above the curve's band where it
    dominates the model is left out (not identified, with the band's upper bound instead).

Sensor bandwidth
    The Allan variance of any sum of the IEEE power laws is convex in log-log (``ln sum c_k tau^p_k``
    is a log-sum-exp of linear functions), so its local slope never decreases with tau. A real
    sensor's output filter breaks that at the shortest taus: it removes white noise above its
    bandwidth, so the curve first falls more slowly than tau^-1/2 and only then takes the
    white-noise slope. :func:`bandwidth_cut` looks at the leading pairs of points that are shallower
    than -1/2 by more than :data:`Z_SLOPE` of their sigma (the sigma under white noise, with the
    correlation of the estimates): the last of them whose slope exceeds the next pair's by more
    than :data:`Z_SLOPE` sigmas (a slope that decreases: impossible for the IEEE model) ends the
    bent region, and the taus up to it are left out of the joint fit. A filter also removes power
    well past its time constant (filtered white noise is ``N^2/tau (1 - 3 Tc / (2 tau))`` there,
    IEEE's Markov term, a slope that creeps down to -1/2): the joint fit models that tail
    (``output_filter_time_constant``), and when the fit is still rejected with its shortest tau
    *below* the model's band (missing power, as a filter makes; never above), that tau is left out
    too, one at a time, while at least half of the points remain; if that
    never makes the fit acceptable, only the slope test's cut is kept (the misfit is then not the
    filter's, and the note says the fit is poor). Curves without filtering (the simulator's
    presets, quantization included: its slope -1 rises to -1/2, as the model's may) fit, and
    nothing is cut.
"""

from __future__ import annotations

from dataclasses import dataclass
from statistics import NormalDist

import numpy as np

from vgyro_gui.core.noise.segments import local_slopes

#: the chi-square (-2 ln L) a term must gain to enter the joint model: a one-sided 2-sigma detection
#: for a coefficient bounded at 0 (the selection's threshold, scaled by chi2 / dof when rejected)
DETECTION_CHI2 = 4.0
#: a model whose chi-square has a p-value below this is rejected
P_REJECT = 1e-3
#: the curve's band: each point's two-sided (1 - P_REJECT) limits, in sigmas of its log
Z_BAND = NormalDist().inv_cdf(1.0 - P_REJECT / 2.0)  # the standard library: no scipy at import
#: one-sided test of a local slope against the white-noise slope, in sigmas
Z_SLOPE = NormalDist().inv_cdf(1.0 - P_REJECT)
_WHITE_SLOPE = -0.5
#: a tone's Allan variance peaks at tau = TONE_PEAK / f0 (sin^4(x) / x^2 is largest at x = 1.1656)
TONE_PEAK = 1.1656 / np.pi


def p_value(chi2: float, dof: int) -> float:
    """Upper-tail probability of ``chi2`` for ``dof`` degrees of freedom (NaN without dof)."""
    import scipy.stats

    if dof <= 0 or not np.isfinite(chi2):
        return float("nan")
    return float(scipy.stats.chi2.sf(chi2, dof))


def dispersion(chi2: float, dof: int) -> float:
    """``chi2 / dof`` when the fit is rejected (p < :data:`P_REJECT`) and that exceeds 1, else 1."""
    p = p_value(chi2, dof)
    if np.isfinite(p) and p < P_REJECT:
        return max(1.0, chi2 / dof)
    return 1.0


def longest_run(ok: np.ndarray) -> tuple[int, int] | None:
    """``(first, last)`` indices (inclusive) of the longest run of True in ``ok``; None if none."""
    best, start = None, None
    for k, flag in enumerate(list(ok) + [False]):
        if flag and start is None:
            start = k
        elif not flag and start is not None:
            if best is None or k - 1 - start > best[1] - best[0]:
                best = (start, k - 1)
            start = None
    return best


@dataclass(frozen=True)
class BandwidthCut:
    """The short taus a sensor's output filter bends: points before ``first`` are left out.

    Attributes
    ----------
    first : index (into the AllanResult) of the first point kept.
    tau_s : its tau [s]; taus below it are left out.
    reason : why, in words (the slope test or the residual of the refit).
    """

    first: int
    tau_s: float
    reason: str

    def note(self, name: str, tones: tuple = ()) -> str:
        """The note a user reads about this cut; ``tones`` (found in the spectrum) whose Allan
        variance peaks (at ``tau = 0.37 / f0``, the maximum of ``sin^4(x) / x^2`` at ``x = pi f0 tau``)
        among the taus left out are named as their cause instead of the filter (a tone's Allan
        variance bends the short taus as a filter does)."""
        inside = [t for t in tones if TONE_PEAK / t.frequency_hz < self.tau_s]
        tone_hz = ", ".join(f"{t.frequency_hz:.3g}" for t in inside)
        cause = (
            f"the tone{'s' if len(inside) > 1 else ''} at {tone_hz} Hz"
            if inside
            else "the sensor's output filter"
        )
        return (
            f"{name}: sensor bandwidth: taus below {self.tau_s:.3g} s left out of the joint fit "
            f"({self.reason}: {cause})"
        )


def bandwidth_cut(allan) -> BandwidthCut | None:
    """The leading taus bent by the sensor's output filter by the slope test (see the module
    docstring), or None. ``allan``: an ``AllanResult`` with confidence intervals (octave grid)."""
    idx, slopes, sigmas = local_slopes(allan)
    if slopes.size < 2:
        return None
    sigma = np.maximum(sigmas["angle_random_walk"], 1e-12)
    shallow = (slopes - _WHITE_SLOPE) / sigma > Z_SLOPE
    last = None
    for k in range(slopes.size - 1):
        if not shallow[k]:
            break
        if slopes[k] - slopes[k + 1] > Z_SLOPE * np.hypot(sigma[k], sigma[k + 1]):
            last = k
    if last is None:
        return None
    return BandwidthCut(
        int(idx[last + 1]),
        float(allan.tau[idx[last + 1]]),
        f"the Allan deviation's slope falls from {slopes[last]:+.2f} to {slopes[last + 1]:+.2f} at "
        f"{allan.tau[idx[last + 1]]:.3g} s, shallower than white noise's -1/2 before it",
    )


def model_residuals(allan, joint) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(tau [s], residual, lo, hi)``: an Allan deviation (``AllanResult``) and its bounds against a
    joint model (``JointFit``), in % of the model, over the taus the model was fitted on (the Allan
    tab draws them under the plot)."""
    fitted = (allan.tau >= joint.tau[0] * (1 - 1e-9)) & (allan.tau <= joint.tau[-1] * (1 + 1e-9))
    model = joint.model_adev(allan.tau[fitted])
    with np.errstate(divide="ignore", invalid="ignore"):
        return tuple(
            [allan.tau[fitted]]
            + [100.0 * (np.asarray(v, float)[fitted] / model - 1.0) for v in (allan.adev, allan.lo, allan.hi)]
        )
