"""Suggest tau ranges where one noise term dominates: they seed the Allan tab's range-fit panel.

Between each pair of neighbouring taus the local log-log slope of the Allan deviation is compared
with the five slopes -1, -1/2, 0, +1/2, +1. Its uncertainty comes from the two points'
``var(ln adev) = 1/(2 edf)`` and their correlation under that slope's noise type (neighbouring
overlapping estimates share most of their samples, which makes the slope far better determined than
independent points would). A pair is assigned the slope closest in sigmas, if within
:data:`BAND_SIGMAS`; runs of pairs with the same slope become segments.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.allan.covariance import correlation_for
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS

#: half-width of the confidence band of a local slope, in sigmas (95 %)
BAND_SIGMAS = 2.0
#: fewest neighbouring pairs (points - 1) that make a segment
MIN_PAIRS = 2
#: denser grids are thinned to at most this many points (log-spaced grids stay log-spaced)
_MAX_POINTS = 64


@dataclass(frozen=True)
class TauRange:
    """One term's tau range [s]: where a suggestion found its slope, or where a user fits it.

    The one tau-range type of the program: the suggestions (``enabled`` True), the Allan tab's
    per-gyro ranges (``enabled`` says whether the term is fitted) and the sessions all use it.
    """

    term: str
    tau_min: float
    tau_max: float
    enabled: bool = True

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form (``vgyro analyze --json`` segments)."""
        return {"term": self.term, "tau_min_s": self.tau_min, "tau_max_s": self.tau_max}

    def moved(self, tau_min: float, tau_max: float) -> TauRange:
        """The same term and state over a new range [s]."""
        return TauRange(self.term, float(tau_min), float(tau_max), self.enabled)

    def switched(self, enabled: bool) -> TauRange:
        """The same range, fitted or not."""
        return TauRange(self.term, self.tau_min, self.tau_max, bool(enabled))


def local_slopes(allan) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Local log-log slopes between neighbouring usable points and their sigma under each term.

    Returns
    -------
    idx : indices into ``allan`` of the points used (thinned to at most 64).
    slopes : slope between ``idx[k]`` and ``idx[k + 1]``.
    sigmas : term name -> 1-sigma of each slope if that term alone were present.
    """
    if allan.edf is None:
        raise ValueError("segment suggestion needs the EDF: call allan_deviation(..., confidence=True)")
    ok = np.flatnonzero(np.isfinite(allan.adev) & (allan.adev > 0) & np.isfinite(allan.edf) & (allan.edf > 0))
    if ok.size > _MAX_POINTS:
        ok = ok[np.unique(np.round(np.linspace(0, ok.size - 1, _MAX_POINTS)).astype(int))]
    if ok.size < 2:
        return ok, np.empty(0), {name: np.empty(0) for name in TERMS}
    x, y = np.log(allan.tau[ok]), np.log(allan.adev[ok])
    dx = np.diff(x)
    slopes = np.diff(y) / dx
    var = 1.0 / (2.0 * allan.edf[ok])
    corr = correlation_for(allan.m[ok], float(allan.m[0] / allan.tau[0]))
    sigmas = {}
    for name in TERMS:
        rho = np.diag(corr.pure_term(name), 1)
        v = var[:-1] + var[1:] - 2.0 * rho * np.sqrt(var[:-1] * var[1:])
        sigmas[name] = np.sqrt(np.maximum(v, 0.0)) / dx
    return ok, slopes, sigmas


def suggest_segments(allan, tau_min: float | None = None) -> list[TauRange]:
    """Tau ranges where the local slope stays within its band of one term's slope, in tau order.

    Parameters
    ----------
    allan : an ``AllanResult`` of a rate, with confidence intervals.
    tau_min : only taus from this one [s] (the joint fit's first, past the sensor's bandwidth).

    Returns
    -------
    list of TauRange
        Possibly empty (a short or noisy record), never overlapping.
    """
    idx, slopes, sigmas = local_slopes(allan)
    labels: list[str | None] = []
    for k, slope in enumerate(slopes):
        z = {name: abs(slope - TERM_INFO[name].slope) / max(sigmas[name][k], 1e-12) for name in TERMS}
        best = min(z, key=z.__getitem__)
        early = tau_min is not None and allan.tau[idx[k]] < tau_min * (1 - 1e-9)
        labels.append(best if z[best] <= BAND_SIGMAS and not early else None)
    segments = []
    start = 0
    for k in range(1, len(labels) + 1):
        if k == len(labels) or labels[k] != labels[start]:
            label = labels[start]
            if label is not None and k - start >= MIN_PAIRS:
                segments.append(TauRange(label, float(allan.tau[idx[start]]), float(allan.tau[idx[k]])))
            start = k
    return segments
