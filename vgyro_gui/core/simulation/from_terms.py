"""A recording made from fitted noise terms: the check that the model describes the data.

The MATLAB workflow's test of an identified model: simulate a gyro with the reported coefficients
and compare its Allan deviation with the measured one. Where they disagree, the model is wrong.
"""

from __future__ import annotations

from collections.abc import Sequence

from vgyro_gui.core.allan.deviation import allan_deviation
from vgyro_gui.core.noise.terms import TERMS, NoiseTerms
from vgyro_gui.core.progress import ProgressCallback, scaled
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array

_FIELDS = "QNBKR"


def noise_from_terms(terms: NoiseTerms) -> GyroNoise:
    """The :class:`GyroNoise` of fitted ``terms``: each identified coefficient, 0 for the others."""
    values = {f: terms[n].value for f, n in zip(_FIELDS, TERMS)}
    return GyroNoise(**{f: 0.0 if v is None else float(v) for f, v in values.items()})


def simulated_allan(
    terms: Sequence[NoiseTerms],
    samples: int,
    rate_hz: float,
    taus: str = "octave",
    seed: int | None = 0,
    progress: ProgressCallback | None = None,
) -> list:
    """The Allan deviation (``AllanResult``, deg/s) of a recording simulated from each gyro's terms,
    as long as the measured one (``samples`` at ``rate_hz`` [Hz]), on the grid ``taus``."""
    data = simulate_array([noise_from_terms(t) for t in terms], int(samples), rate_hz, seed=seed)
    n = data.shape[1]
    return [
        allan_deviation(data[:, i], rate_hz, taus=taus, progress=scaled(progress, i / n, (i + 1) / n))
        for i in range(n)
    ]
