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

Quadrature. The integrals are defined as midpoint sums over ``n = max(4096, 4 m_max)`` frequencies
on (0, 1/2). With ``k_m = |H_m|^2 / s2`` (``s2 = 4 sin^2 pi f``; ``k_m`` is a cosine polynomial of
degree 2m - 2) the integrand of a pair of taus is ``k_i k_j s2^p`` (p = 0..4) for white PM, white FM
and random-walk FM; with flicker FM it is ``k_i k_j s2^p / f`` (p = 1..3) or ``k_i k_j s2 (s2 /
f^2)``. A cosine polynomial of degree d is summed exactly by any grid of more than d / 2 points, so
each pair is summed on a grid of ``n' >= 4 m`` points for its larger m (nested powers of two), far
fewer than ``n`` for all but the longest taus. ``1/f`` and ``s2/f^2`` are not polynomials; on each
coarse grid they are replaced by the function whose cosine sums up to degree ``n'`` are those of the
fine grid (those sums in closed form, :func:`_flicker_sums`, then one inverse DCT per grid), which
makes the coarse sum equal to the fine one for any polynomial factor of degree up to ``n'``.
(``s2^2/f^2`` would vanish at f = 0 and lose digits at long taus; ``s2/f^2`` does not.) The pairs
with the longest taus, whose grids would not be much smaller, are summed on the fine grid itself.
The result is the fine-grid sum to rounding (1e-13). For the octave grid of 10^7 samples (22 taus,
8.4 M fine points) this takes 2.6-2.8 s where summing every pair on the fine grid took 7.8-8.1 s
(this 2-core machine, load 1.4), and the matrix products are cut into blocks small enough for
OpenBLAS to keep them on one thread (its threaded products stall when the machine is loaded).

Memory. Nothing of the fine grid's size is made: the fine sums run block by block, the flicker
sums are closed forms, and no coarse grid exceeds :data:`_COARSE_MAX` points (the longer taus are
summed on the fine grid). An overnight record (12 h at 1 kHz, 24 octave taus to m = 2^23, a fine
grid of 3.4e7 points) took 1.16 GB (tracemalloc) and 1.94 GB of RSS when the flicker sums were a DCT
of the fine samples; the result is the same to 1e-13 (the closed forms equal the DCT to 4e-14).
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict

import numpy as np

from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.core.progress import ProgressCallback, report, scaled

#: frequency points per period of the fastest filter response; 8 keeps correlations within ~1e-3
_POINTS_PER_PERIOD = 8
_MIN_POINTS = 4096
#: grid points handled at a time (keeps the work arrays in cache)
_CHUNK = 1 << 13
#: pairs whose coarse grid would have at least 1/_FINE_RATIO of the fine points are summed on the fine one
_FINE_RATIO = 4
#: largest coarse grid (points); pairs of longer taus are summed on the fine grid, block by block, so
#: that no array grows with the record (2^21 points: 17 MB arrays; an overnight record's longest taus)
_COARSE_MAX = 1 << 21
#: matrix products up to this many multiply-adds run on one thread in OpenBLAS (its threshold: 65536 * 4)
_SINGLE_THREAD_MNK = 1 << 18
#: the stochastic terms, in the order of :data:`TERMS`
_SHAPES = ("quantization", "angle_random_walk", "bias_instability", "rate_random_walk")
#: power of s2 = 4 sin^2(pi f) in G / k_m of each shape (bias instability: also 1/f)
_S2_POWER = {"quantization": 2, "angle_random_walk": 1, "bias_instability": 1, "rate_random_walk": 0}
#: weights W_c multiplying k_i k_j: s2^0..s2^4, then s2^1..s2^3 / f, then s2 (s2 / f^2)
_N_WEIGHTS = 9


