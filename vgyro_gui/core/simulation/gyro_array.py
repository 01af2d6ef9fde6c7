"""Simulated gyro arrays with known IEEE Std 952 noise coefficients.

Each gyro's output (deg/s) is the sum of five independent terms, given in their customary units
(IEEE Std 952-1997, Annex C) and made so that the Allan deviation gives them back:

========  ==============  ==========================================  ===========================
term      unit            model                                       Allan variance
========  ==============  ==========================================  ===========================
Q         deg             white angle noise (std Q), differenced      3 Q^2 / tau^2
N         deg/h^0.5       white rate noise                            N^2 / tau
B         deg/h           flicker rate noise (AR(1) bank)             (0.664 B)^2, flat
K         deg/h^1.5       rate random walk                            K^2 tau / 3
R         deg/h^2         constant rate ramp R t                      R^2 tau^2 / 2
========  ==============  ==========================================  ===========================

The flicker term is flat within 0.05 % from 2 to 10^8 sample periods (0.02 s to 11.6 days at
100 Hz); see :func:`vgyro_gui.core.simulation.noise_sources.flicker_bank`. Optional extras: a correlation
between the gyros' white rate (ARW) noise, and a common-mode signal added to every gyro (for
example the ARMA residual of the paper's Eq. 20).

:class:`ArraySimulator` is the streaming form (endless, block by block, every term carrying its
state); :func:`simulate_array` runs it once. For the same seed both give the same numbers,
whatever the block sizes.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import cast

import numpy as np

from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.core.simulation.noise_sources import (
    FlickerRateNoise,
    NoiseSource,
    RateRamp,
    RateRandomWalk,
    WhiteAngleNoise,
    WhiteRateNoise,
)
from vgyro_gui.core.simulation.sensor_effects import EffectsChain, SensorEffects
from vgyro_gui.errors import DataError

CommonMode = Callable[[np.ndarray], np.ndarray] | np.ndarray

#: simulate_array generates in blocks of this many samples, bounding its working memory
_CHUNK = 1 << 16


@dataclass(frozen=True)
class GyroNoise:
    """The IEEE Std 952 noise coefficients of one gyro, in their customary units.

    Attributes
    ----------
    Q : float
        Quantization noise, deg.
    N : float
        Angle random walk, deg/h^0.5.
    B : float
        Bias instability (flicker rate noise), deg/h; the Allan deviation is flat at 0.664 B.
    K : float
        Rate random walk, deg/h^1.5.
    R : float
        Rate ramp, deg/h^2.
    """

    Q: float = 0.0
    N: float = 0.0
    B: float = 0.0
    K: float = 0.0
    R: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and float(value) >= 0):
                raise DataError(f"noise coefficient {f.name} = {value!r}: must be a finite number >= 0")

    def in_seconds(self) -> dict[str, float]:
        """The coefficients in second-based units: Q deg, N deg/s^0.5, B deg/s, K deg/s^1.5, R deg/s^2."""
        return {
            "Q": self.Q,
            "N": self.N / TERM_INFO["angle_random_walk"].to_customary,
            "B": self.B / TERM_INFO["bias_instability"].to_customary,
            "K": self.K / TERM_INFO["rate_random_walk"].to_customary,
            "R": self.R / TERM_INFO["rate_ramp"].to_customary,
        }


#: The three gyros of the paper's Table 1 (N, B, K as printed), with Q = 0.001 deg and R = 0.
#: Table 1 prints Q = 0.0082 deg (0.00821 for the first gyro), but white angle noise of that
#: size puts sqrt(2) * 0.0082 deg * 100 Hz ~ 1.2 deg/s of noise on every 100 Hz sample, some
#: 300 times the 1-sigma of the paper's own fused outputs (~3.4e-3 deg/s) and 20 times its
#: N: the printed unit is almost certainly wrong. 0.001 deg is our stand-in; R is not analysed
#: in the paper ("the rate slope ... is not listed").
PAPER_PRESET: tuple[GyroNoise, GyroNoise, GyroNoise] = (
    GyroNoise(Q=0.001, N=0.355, B=10.318, K=52.323, R=0.0),
    GyroNoise(Q=0.001, N=0.315, B=7.790, K=120.310, R=0.0),
    GyroNoise(Q=0.001, N=0.314, B=8.533, K=61.357, R=0.0),
)


def _cholesky(correlation: np.ndarray | Sequence[Sequence[float]], n: int) -> np.ndarray:
    c = np.asarray(correlation, dtype=float)
    if c.shape != (n, n):
        raise DataError(f"correlation: shape {c.shape} for {n} gyros, expected ({n}, {n})")
    if not np.all(np.isfinite(c)) or not np.allclose(c, c.T) or not np.allclose(np.diag(c), 1.0):
        raise DataError("correlation: must be a finite symmetric matrix with ones on the diagonal")
    try:
        return np.linalg.cholesky(c)
    except np.linalg.LinAlgError:
        raise DataError("correlation: the matrix is not positive definite") from None


class ArraySimulator:
    """Endless stream of simulated gyro-array rates, block by block.

    Parameters
    ----------
    noises : sequence of GyroNoise
        One per gyro (at least one).
    rate_hz : float
        Sample rate, Hz.
    seed : int, optional
        Seed of the random numbers (>= 0); None draws fresh entropy (see :attr:`seed`).
    correlation : array_like, optional
        ``n x n`` correlation matrix of the gyros' white rate (ARW) noise (positive definite;
        applied through its Cholesky factor). Default: independent gyros.
    common_mode : callable or array_like, optional
        A signal in deg/s added to every gyro: either ``f(t)`` taking the sample times in s
        (sample k at ``k / rate_hz``) and returning one value per time, or a 1-D array of
        values for samples 0, 1, ... (the stream raises :class:`DataError` past its end).
    effects : SensorEffects, optional
        What the sensor does to its output (Markov noise, drift, output filter, ADC rounding; see
        :mod:`vgyro_gui.core.simulation.sensor_effects`), applied to every gyro after the terms and
        the common mode. Default: none (the IEEE terms exactly).

    Notes
    -----
    Every term draws from its own generator (children of one :class:`numpy.random.SeedSequence`),
    so that switching one term on or off leaves the numbers of the others unchanged.
    """

    def __init__(
        self,
        noises: Sequence[GyroNoise],
        rate_hz: float,
        seed: int | None = None,
        correlation: np.ndarray | Sequence[Sequence[float]] | None = None,
        common_mode: CommonMode | None = None,
        effects: SensorEffects | None = None,
    ) -> None:
        noises = tuple(noises)
        if not noises or not all(isinstance(g, GyroNoise) for g in noises):
            raise DataError("noises: give one GyroNoise per gyro (at least one)")
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise DataError(f"rate: {rate_hz!r} Hz, expected a positive sample rate")
        self._n = len(noises)
        self._rate_hz = float(rate_hz)
        if seed is not None and not (isinstance(seed, int | np.integer) and seed >= 0):
            raise DataError(f"seed: {seed!r}, expected a whole number >= 0")
        seeds = np.random.SeedSequence(seed)
        self._seed = int(cast(int, seeds.entropy))  # an int: drawn, or the seed given
        rng_q, rng_n, rng_b, rng_k = (np.random.default_rng(s) for s in seeds.spawn(4))
        coef = {key: np.array([g.in_seconds()[key] for g in noises]) for key in "QNBKR"}
        cholesky = None if correlation is None else _cholesky(correlation, self._n)
        self._sources: list[NoiseSource] = []
        if np.any(coef["Q"] > 0):
            self._sources.append(WhiteAngleNoise(coef["Q"], self._rate_hz, rng_q))
        if np.any(coef["N"] > 0):
            self._sources.append(WhiteRateNoise(coef["N"], self._rate_hz, rng_n, cholesky))
        if np.any(coef["B"] > 0):
            self._sources.append(FlickerRateNoise(coef["B"], rng_b))
        if np.any(coef["K"] > 0):
            self._sources.append(RateRandomWalk(coef["K"], self._rate_hz, rng_k))
        if np.any(coef["R"] > 0):
            self._sources.append(RateRamp(coef["R"], self._rate_hz))
        if common_mode is not None and not callable(common_mode):
            common_mode = np.asarray(common_mode, dtype=float)
            if common_mode.ndim != 1:
                raise DataError(f"common_mode: a 1-D array is needed, got shape {common_mode.shape}")
        self._common_mode = common_mode
        self._effects = None
        if effects is not None and effects.any:  # its own child seed: the terms' numbers stay the same
            self._effects = EffectsChain(
                effects, self._n, self._rate_hz, np.random.default_rng(seeds.spawn(1)[0])
            )
        self._done = 0

    @property
    def n_gyros(self) -> int:
        """Number of gyros."""
        return self._n

    @property
    def rate_hz(self) -> float:
        """Sample rate, Hz."""
        return self._rate_hz

    @property
    def seed(self) -> int:
        """The seed in use (the given one, or the fresh entropy drawn when none was given)."""
        return self._seed

    @property
    def samples_done(self) -> int:
        """Samples produced so far; the next block starts at ``t = samples_done / rate_hz``."""
        return self._done

    def next_block(self, count: int) -> np.ndarray:
        """The next ``count`` samples of every gyro.

        Returns
        -------
        ndarray
            Shape ``(count, n_gyros)``, deg/s.
        """
        if not isinstance(count, int | np.integer) or count < 0:
            raise DataError(f"samples: {count!r}, expected a whole number >= 0")
        count = int(count)
        out = np.zeros((count, self._n))
        for source in self._sources:
            out += source.next_block(count)
        if self._common_mode is not None:
            out += self._common_values(count)[:, None]
        if self._effects is not None:
            out = self._effects.apply(out)
        self._done += count
        return out

    def _common_values(self, count: int) -> np.ndarray:
        start = self._done
        if callable(self._common_mode):
            values = np.asarray(self._common_mode((start + np.arange(count)) / self._rate_hz), dtype=float)
            if values.shape != (count,):
                raise DataError(f"common_mode: returned shape {values.shape} for {count} sample times")
        else:
            assert self._common_mode is not None  # called only with a common mode
            if start + count > self._common_mode.size:
                raise DataError(
                    f"common_mode: the array has {self._common_mode.size} samples, "
                    f"samples up to {start + count} were asked for"
                )
            values = self._common_mode[start : start + count]
        if not np.all(np.isfinite(values)):
            raise DataError(f"common_mode: non-finite values between samples {start} and {start + count}")
        return values


def simulate_array(
    noises: Sequence[GyroNoise],
    samples: int,
    rate_hz: float,
    seed: int | None = None,
    correlation: np.ndarray | Sequence[Sequence[float]] | None = None,
    common_mode: CommonMode | None = None,
    effects: SensorEffects | None = None,
) -> np.ndarray:
    """Simulate ``samples`` samples of a gyro array: :class:`ArraySimulator` run once.

    Parameters are those of :class:`ArraySimulator`, plus ``samples`` (>= 0).

    Returns
    -------
    ndarray
        Shape ``(samples, len(noises))``, deg/s; sample k is at ``t = k / rate_hz``.
    """
    if not isinstance(samples, int | np.integer) or samples < 0:
        raise DataError(f"samples: {samples!r}, expected a whole number >= 0")
    sim = ArraySimulator(
        noises, rate_hz, seed=seed, correlation=correlation, common_mode=common_mode, effects=effects
    )
    out = np.empty((int(samples), sim.n_gyros))
    for start in range(0, int(samples), _CHUNK):
        stop = min(start + _CHUNK, int(samples))
        out[start:stop] = sim.next_block(stop - start)
    return out
