"""The flags a coefficient carries into every export (CSV ``flags`` column, JSON, Kalibr comments),
defined once.

:data:`BOUND`
    Not identified: only its 2-sigma upper bound is known (an upper limit, not a measurement).
:data:`FIT_REJECTED`
    Its fit is rejected (p below ``core.noise.quality.P_REJECT``): the model does not describe the
    curve, the sigmas are scaled up.
:data:`STUCK`, :data:`CLIPPED`
    The gyro had stuck runs (or a single value) / samples at a rail (``core.stuck``): its noise is
    partly not the sensor's.
:data:`DOUBTFUL`
    Its 1-sigma is more than :data:`DOUBTFUL_SIGMA_SHARE` (1/2) of its value: the 2-sigma interval
    reaches zero, so the term is barely told from none (for a fusion output: its 1-sigma rests on
    too few independent samples, ``core.fusion.metrics``).
:data:`MOTION`
    The analysed samples include motion stretches (``core.motion``; ``--segment static`` leaves them
    out): rotation adds to the Allan deviation at long taus.

A cell of flags is written ``"bound; fit rejected"`` (:func:`flags_text`), in :data:`FLAGS` order.
"""

from __future__ import annotations

from collections.abc import Iterable

BOUND = "bound"
FIT_REJECTED = "fit rejected"
STUCK = "stuck samples"
CLIPPED = "clipped samples"
DOUBTFUL = "doubtful"
MOTION = "motion"
#: every flag, in the order they are written
FLAGS = (BOUND, FIT_REJECTED, STUCK, CLIPPED, DOUBTFUL, MOTION)
#: one line per flag for a legend (a tooltip, a file's comments)
MEANING = {
    BOUND: "not identified: the 2-sigma upper bound, an upper limit and not a measurement",
    FIT_REJECTED: "the fit is rejected (the model does not describe the curve; sigmas scaled up)",
    STUCK: "the gyro has stuck samples (runs of one value): part of its noise is not the sensor's",
    CLIPPED: "the gyro has samples at a rail (clipped): part of its noise is not the sensor's",
    DOUBTFUL: "the 1-sigma is over half the value: barely told from zero",
    MOTION: "the samples analysed include motion, which adds to the long-tau deviation",
}
#: a 1-sigma above this share of the value flags it as doubtful (2 sigma then reaches zero)
DOUBTFUL_SIGMA_SHARE = 0.5


def ordered(flags: Iterable[str]) -> tuple[str, ...]:
    """``flags`` without repeats, in :data:`FLAGS` order (ValueError on an unknown one)."""
    given = set(flags)
    unknown = given - set(FLAGS)
    if unknown:
        raise ValueError(f"unknown flags {sorted(unknown)}; known: {', '.join(FLAGS)}")
    return tuple(f for f in FLAGS if f in given)


def coefficient_flags(coefficient, *others: Iterable[str]) -> tuple[str, ...]:
    """A ``Coefficient``'s own flags (:data:`BOUND`, :data:`DOUBTFUL`) with ``others`` (its fit's and
    its gyro's, from :func:`gyro_flags`)."""
    own = []
    if coefficient is not None:
        if coefficient.value is None and coefficient.upper_bound is not None:
            own.append(BOUND)
        sigma = coefficient.sigma
        if (
            coefficient.value is not None
            and sigma is not None
            and sigma > DOUBTFUL_SIGMA_SHARE * abs(coefficient.value)
        ):
            own.append(DOUBTFUL)
    return ordered([*own, *(f for group in others for f in group)])


def gyro_flags(quality, gyro: int, fit_rejected: bool = False) -> tuple[str, ...]:
    """The flags every coefficient of gyro column ``gyro`` carries: its fit rejected, stuck or
    clipped samples and motion in the samples used, from a ``core.gridded.DataQuality`` (None: none
    known)."""
    flags = [FIT_REJECTED] if fit_rejected else []
    if quality is not None:
        stuck = quality.stuck
        if stuck is not None:
            if any(r.gyro == gyro for r in stuck.runs) or gyro in stuck.constant:
                flags.append(STUCK)
            if any(r.gyro == gyro for r in stuck.rails):
                flags.append(CLIPPED)
        motion = quality.motion
        if motion is not None and motion.count and quality.segment != "static":
            flags.append(MOTION)
    return ordered(flags)


def flags_text(flags: Iterable[str]) -> str:
    """``"bound; fit rejected"`` ("" for none): a CSV cell, a comment."""
    return "; ".join(ordered(flags))


def analysis_flags(result) -> dict[str, dict[str, tuple[str, ...]]]:
    """gyro -> term -> the flags of each joint-fit coefficient of a ``RecordingAnalysis`` (its own,
    its fit's, its gyro's: :func:`coefficient_flags`, :func:`gyro_flags`)."""
    quality = getattr(result, "quality", None)
    return {
        g.name: {
            name: coefficient_flags(g.joint.terms[name], gyro_flags(quality, i, g.joint.rejected))
            for name in g.joint.terms.to_dict()
        }
        for i, g in enumerate(result.gyros)
    }


def range_fit_flags(fit) -> tuple[str, ...]:
    """The flags of a ``RangeFit``'s coefficient (its own, and its slope rejected)."""
    return coefficient_flags(fit.coefficient, [FIT_REJECTED] if fit.rejected else [])


def fusion_term_flags(terms) -> dict[str, tuple[str, ...]]:
    """ "N", "K", "Q" -> the flags of one gyro's terms as a fusion used them (a ``GyroTermsUsed``):
    :data:`BOUND` where its source is the 2-sigma upper bound, :data:`FIT_REJECTED` from a rejected
    joint fit."""
    rejected = [FIT_REJECTED] if terms.fit_rejected else []
    return {
        symbol: ordered([*([BOUND] if source == "upper bound" else []), *rejected])
        for symbol, source in terms.sources.items()
    }


def output_flags(metrics) -> tuple[str, ...]:
    """The flags of a fusion output's figures (an ``OutputMetrics``): :data:`DOUBTFUL` when its
    1-sigma rests on too few independent samples."""
    return (DOUBTFUL,) if metrics.doubtful else ()