def _fine_size(m_max: int) -> int:
    """Points of the midpoint grid on (0, 1/2) cycles/sample that defines the integrals."""
    return max(_MIN_POINTS, _POINTS_PER_PERIOD * int(m_max) // 2)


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


def _weight_index(a: str, b: str) -> int:
    """Which weight W_c (see :data:`_N_WEIGHTS`) the block of shapes ``a`` and ``b`` uses."""
    power = _S2_POWER[a] + _S2_POWER[b]
    flicker = (a == "bias_instability") + (b == "bias_instability")
    if flicker == 0:
        return power  # s2^power
    if flicker == 1:
        return 4 + power  # s2^power / f, power = 1..3
    return 8  # s2^2 / f^2


def _shape_scales(m_max: float, rate_hz: float, n_fine: int) -> np.ndarray:
    """Factor of each PSD shape making its Allan variance at a reference m its term's unit variance.

    Normalised on the fine grid of ``n_fine`` points where the grid's low-frequency edge does not bias
    the flicker level.
    """
    m_ref = max(1.0, m_max / 4.0)
    df = 0.5 / n_fine
    spectral = np.zeros(len(_SHAPES))
    for start in range(0, n_fine, _CHUNK * 8):
        f = (np.arange(start, min(start + _CHUNK * 8, n_fine)) + 0.5) * df
        h2_ref = _filter_power(np.array([m_ref]), f)[0]
        shapes = _psd_shapes(f)
        spectral += [2.0 * np.sum(shapes[name] * h2_ref) * df for name in _SHAPES]
    avar = [TERM_INFO[name].avar_basis(np.array([m_ref / rate_hz]))[0] for name in _SHAPES]
    return np.array(avar) / spectral


#: Gauss-Legendre nodes of each interval of the closed-form cosine sums (their integrands are analytic
#: over half a period: 24 nodes give them to rounding)
_GAUSS_NODES = 24


def _flicker_sums(n_fine: int, top: int) -> tuple[np.ndarray, np.ndarray]:
    """Cosine sums ``D(l)``, l = 0..top, of ``1/f`` and ``s2/f^2`` on the fine midpoint grid.

    ``D(l) = sum_k cos(2 pi l f_k) g(f_k)`` over ``f_k = (2k + 1) / (4 N)``, N = ``n_fine``: what a
    DCT-II of the N samples gives, in closed form, so that no array of the fine grid's size is made
    (memory ``O(top)``, whatever the record's length). With ``theta = pi l / (2 N)``, ``h = pi / (2 N)``:

    - ``1/f``: ``D1(l) = 4 N F(theta_l)``, ``F(theta) = sum_k cos((2k+1) theta) / (2k+1)``;
      ``F(0) = (psi(N + 1/2) - psi(1/2)) / 2`` and ``F' = -sin^2(N theta) / sin(theta)``, integrated
      interval by interval (Gauss-Legendre; ``sin^2(N theta)`` taken from its exact phase).
    - ``s2/f^2 = 4 sin^2(pi f) / f^2``: ``4 sin^2(pi f) cos(2 pi l f)`` is a second difference of
      cosines, so ``D2(l) = (4 N)^2 (2 G(theta) - G(theta + h) - G(theta - h))`` with
      ``G'' = -sin(2 N theta) / (2 sin theta)``, which is ``4 pi^2 (-1)^l int_0^1 (1 - s) sin(pi s)
      (-cos theta sin(h s)) / (sin(theta + h s) sin(theta - h s)) ds``.

    No sine is taken of the (l, node) grid: ``sin(phi)`` is ``sin(a) cos(h s) + cos(a) sin(h s)`` (two
    positive terms), and ``sin(theta + h s) sin(theta - h s) = sin^2 theta - sin^2(h s)``, which loses
    digits only where theta nears h s (l = 1, s near 1), where ``(1 - s) sin(pi s)`` vanishes with it. The
    same sums as the sines taken point by point to 2e-16 of the largest, 5x faster (0.32 -> 0.06 s for
    the 2^21 points and 2^18 + 1 sums of 8 h at 100 Hz, this machine: the correlation's 0.68-0.86 s
    became 0.50); both equal the DCT of the samples to about 1e-13 (tested).
    """
    from scipy.special import digamma

    n = float(n_fine)
    h = np.pi / (2.0 * n)
    x, w = np.polynomial.legendre.leggauss(_GAUSS_NODES)
    d1 = np.empty(top + 1)
    d2 = np.empty(top + 1)
    d1[0] = 0.5 * (digamma(n + 0.5) - digamma(0.5))
    s = (1.0 + x) / 2.0  # nodes on (0, 1)
    weight = w / 2.0
    sin_hs, cos_hs = np.sin(h * s), np.cos(h * s)
    phase = np.pi * (1.0 + x) / 4.0  # N phi less the multiple of pi / 2
    # D1's weights: sin^2(N phi) on an interval j - 1 even, cos^2 on an odd one, times the nodes' weights
    even, odd = np.sin(phase) ** 2 * weight * h, np.cos(phase) ** 2 * weight * h
    tail = sin_hs * (1.0 - s) * np.sin(np.pi * s) * weight  # D2's integrand less its theta factors
    sin2_hs = sin_hs**2
    running = d1[0]
    for start in range(0, top + 1, _CHUNK):
        l = np.arange(start, min(start + _CHUNK, top + 1))
        # D1: the integral of sin^2(N phi) / sin(phi) over interval j = l (phi from (l-1) h to l h)
        j = l[l >= 1]
        if j.size:
            a = h * (j - 1)
            inverse = 1.0 / (np.sin(a)[:, None] * cos_hs + np.cos(a)[:, None] * sin_hs)  # 1 / sin(a + h s)
            step = np.where((j - 1) % 2 == 0, inverse @ even, inverse @ odd)
            values = running - np.cumsum(step)
            d1[j] = values
            running = values[-1]
        theta = h * l
        integral = -np.cos(theta) * ((1.0 / (np.sin(theta)[:, None] ** 2 - sin2_hs)) @ tail)
        d2[l] = 4.0 * np.pi**2 * np.where(l % 2 == 0, 1.0, -1.0) * integral
    d1 *= 4.0 * n
    return d1, d2


class _CoarseGrid:
    """Trapezoid grid ``f_q = q / (2 n)``, q = 0..n, with the flicker weights projected onto it.

    Parameters
    ----------
    n : intervals on (0, 1/2), a power of two.
    n_fine : points of the fine midpoint grid whose sums this grid reproduces.
    d1, d2 : cosine sums (see :func:`_flicker_sums`) of ``1/f`` and ``s2/f^2`` on the fine grid.
    """

    def __init__(self, n: int, n_fine: int, d1: np.ndarray, d2: np.ndarray) -> None:
        import scipy.fft

        self.n = n
        self._poly_factor = n_fine / n  # the fine midpoint sum of a polynomial over this grid's sum
        # a DCT-I inverse gives the function whose cosine sums up to degree n are the fine grid's
        self._g1 = scipy.fft.idct(2.0 * d1[: n + 1], type=1)
        self._g2 = scipy.fft.idct(2.0 * d2[: n + 1], type=1)

    def weights(self, q: np.ndarray, sin2: np.ndarray) -> np.ndarray:
        """The weights W_c (see :data:`_N_WEIGHTS`) at points ``q`` where ``sin^2(pi f) = sin2``."""
        s2 = 4.0 * sin2
        poly = _powers(s2)
        g1 = self._g1[q]
        out = np.concatenate([poly * self._poly_factor, g1 * poly[1:4], (self._g2[q] * s2)[None]])
        out[:, (q == 0) | (q == self.n)] *= 0.5  # trapezoid end points
        return out


class _PhaseTable:
    """Tables of ``sin^4(pi m f) / m^2`` on the grid ``f = q / period`` for the long taus.

    With ``g = gcd(m, period)`` the phase ``m q mod period`` is a multiple of g, so ``sin^4(pi m f)``
    takes only ``period / g`` values: for the long taus a small table that stays in cache.
    """

    #: per-m tables up to this size (8 MB) are made; shorter taus call the sine
    SMALL = 1 << 20

    def __init__(self, period: int) -> None:
        self.period = period
        self._per_m: dict[int, tuple[np.ndarray, int] | None] = {}

    def per_m(self, m: int) -> tuple[np.ndarray, int] | None:
        """``(sin^4(pi r / P) / m^2 for r < P, P)``, the phase being ``(m / g) q mod P``, P = period / g.

        ``None`` when P is larger than :attr:`SMALL`.
        """
        if m not in self._per_m:
            sub = self.period // math.gcd(m, self.period)
            table = np.sin(np.pi * np.arange(sub) / sub) ** 4 / float(m) ** 2 if sub <= self.SMALL else None
            self._per_m[m] = None if table is None else (table, sub)
        return self._per_m[m]

    def sin2(self, q: np.ndarray) -> np.ndarray:
        """``sin^2(pi q / period)``."""
        return np.sin(q * (np.pi / self.period)) ** 2


def _reduce(phase: np.ndarray, period: int) -> None:
    """``phase mod period`` in place (a mask when the period is a power of two)."""
    if period & (period - 1):
        np.remainder(phase, period, out=phase)
    else:
        np.bitwise_and(phase, period - 1, out=phase)


def _kernel(m: np.ndarray, q: np.ndarray, table: _PhaseTable, sin2: np.ndarray) -> np.ndarray:
    """``k_m = |H_m|^2 / (4 sin^2 pi f)`` at ``f = q / period``, shape (len(m), len(q)).

    ``sin2``: ``sin^2(pi f)`` at the points. The phase ``m q`` is reduced modulo the period in
    integers, so ``sin^2(pi m f)`` is exact for any m.
    """
    inv_den = 0.5 / np.where(q == 0, 1.0, sin2) ** 2
    out = np.empty((m.size, q.size))
    phase = np.empty(q.size, dtype=np.int64)
    for row, mi in zip(out, m):
        small = table.per_m(int(mi))
        if small is not None:
            values, sub = small
            np.multiply(q, int(mi) * sub // table.period, out=phase)
            _reduce(phase, sub)
            values.take(phase, out=row, mode="clip")  # the phase is in range: skip the check
        else:
            np.multiply(q, int(mi), out=phase)
            _reduce(phase, table.period)
            np.multiply(phase, np.pi / table.period, out=row)
            np.sin(row, out=row)
            np.square(row, out=row)
            np.square(row, out=row)
            row *= 1.0 / float(mi) ** 2
        row *= inv_den
    out[:, q == 0] = (m.astype(float) ** 2 / 2.0)[:, None]  # the limit m^2 / 2 at f = 0
    return out


def _accumulate(acc: np.ndarray, k: np.ndarray, weights: np.ndarray, right: np.ndarray) -> None:
    """``acc[col, c, i] += sum_q k_i k_j W_c`` for the taus ``j = right[col]`` (rows of ``k``).

    The products are cut into blocks of at most :data:`_SINGLE_THREAD_MNK` multiply-adds, which
    OpenBLAS runs on one thread (its threaded products stall on a loaded machine).
    """
    v = (k[right][:, None, :] * weights[None]).reshape(-1, k.shape[1])
    flat = acc.reshape(v.shape[0], k.shape[0])
    step = max(16, _SINGLE_THREAD_MNK // (v.shape[0] * k.shape[0]))
    for start in range(0, k.shape[1], step):
        flat += v[:, start : start + step] @ k[:, start : start + step].T


def _powers(s2: np.ndarray) -> np.ndarray:
    """``s2^p`` for p = 0..4, shape (5, len(s2)) (products: ``**`` with an array exponent is slow)."""
    out = np.empty((5, s2.size))
    out[0] = 1.0
    for p in range(1, 5):
        np.multiply(out[p - 1], s2, out=out[p])
    return out


def _grid_size(m: int) -> int:
    """Smallest power of two of at least ``4 m`` points: exact for every pair with this largest m."""
    return 1 << max(2, int(4 * m - 1).bit_length())


class AvarCorrelation:
    """Correlation of overlapping Allan variance estimates at fixed averaging factors ``m``.

    ``S^2`` is a quadratic form in the model's squared coefficients, so the Gram matrix
    ``int G_i G_j df`` is ``sum_ab c_a c_b M_ab`` with ``M_ab = int |H_i|^2 |H_j|^2 s_a s_b df`` for
    the PSD shapes ``s_a``. The ten ``M_ab`` are computed once (the costly part); a fit that iterates
    over noise models, or several gyros sampled alike, then gets each matrix almost for free.

    Parameters
    ----------
    m : averaging factors (samples), 1-D, positive integers.
    rate_hz : sampling rate [Hz].
    progress : called with the fraction done as the sums go (an overnight record's take half a minute);
        raise ``Cancelled`` from it to stop.
    """

    def __init__(self, m: np.ndarray, rate_hz: float, progress: ProgressCallback | None = None) -> None:
        self.m = np.asarray(m, dtype=float)
        m_int = np.rint(self.m).astype(np.int64)
        if self.m.ndim != 1 or self.m.size == 0 or np.any(m_int < 1) or np.any(m_int != self.m):
            raise ValueError("averaging factors must be a non-empty 1-D array of positive integers")
        n_fine = _fine_size(int(self.m.max()))
        scales = _shape_scales(float(self.m.max()), rate_hz, n_fine)
        sums = _pair_sums(m_int, n_fine, progress)
        self._index = [TERMS.index(name) for name in _SHAPES]
        n = len(_SHAPES)
        gram = np.empty((n, n, m_int.size, m_int.size))
        for a, name_a in enumerate(_SHAPES):
            for b, name_b in enumerate(_SHAPES):
                gram[a, b] = scales[a] * scales[b] * sums[_weight_index(name_a, name_b)]
        self._gram = gram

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

    def subset(self, keep: np.ndarray) -> AvarCorrelation:
        """The same correlation restricted to the averaging factors ``m[keep]`` (no recomputation)."""
        keep = np.asarray(keep, dtype=int)
        out = object.__new__(AvarCorrelation)
        out.m = self.m[keep]
        out._index = self._index
        out._gram = self._gram[:, :, keep][:, :, :, keep]
        return out

    def pure_term(self, name: str) -> np.ndarray:
        """Correlation matrix when only the term ``name`` is present.

        The rate ramp (deterministic) is treated like rate random walk, its nearest stochastic neighbour.
        """
        if name == "rate_ramp":
            name = "rate_random_walk"
        coef2 = np.zeros(len(TERMS))
        coef2[TERMS.index(name)] = 1.0
        return self.matrix(coef2)


def _pair_sums(m: np.ndarray, n_fine: int, progress: ProgressCallback | None = None) -> np.ndarray:
    """``sum_k k_i k_j W_c`` over the fine midpoint grid of ``n_fine`` points, shape (9, len(m), len(m)).

    Each pair is summed on the coarse grid of its larger m (see the module docstring); the pairs
    whose coarse grid would have at least 1 / :data:`_FINE_RATIO` of the fine grid's points, or more
    than :data:`_COARSE_MAX`, are summed on the fine grid itself (no projection, no evaluation of
    ``k_m`` on a second large grid). The coarse grids are nested (powers of two), so ``k_m`` is
    evaluated once on the finest of them. ``progress`` gets the share of the work done (kernel
    evaluations: grid points times the taus evaluated on them).
    """
    order = np.argsort(m, kind="stable")
    ms = m[order]
    sizes = np.array([_grid_size(v) for v in ms])
    out = np.zeros((_N_WEIGHTS, m.size, m.size))
    on_coarse = (sizes * _FINE_RATIO < n_fine) & (sizes <= _COARSE_MAX)
    coarse = np.flatnonzero(on_coarse)
    fine = np.flatnonzero(~on_coarse)
    coarse_work = float(sizes[coarse].max() * (coarse[-1] + 1)) if coarse.size else 0.0
    fine_work = float(n_fine * (fine[-1] + 1)) if fine.size else 0.0
    share = coarse_work / (coarse_work + fine_work)
    if coarse.size:
        _coarse_sums(ms, sizes, coarse, n_fine, out, scaled(progress, 0.0, share))
    if fine.size:
        _fine_sums(ms[: fine[-1] + 1], fine, n_fine, out, scaled(progress, share, 1.0))
    report(progress, 1.0)
    out = np.triu(out) + np.transpose(np.triu(out, 1), (0, 2, 1))
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    return out[:, back][:, :, back]


def _fine_sums(
    ms: np.ndarray, right: np.ndarray, n_fine: int, out: np.ndarray, progress: ProgressCallback | None
) -> None:
    """The pairs ``(i <= j, j in right)`` summed on the fine midpoint grid, into ``out[:, i, j]``."""
    table = _PhaseTable(4 * n_fine)  # the midpoints f = (2k + 1) / (4 n) are its odd points
    acc = np.zeros((right.size, _N_WEIGHTS, ms.size))
    for start in range(0, n_fine, _CHUNK):
        q = 2 * np.arange(start, min(start + _CHUNK, n_fine)) + 1
        sin2 = table.sin2(q)
        poly = _powers(4.0 * sin2)
        inv_f = 4.0 * n_fine / q
        weights = np.concatenate([poly, inv_f * poly[1:4], (inv_f**2 * poly[2])[None]])
        _accumulate(acc, _kernel(ms, q, table, sin2), weights, right)
        report(progress, (start + _CHUNK) / n_fine)
    for col, j in enumerate(right):
        out[:, : j + 1, j] = acc[col][:, : j + 1]


def _coarse_sums(
    ms: np.ndarray,
    sizes: np.ndarray,
    rows: np.ndarray,
    n_fine: int,
    out: np.ndarray,
    progress: ProgressCallback | None,
) -> None:
    """The pairs ``(i <= j, j in rows)`` summed on the nested coarse grids, into ``out[:, i, j]``."""
    top = int(sizes[rows].max())
    d1, d2 = _flicker_sums(n_fine, top)
    table = _PhaseTable(2 * top)
    levels = []  # (grid, stride, the taus summed on it, accumulator)
    for size in np.unique(sizes[rows]):
        right = np.flatnonzero(sizes == size)
        acc = np.zeros((right.size, _N_WEIGHTS, right[-1] + 1))
        levels.append((_CoarseGrid(int(size), n_fine, d1, d2), top // int(size), right, acc))
    for start in range(0, top + 1, _CHUNK):
        q_top = np.arange(start, min(start + _CHUNK, top + 1))
        sin2 = table.sin2(q_top)
        k_all = _kernel(ms[: rows[-1] + 1], q_top, table, sin2)
        for grid, stride, right, acc in levels:
            first = -start % stride
            if first < q_top.size:
                points = slice(first, None, stride)
                k = np.ascontiguousarray(k_all[: right[-1] + 1, points])
                _accumulate(acc, k, grid.weights(q_top[points] // stride, sin2[points]), right)
        report(progress, (start + _CHUNK) / (top + 1))
    for _, _, right, acc in levels:
        for col, j in enumerate(right):
            out[:, : j + 1, j] = acc[col][:, : j + 1]


#: correlations kept for reuse (the gyros of a recording, a fit's repeated calls, the range fits)
_KEPT = 16
_Key = tuple[tuple[float, ...], float]
_CACHE: OrderedDict[_Key, AvarCorrelation] = OrderedDict()


class _Computation:
    """A correlation being computed: the threads asking for it meanwhile wait on ``lock`` and get
    ``failure`` if the computation failed."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.failure: BaseException | None = None


#: one computation per key: a second thread asking for a correlation being computed waits for it
#: instead of computing it again (the gyros of a recording are analysed side by side and ask at once)
_PENDING: dict[_Key, _Computation] = {}
_CACHE_LOCK = threading.Lock()  # guards the two dictionaries only, never held while computing


def correlation_for(
    m: np.ndarray, rate_hz: float, progress: ProgressCallback | None = None
) -> AvarCorrelation:
    """A shared :class:`AvarCorrelation` for ``m`` and ``rate_hz`` (the gyros of a recording share one),
    computed once however many threads ask for it at once (about a second for 8 h at 100 Hz, half a
    minute for 12 h at 1 kHz). ``progress`` follows the computation when this call makes it. A thread
    that waited for another's computation gets that computation's failure (a ``Cancelled`` stops every
    thread waiting for it, none starts the half minute again); a later call computes it anew."""
    # the rate as a fit finds it again (m / tau) may differ from the record's in the last bit
    key = (tuple(float(v) for v in np.asarray(m)), float(f"{float(rate_hz):.12g}"))
    with _CACHE_LOCK:
        if key in _CACHE:
            _CACHE.move_to_end(key)
            return _CACHE[key]
        computation = _PENDING.get(key)
        mine = computation is None
        if computation is None:
            computation = _PENDING[key] = _Computation()
            computation.lock.acquire()
    if not mine:
        with computation.lock:  # until the computing thread is done
            pass
        with _CACHE_LOCK:
            if key in _CACHE:
                return _CACHE[key]
        raise computation.failure or RuntimeError("the AVAR correlation was not computed")
    try:
        made = AvarCorrelation(np.array(key[0]), float(rate_hz), progress)
    except BaseException as failure:
        computation.failure = failure
        raise
    else:
        with _CACHE_LOCK:
            _CACHE[key] = made
            while len(_CACHE) > _KEPT:
                _CACHE.popitem(last=False)
        return made
    finally:
        with _CACHE_LOCK:
            _PENDING.pop(key, None)
        computation.lock.release()
