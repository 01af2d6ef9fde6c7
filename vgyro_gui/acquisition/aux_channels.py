"""Readings of a simulated array's other channels (accelerometer, temperature, magnetometer).

A board at rest: accelerometers read gravity on their z axis (names ending in ``z``) and 0 on the
others, temperatures 25 degC, magnetometers a mid-latitude field (20 uT horizontal on x, 40 uT down
on z); each with white noise, so that a recording's columns are not constant.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: standard gravity, m/s^2
G = 9.80665
#: white-noise sigma per reading: m/s^2, degC, uT
NOISE = {"acc": 0.02, "temp": 0.01, "mag": 0.3}
#: readings generated at once
BLOCK = 256


def nominal(name: str) -> float:
    """The reading at rest of the channel called ``name`` (acc m/s^2, temp degC, mag uT)."""
    axis = name[-1:].lower()
    if name.startswith("acc"):
        return G if axis == "z" else 0.0
    if name.startswith("temp"):
        return 25.0
    return {"x": 20.0, "z": 40.0}.get(axis, 0.0)


class AuxChannels:
    """``next()`` gives one reading of every channel named in ``names`` (an empty tuple for none).

    Parameters
    ----------
    names : sequence of str
        Channel names, each starting ``acc``, ``temp`` or ``mag``.
    seed : int or None
        Seeds the noise.
    """

    def __init__(self, names: Sequence[str], seed: int | None) -> None:
        self.names = tuple(names)
        self._rng = np.random.default_rng(seed)
        self._level = np.array([nominal(n) for n in self.names])
        self._sigma = np.array([NOISE[n[:3] if n[:3] in NOISE else "temp"] for n in self.names])
        self._block: list[tuple[float, ...]] = []

    def next(self) -> tuple[float, ...]:
        """The next reading of each channel."""
        if not self.names:
            return ()
        if not self._block:
            values = self._level + self._sigma * self._rng.standard_normal((BLOCK, len(self.names)))
            self._block = list(map(tuple, values.tolist()))[::-1]
        return self._block.pop()
