"""Does the record hold enough of a term's slope? Bias instability on short records.

A joint fit can "identify" bias instability (B) on a record of a few seconds: the curve bends a little
at its last taus (a filter's tail, a tone, plain scatter) and a flat term buys that bend at a
significant chi-square gain (432 ± 51 deg/h on 5 s of an ADIS16405). B is a floor: the record holds
its slope only if the Allan deviation somewhere rises off the white-noise slope toward it. So B stays
identified only if some pair of neighbouring fitted points has a local slope above -1/2 by more than
``quality.Z_SLOPE`` of its sigma under white noise (the one-sided test of the sensor-bandwidth cut,
with the correlation of the estimates; :func:`~vgyro_gui.core.noise.segments.local_slopes`). On a
record long enough to reach the floor the slopes there are near 0 with a small sigma, and the test
passes by far; otherwise B becomes not identified, with its 2-sigma upper bound (``value + 2
sigma``), and the fit names it in :attr:`JointFit.unresolved`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vgyro_gui.core.noise.quality import Z_SLOPE
from vgyro_gui.core.noise.segments import local_slopes
from vgyro_gui.core.noise.terms import TERM_INFO, Coefficient

_WHITE = TERM_INFO["angle_random_walk"]


def rises_off_white_noise(allan, tau_lo: float, tau_hi: float) -> bool:
    """Whether a pair of neighbouring points within ``tau_lo..tau_hi`` [s] has a local slope above the
    white-noise slope by more than ``Z_SLOPE`` of its sigma."""
    idx, slopes, sigmas = local_slopes(allan)
    if slopes.size == 0:
        return False
    tau = allan.tau[idx]
    inside = (tau[:-1] >= tau_lo * (1 - 1e-9)) & (tau[1:] <= tau_hi * (1 + 1e-9))
    z = (slopes - _WHITE.slope) / np.maximum(sigmas["angle_random_walk"], 1e-12)
    return bool(np.any(inside & (z > Z_SLOPE)))


def resolved(allan, fit):
    """``fit`` with bias instability not identified when the record does not hold its slope."""
    b = fit.terms.bias_instability
    if not b.identified or rises_off_white_noise(allan, float(fit.tau[0]), float(fit.tau[-1])):
        return fit
    bound = Coefficient(None, None, b.value + 2.0 * b.sigma, b.unit)
    return replace(fit, terms=replace(fit.terms, bias_instability=bound), unresolved=("bias_instability",))
