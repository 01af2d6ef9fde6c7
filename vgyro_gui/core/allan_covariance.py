"""Correlation between overlapping Allan variance estimates at different averaging factors.

Overlapping Allan variances at neighbouring taus are computed from the same samples, so their errors
are strongly correlated (about 0.6 between octave neighbours for white rate noise, more for random
walk). A least-squares fit that treats them as independent underestimates its uncertainty. This
module gives the correlation matrix of the estimates for a power-law noise model, so that the fits
can use generalised least squares.

Method (large-N limit). The overlapping estimate at averaging factor m is a quadratic form
``avar_m = mean_k z_m(k)^2`` of the filtered rate ``z_m = h_m * y`` with
``|H_m(f)|^2 = 2 sin^4(pi m f) / (m^2 sin^2(pi f))`` (f in cycles per sample). For a Gaussian process
with two-sided PSD S(f), ``Cov(avar_i, avar_j) ~ (2 / n) sum_d C_ij(d)^2 = (2 / n) int |H_i|^2 |H_j|^2
S^2 df`` (Parseval), so the correlation is ``int G_i G_j / sqrt(int G_i^2 int G_j^2)`` with
``G = |H|^2 S``. The variances themselves come from Greenhall's EDF (which handles the edge effects
at long tau); only the correlation comes from here.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from vgyro_gui.core.noise_terms import TERM_INFO, TERMS

#: frequency points per period of the fastest filter response; 8 keeps correlations within ~1e-3
_POINTS_PER_PERIOD = 8
_MIN_POINTS = 4096
_CHUNK = 1 << 14


def _frequency_grid(m_max: int) -> tuple[np.ndarray, float]:
    """Midpoint grid on (0, 1/2) cycles/sample fine enough for ``|H_m|^2`` up to ``m_max``."""
    n_f = max(_MIN_POINTS, _POINTS_PER_PERIOD * int(m_max) // 2)
    df = 0.5 / n_f
    return (np.arange(n_f) + 0.5) * df, df


def _filter_power(m: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``|H_m(f)|^2`` of the overlapping Allan variance filter, shape (len(m), len(f))."""
    out = np.empty((len(m), len(f)))
    denom = np.sin(np.pi * f) ** 2
    for row, mi in zip(out, np.asarray(m, dtype=float)):
        np.multiply(f, np.pi * mi, out=row)
        np.sin(row, out=row)
        np.square(row, out=row)
        np.square(row, out=row)
        row /= denom
        row *= 2.0 / mi**2
    return out


def _psd_shapes(f: np.ndarray) -> dict[str, np.ndarray]:
    """Rate PSD shapes (two-sided, per sample) of the four stochastic terms, unnormalised."""
    s2 = (2.0 * np.sin(np.pi * f)) ** 2
    return {
        "quantization": s2,  # white phase (angle) noise
        "angle_random_walk": np.ones_like(f),  # white rate noise
        "bias_instability": 1.0 / f,  # flicker rate noise
        "rate_random_walk": 1.0 / s2,  # random-walk rate noise
    }


class AvarCorrelation:
    """Correlation of overlapping Allan variance estimates at fixed averaging factors ``m``.

    ``S^2`` is a quadratic form in the model's squared coefficients, so the Gram matrix
    ``int G_i G_j df`` is ``sum_ab c_a c_b M_ab`` with ``M_ab = int |H_i|^2 |H_j|^2 s_a s_b df`` for
    the PSD shapes ``s_a``. The ten ``M_ab`` are computed once (the costly part); a fit that iterates
    over noise models, or several gyros sampled alike, then gets each matrix almost for free.

    Parameters
    ----------
    m : averaging factors (samples), 1-D, positive.
    rate_hz : sampling rate [Hz].
    """

    def __init__(self, m: np.ndarray, rate_hz: float) -> None:
        self.m = np.asarray(m, dtype=float)
        f, df = _frequency_grid(int(self.m.max()))
        # normalise each PSD shape where the grid's low-frequency edge does not bias the flicker level
        m_ref = max(1.0, float(self.m.max()) / 4.0)
        h2_ref = _filter_power(np.array([m_ref]), f)[0]
        scales = {}
        for name, shape in _psd_shapes(f).items():
            spectral = 2.0 * np.sum(shape * h2_ref) * df
            scales[name] = TERM_INFO[name].avar_basis(np.array([m_ref / rate_hz]))[0] / spectral
        self._index = [TERMS.index(name) for name in scales]
        k, n = len(self.m), len(scales)
        gram = np.zeros((n * k, n * k))
        for start in range(0, len(f), _CHUNK):  # chunks of the grid keep the work arrays small
            fc = f[start : start + _CHUNK]
            h2 = _filter_power(self.m, fc)
            w = np.concatenate([h2 * (scales[name] * shape) for name, shape in _psd_shapes(fc).items()])
            gram += w @ w.T
        self._gram = gram.reshape(n, k, n, k).transpose(0, 2, 1, 3)

    def matrix(self, coef2: np.ndarray) -> np.ndarray:
        """Correlation matrix (len(m), len(m)) with a unit diagonal; the identity for a null model.

        ``coef2``: squared coefficients in second units, in :data:`TERMS` order (Q^2 [deg^2], N^2
        [(deg/s)^2 s], B^2 [(deg/s)^2], K^2 [(deg/s)^2 / s], R^2). The rate ramp is deterministic and
        adds no estimation noise, so it is left out.
        """
        c = np.maximum(np.asarray(coef2, dtype=float)[self._index], 0.0)
        gram = np.einsum("a,b,abij->ij", c, c, self._gram)
        d = np.sqrt(np.diag(gram))
        if not np.all(d > 0):
            return np.eye(len(self.m))
        corr = gram / np.outer(d, d)
        np.fill_diagonal(corr, 1.0)
        return corr

    def pure_term(self, name: str) -> np.ndarray:
        """Correlation matrix when only the term ``name`` is present.

        The rate ramp (deterministic) is treated like rate random walk, its nearest stochastic neighbour.
        """
        if name == "rate_ramp":
            name = "rate_random_walk"
        coef2 = np.zeros(len(TERMS))
        coef2[TERMS.index(name)] = 1.0
        return self.matrix(coef2)


@lru_cache(maxsize=16)
def _cached(m: tuple[float, ...], rate_hz: float) -> AvarCorrelation:
    return AvarCorrelation(np.array(m), rate_hz)


def correlation_for(m: np.ndarray, rate_hz: float) -> AvarCorrelation:
    """A shared :class:`AvarCorrelation` for ``m`` and ``rate_hz`` (the gyros of a recording share one)."""
    return _cached(tuple(float(v) for v in np.asarray(m)), float(rate_hz))
