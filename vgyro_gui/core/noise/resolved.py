"""Does the record hold enough of bias instability's floor? A likelihood-ratio test of B.

A joint fit can "identify" bias instability (B) on a record of a few seconds: the curve bends a little
at its last taus (a warm-up drift, a tone, plain scatter) and a flat term buys that bend (432 ± 51
deg/h on 5 s of an ADIS16405, with no white noise in the model: B had taken N's place). The model
selection (``chi2 + 4 * terms``) compares every subset of the terms; this test asks, of the model it
chose, whether B is needed at all.

Evidence for B
    ``-2 ln`` of the likelihood ratio of the chosen model (with white noise N added when it lacks it)
    against the same model without B, both fitted in :mod:`~vgyro_gui.core.noise.fit` with the one
    covariance the fit uses for every subset, so the chi-square difference is the likelihood ratio
    statistic (divided by the dispersion ``chi2 / dof`` when the fit is rejected, as the selection's
    thresholds are scaled). The null model keeps white noise because every gyro has it: a floor must
    beat the white-noise slope, not a model that has nothing for the last taus.

Threshold (:data:`B_EVIDENCE_CHI2`)
    B squared is bounded at 0, so under the null (no floor) the statistic is the 50:50 mixture of 0
    and chi-square with 1 dof, and ``P(stat > z^2) = P(Z > z)``. At the project's one false-alarm
    level (``quality.P_REJECT`` = 0.001, the level of every other test) ``z = quality.Z_SLOPE`` = 3.09,
    so B stays identified when the statistic exceeds 9.55. Below it, B becomes not identified with
    its 2-sigma upper bound (``value + 2 sigma``) and the fit names it in :attr:`JointFit.unresolved`.

Flag: a floor or a rise?
    When B passes but a model without B (any of the other terms, rate random walk or rate ramp in its
    place) describes the curve within :data:`RIVAL_CHI2` (``quality.DETECTION_CHI2`` = 4, the
    selection's own threshold) of the best with B, the record does not tell a floor from a slow
    rise (a 1 h record just reaching a 3 deg/h floor, a warm-up bend): B stays identified and a note
    says so (:attr:`JointFit.b_rival_gain`).

Measured (1 h at 100 Hz, N = 0.356 deg/sqrt(h), seeds 0-9): B = 3 deg/h identified in 8 of 10 (one
falls short at 8.2, one is not chosen by the selection; 2 of the 8 flagged); B = 2 deg/h in 3 of 10
(the selection itself chooses B in only 5: the hour holds too little of a floor that meets N at
257 s); white noise with K = 0, 0.5, 2 deg/h^1.5: B chosen in 0 of 30. ADIS16405, 5, 10 and 30 s
slices (6 units, 3 axes, starts at 0, 10 and 25 min): B identified on 3 of 162 (all at the record's
start, a warm-up bend; one of them flagged), against 11 of 162 with the pairwise slope test this
replaced (Z = 3.09 on any pair of points).
"""

from __future__ import annotations

from dataclasses import replace

from vgyro_gui.core.noise.quality import DETECTION_CHI2, Z_SLOPE
from vgyro_gui.core.noise.terms import TERMS, Coefficient

#: -2 ln L a floor must gain over the model without it (one-sided, p = quality.P_REJECT)
B_EVIDENCE_CHI2 = Z_SLOPE**2
#: a model without B within this of the best with it (the selection's own threshold) flags B
RIVAL_CHI2 = DETECTION_CHI2
_N, _B = TERMS.index("angle_random_walk"), TERMS.index("bias_instability")
_RISES = {TERMS.index("rate_random_walk"), TERMS.index("rate_ramp")}


def b_evidence(fit_subset, fits: dict, active: list[int], n_terms: int) -> float:
    """``-2 ln`` likelihood ratio of the chosen terms ``active`` (with white noise added) against them
    without B; NaN when B is not chosen. ``fits``: ``{terms: (coef2, chi2)}`` of the subsets fitted,
    keys sorted with the tone columns (``>= n_terms``) last; ``fit_subset(terms) -> (coef2, chi2)``
    fits one that is not there."""
    if _B not in active:
        return float("nan")

    def chi2(terms: set[int]) -> float:
        key = tuple(sorted(k for k in terms if k < n_terms)) + tuple(k for k in active if k >= n_terms)
        return float(fits[key][1] if key in fits else fit_subset(list(key))[1])

    with_b = {*active, _N}
    return max(chi2(with_b - {_B}) - chi2(with_b), 0.0)


def rival_gain(fits: dict) -> float:
    """How much better (``-2 ln L``) the best fitted subset with B describes the curve than the best
    without it, whatever its other terms."""
    with_b = min(chi for terms, (_, chi) in fits.items() if _B in terms)
    without = min((chi for terms, (_, chi) in fits.items() if _B not in terms), default=float("inf"))
    return float(max(without - with_b, 0.0))


def floor_rival_gain(fits: dict) -> float:
    """How much worse (``-2 ln L``) the best fitted subset with B and without the rises (K, R)
    describes the curve than the best without B: small when a floor would do as well as a rise."""
    floor = min(
        (chi for terms, (_, chi) in fits.items() if _B in terms and not _RISES & set(terms)),
        default=float("inf"),
    )
    without = min((chi for terms, (_, chi) in fits.items() if _B not in terms), default=float("inf"))
    return float(max(floor - without, 0.0))


def resolved(fit):
    """``fit`` with bias instability not identified when its evidence is below :data:`B_EVIDENCE_CHI2`."""
    b = fit.terms.bias_instability
    if not b.identified or not fit.b_evidence < B_EVIDENCE_CHI2:
        return fit
    bound = Coefficient(None, None, b.value + 2.0 * b.sigma, b.unit)
    return replace(fit, terms=replace(fit.terms, bias_instability=bound), unresolved=("bias_instability",))
