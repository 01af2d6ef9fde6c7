"""Simulated data for the virtual gyroscopes: the paper's Eq. 20 array and a turntable profile.

- :func:`simulate_paper_array`: the paper's improved error model (Eq. 20), y_i = b_i + x_t + n_i:
  the Table 1 gyros (:data:`~vgyro_gui.core.simulation.gyro_array.PAPER_PRESET`, Table 2's
  correlation between their
  white noises) plus one residual x_t common to all gyros that follows the paper's ARMA(2,1).
- :func:`turntable_profile`: a true rate made of rests, steps and sinusoids, for the dynamic check
  (:mod:`vgyro_gui.core.fusion.dynamic`), which the paper does not make.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

#: the paper's ARMA(2,1) of the conventional virtual gyroscope's output (Section 4.1), in the
#: convention x_t = m1 x_t-1 + m2 x_t-2 + eps_t + r1 eps_t-1; sigma2 in (deg/s)^2
PAPER_AR = (0.66177, 0.32011)
PAPER_MA = (0.62258,)
PAPER_SIGMA2 = 2.60829e-8

#: the paper's Table 2: correlation coefficients between the three gyros
PAPER_CORRELATION = np.array(
    [
        [1.0, -1.0582e-4, 1.6087e-3],
        [-1.0582e-4, 1.0, 1.3325e-2],
        [1.6087e-3, 1.3325e-2, 1.0],
    ]
)

#: the paper's sample rate, Hz
PAPER_RATE_HZ = 100.0

#: the turntable profile, one segment per entry: (kind, amplitude deg/s, frequency Hz)
TURNTABLE_SEGMENTS: tuple[tuple[str, float, float], ...] = (
    ("rest", 0.0, 0.0),
    ("step", 10.0, 0.0),
    ("step", -5.0, 0.0),
    ("rest", 0.0, 0.0),
    ("step", 1.0, 0.0),
    ("sine", 10.0, 0.25),
    ("sine", 2.0, 1.0),
    ("sine", 0.5, 5.0),
)

#: length of one turntable segment, s
TURNTABLE_SEGMENT_S = 6.0


def arma_residual(
    samples: int,
    ar: Sequence[float],
    ma: Sequence[float],
    sigma2: float,
    rng: np.random.Generator,
    burn_in: int = 5000,
) -> np.ndarray:
    """A stationary ARMA series x_t = sum m_i x_t-i + eps_t + sum r_j eps_t-j, eps ~ N(0, sigma2).

    Parameters
    ----------
    samples : int
        Length of the series.
    ar, ma : sequence of float
        (m_1 .. m_p), (r_1 .. r_q).
    sigma2 : float
        Variance of eps_t; the series has its unit squared.
    rng : numpy.random.Generator
        Source of eps.
    burn_in : int
        Samples generated and dropped first, so the series starts in its stationary regime.
    """
    from scipy.signal import lfilter

    eps = rng.standard_normal(samples + burn_in) * np.sqrt(sigma2)
    b = np.concatenate([[1.0], np.asarray(ma, dtype=float)])
    a = np.concatenate([[1.0], -np.asarray(ar, dtype=float)])
    return lfilter(b, a, eps)[burn_in:]


def simulate_paper_array(
    samples: int,
    seed: int | None = None,
    rate_hz: float = PAPER_RATE_HZ,
    residual_sigma2: float = PAPER_SIGMA2,
) -> np.ndarray:
    """Static data of the paper's three gyros under its improved error model (Eq. 20).

    Parameters
    ----------
    samples : int
        Number of samples.
    seed : int, optional
        Seed of both the gyros' noises and the common ARMA residual.
    rate_hz : float
        Sample rate in Hz (the paper's 100 Hz by default). The ARMA residual is per sample, as the
        paper fitted it.
    residual_sigma2 : float
        Variance of the ARMA residual's driving noise, (deg/s)^2: the paper's 2.60829e-8 by default
        (larger values show how the VG1/VG2 ratio grows with the residual's strength).

    Returns
    -------
    ndarray, shape (samples, 3)
        Rates in deg/s: Table 1 noise (Q, N, B, K; Table 2's correlation between the white noises)
        plus one ARMA(2,1) residual (m1 = 0.66177, m2 = 0.32011, r1 = 0.62258, sigma^2 = 2.60829e-8)
        common to all three gyros.
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    common = arma_residual(samples, PAPER_AR, PAPER_MA, residual_sigma2, rng)
    return simulate_array(
        PAPER_PRESET, samples, rate_hz, seed=seed, correlation=PAPER_CORRELATION, common_mode=common
    )


def turntable_profile(samples: int, rate_hz: float) -> np.ndarray:
    """A true angular rate in deg/s: :data:`TURNTABLE_SEGMENTS`, 6 s each, repeated to ``samples``.

    Rests at 0, steps to +10, -5 and +1 deg/s, sinusoids of 10 deg/s at 0.25 Hz, 2 deg/s at 1 Hz and
    0.5 deg/s at 5 Hz (each sinusoid starts at zero phase, so the rate is continuous into it).
    """
    per_segment = max(1, int(round(TURNTABLE_SEGMENT_S * rate_hz)))
    local_t = np.arange(per_segment) / rate_hz
    pieces = []
    for kind, amplitude, freq_hz in TURNTABLE_SEGMENTS:
        if kind == "sine":
            pieces.append(amplitude * np.sin(2.0 * np.pi * freq_hz * local_t))
        else:
            pieces.append(np.full(per_segment, amplitude))
    cycle = np.concatenate(pieces)
    repeats = -(-samples // cycle.size)
    return np.tile(cycle, repeats)[:samples]
