"""The range fit: a line of one IEEE Std 952 term's slope through the Allan deviation over a tau range.

A line of fixed slope through the Allan deviation in log-log over a chosen tau range, read at the
IEEE point of the term. The level is the mean of the points' levels ``ln adev + 1/(2 edf) - slope
ln tau`` weighted by ``1/var(ln adev) = 2 edf``, so the line always lies within the points it
was fitted to. (The GLS mean with the full covariance would be a little more efficient, but with
points correlated at 0.9 it extrapolates: a K fit over three octaves of the sample recording
landed at 276 when the points said 146 to 245.) The correlation of that pure noise type between
the taus gives the level's variance, ``w^T C w``, which therefore does not shrink as points are
added at ever closer taus, and the chi-square that tests the slope (GLS, ``n - 1`` dof).

Goodness of fit: the chi-square's p-value for ``n - 1`` dof; below
:data:`~vgyro_gui.core.noise.quality.P_REJECT` the slope is rejected and the sigma is scaled by
``sqrt(chi2 / dof)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.allan.covariance import correlation_for
from vgyro_gui.core.noise.quality import P_REJECT, dispersion, p_value
from vgyro_gui.core.noise.terms import Coefficient, term
from vgyro_gui.errors import DataError

#: at most this many points enter a range fit (denser grids are thinned log-uniformly)
_MAX_RANGE_POINTS = 48


def usable_points(allan) -> np.ndarray:
    """Indices of the points with a finite positive deviation and an EDF."""
    if allan.edf is None:
        raise ValueError("noise fits need the EDF: call allan_deviation(..., confidence=True)")
    ok = np.isfinite(allan.adev) & (allan.adev > 0) & np.isfinite(allan.edf) & (allan.edf > 0)
    return np.flatnonzero(ok)


def sampling_rate(allan) -> float:
    """The sampling rate [Hz] of an ``AllanResult`` (m / tau)."""
    return float(allan.m[0] / allan.tau[0])


@dataclass(frozen=True)
class RangeFit:
    """Result of :func:`fit_range`: a fixed-slope line through the Allan deviation.

    Attributes
    ----------
    term : the term's name; ``tau_min``, ``tau_max`` : the range asked [s].
    coefficient : the term's coefficient (customary units) with its 1-sigma.
    level : the line is ``adev = level * tau^slope`` (adev in deg/s, tau in s).
    n_points : points used; ``chi2`` : GLS chi-square of the log residuals about the best level
        (about ``n_points - 1`` when the slope fits the data).
    line_tau, line_adev : two points [s], [deg/s] that draw the line over the range.
    p_value : upper-tail probability of ``chi2`` for ``n_points - 1`` dof; below ``quality.P_REJECT``
        the slope is rejected (:attr:`rejected`) and the sigma is scaled by ``sqrt(chi2 / dof)``.
    """

    term: str
    tau_min: float
    tau_max: float
    coefficient: Coefficient
    level: float
    n_points: int
    chi2: float
    line_tau: np.ndarray
    line_adev: np.ndarray
    p_value: float = float("nan")

    @property
    def dof(self) -> int:
        return self.n_points - 1

    @property
    def rejected(self) -> bool:
        """Whether the data reject the term's slope over the range (p below ``quality.P_REJECT``)."""
        return bool(np.isfinite(self.p_value) and self.p_value < P_REJECT)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary."""
        return {
            "term": self.term,
            "tau_min_s": self.tau_min,
            "tau_max_s": self.tau_max,
            "n_points": self.n_points,
            "chi2": self.chi2,
            "dof": self.dof,
            "p_value": self.p_value if np.isfinite(self.p_value) else None,
            "rejected": self.rejected,
            "coefficient": self.coefficient.to_dict(),
        }


def _thin(idx: np.ndarray, limit: int) -> np.ndarray:
    """At most ``limit`` of the indices, evenly spread in position (log-spaced taus stay log-spaced)."""
    if idx.size <= limit:
        return idx
    return idx[np.unique(np.round(np.linspace(0, idx.size - 1, limit)).astype(int))]


def fit_range(allan, term_name: str, tau_min: float, tau_max: float, *, correlated: bool = True) -> RangeFit:
    """Fit the line of ``term_name``'s slope to the points with ``tau_min <= tau <= tau_max``.

    Parameters
    ----------
    allan : an ``AllanResult`` of a rate in deg/s, with confidence intervals.
    term_name : one of :data:`TERMS`.
    tau_min, tau_max : the range [s], inclusive.
    correlated : use the correlation between taus (``False``: the naive weighted mean).

    Raises
    ------
    DataError
        When no usable point lies in the range.
    """
    t = term(term_name)
    lo_tau, hi_tau = sorted((float(tau_min), float(tau_max)))
    usable = usable_points(allan)
    inside = (allan.tau[usable] >= lo_tau * (1 - 1e-9)) & (allan.tau[usable] <= hi_tau * (1 + 1e-9))
    sel = _thin(np.flatnonzero(inside), _MAX_RANGE_POINTS)
    idx = usable[sel]
    if idx.size == 0:
        raise DataError(f"no Allan deviation point between tau = {lo_tau:g} s and {hi_tau:g} s")
    tau, edf = allan.tau[idx], allan.edf[idx]
    # ln of a chi-square estimate is biased low by about 1/edf (variance), 1/(2 edf) (deviation)
    y = np.log(allan.adev[idx]) + 1.0 / (2.0 * edf) - t.slope * np.log(tau)
    sd = np.sqrt(1.0 / (2.0 * edf))
    rate_hz = sampling_rate(allan)
    if correlated:  # computed on all usable points (shared with the joint fit and other ranges)
        corr = correlation_for(allan.m[usable], rate_hz).pure_term(term_name)[np.ix_(sel, sel)]
    else:
        corr = np.eye(idx.size)
    cov = corr * np.outer(sd, sd) + np.diag(1e-10 * sd**2)
    # the level: the EDF-weighted mean of the points' own levels, so the line lies among the points
    # (a GLS mean of strongly correlated points can land outside them); its variance: w^T C w
    w = 1.0 / sd**2
    w /= w.sum()
    ln_level = float(w @ y)
    var = float(w @ cov @ w)
    # goodness of fit of the slope: the GLS chi-square (minimised over the level, n - 1 dof)
    ones = np.ones(idx.size)
    gls = np.linalg.solve(cov, ones)
    resid = y - float(gls @ y) / float(gls.sum())
    chi2 = float(resid @ np.linalg.solve(cov, resid))
    level = float(np.exp(ln_level))
    value = t.coefficient_from_line(level)
    scale = np.sqrt(dispersion(chi2, int(idx.size) - 1))
    coefficient = Coefficient(value, value * np.sqrt(var) * scale, None, t.unit)
    line_tau = np.array([tau[0], tau[-1]])
    return RangeFit(
        term_name,
        lo_tau,
        hi_tau,
        coefficient,
        level,
        int(idx.size),
        chi2,
        line_tau,
        level * line_tau**t.slope,
        p_value(chi2, int(idx.size) - 1),
    )
