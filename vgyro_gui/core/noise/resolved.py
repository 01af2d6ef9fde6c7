"""Does the record hold enough of a term's slope? Bias instability on short records.

A joint fit can "identify" bias instability (B) on a record of a few seconds: the curve bends a little
at its last taus (a filter's tail, a tone, plain scatter) and a flat term buys that bend at a
significant chi-square gain (432 ± 51 deg/h on 5 s of an ADIS16405). B is a floor: the record holds
its slope only if the Allan deviation somewhere rises off the white-noise slope toward it. So B stays
identified only if some pair of fitted points (any two: a long baseline resolves a slow bend) has a
log-log slope above -1/2 by more than ``quality.Z_SLOPE`` of its sigma under white noise (the
one-sided test of the sensor-bandwidth cut, with the correlation of the estimates). On a record
long enough to reach the floor the slopes there are near 0 with a small sigma, and the test passes
by far; otherwise B becomes not identified, with its 2-sigma upper bound (``value + 2
sigma``), and the fit names it in :attr:`JointFit.unresolved`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vgyro_gui.core.allan.covariance import correlation_for
from vgyro_gui.core.noise.quality import Z_SLOPE
from vgyro_gui.core.noise.range_fit import sampling_rate, usable_points
from vgyro_gui.core.noise.terms import TERM_INFO, Coefficient

_WHITE = TERM_INFO["angle_random_walk"]


def rises_off_white_noise(allan, tau_lo: float, tau_hi: float) -> bool:
    """Whether two of the usable points within ``tau_lo..tau_hi`` [s] (any two, not only neighbours: a
    long baseline resolves a slow bend) have a log-log slope above the white-noise slope by more than
    ``Z_SLOPE`` of its sigma (under white noise, with the correlation of the estimates)."""
    idx = usable_points(allan)
    idx = idx[(allan.tau[idx] >= tau_lo * (1 - 1e-9)) & (allan.tau[idx] <= tau_hi * (1 + 1e-9))]
    if idx.size < 2:
        return False
    x, y = np.log(allan.tau[idx]), np.log(allan.adev[idx])
    var = 1.0 / (2.0 * allan.edf[idx])  # var(ln adev)
    rho = correlation_for(allan.m[idx], sampling_rate(allan)).pure_term("angle_random_walk")
    i, j = np.triu_indices(idx.size, k=1)
    slope = (y[j] - y[i]) / (x[j] - x[i])
    sd = np.sqrt(np.maximum(var[i] + var[j] - 2.0 * rho[i, j] * np.sqrt(var[i] * var[j]), 0.0)) / (
        x[j] - x[i]
    )
    return bool(np.any(slope - _WHITE.slope > Z_SLOPE * np.maximum(sd, 1e-12)))


def resolved(allan, fit):
    """``fit`` with bias instability not identified when the record does not hold its slope."""
    b = fit.terms.bias_instability
    if not b.identified or rises_off_white_noise(allan, float(fit.tau[0]), float(fit.tau[-1])):
        return fit
    bound = Coefficient(None, None, b.value + 2.0 * b.sigma, b.unit)
    return replace(fit, terms=replace(fit.terms, bias_instability=bound), unresolved=("bias_instability",))
