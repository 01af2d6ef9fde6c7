"""What a real gyro does to its noise before it reaches the file: the effects the IEEE terms lack.

:class:`SensorEffects` describes them; :class:`EffectsChain` applies them to a stream of rates
(deg/s) block by block, carrying every state, so that blocks of any length give the same numbers.
In the order a sensor applies them:

- **Markov noise** (IEEE Std 952, "exponentially correlated"): a first-order Gauss-Markov rate noise
  of std ``markov_sigma`` [deg/s] and correlation time ``markov_tau_s`` [s], started stationary.
  Its Allan variance is ``(q Tc)^2 / tau * [1 - Tc / (2 tau) (3 - 4 e^(-tau/Tc) + e^(-2 tau/Tc))]``
  with ``q^2 Tc = 2 sigma^2`` (a +1/2 slope well below Tc, -1/2 well above it).
- **Temperature-like drift**: a warm-up ``warmup_deg_s (1 - e^(-t / warmup_s))`` plus a slow cycle
  ``cycle_deg_s sin(2 pi t / cycle_s)`` (a room's air conditioning), both deterministic.
- **Tone**: ``tone_deg_s sin(2 pi tone_hz t)`` (IEEE Std 952's sinusoidal term, a mechanical
  resonance or a supply ripple).
- **Thermal drift**: the temperature ``temp_mean_degc + temp_swing_degc sin(2 pi t / temp_cycle_s)``
  (:meth:`SensorEffects.temperature_degc`, the channel a recording would log) drives the rate
  through a sensitivity ``thermal_deg_h_per_degc`` [deg/h per degC] and a first-order lag
  ``thermal_lag_s`` [s] (the die lags the sensor): the drift is the lag's steady-state response,
  ``k swing / sqrt(1 + (w L)^2) sin(w t - atan(w L))``.
- **Output filter** (the sensor's bandwidth): a first-order low-pass of -3 dB frequency
  ``lowpass_hz`` [Hz] (``y_k = a y_(k-1) + (1 - a) x_k``, ``a = exp(-2 pi f T)``), then a moving
  average over ``moving_average`` samples (a decimating digital filter).
- **ADC rounding**: the output rounded to a multiple of ``lsb`` [deg/s] (counts x LSB).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from vgyro_gui.errors import DataError


@dataclass(frozen=True)
class SensorEffects:
    """The sensor effects of :mod:`this module <vgyro_gui.core.simulation.sensor_effects>`; every
    default leaves the output unchanged.

    Attributes
    ----------
    lowpass_hz : -3 dB frequency of the first-order output low-pass [Hz]; ``None``: none.
    moving_average : the output is averaged over this many samples (1: none).
    lsb : the output is rounded to multiples of this step [deg/s]; ``None``: not rounded.
    markov_sigma, markov_tau_s : std [deg/s] and correlation time [s] of the Markov noise.
    warmup_deg_s, warmup_s : size [deg/s] and time constant [s] of the warm-up drift.
    cycle_deg_s, cycle_s : amplitude [deg/s] and period [s] of the slow cycle.
    tone_deg_s, tone_hz : amplitude [deg/s] and frequency [Hz] of the tone.
    thermal_deg_h_per_degc, thermal_lag_s : thermal sensitivity [deg/h/degC] and its lag [s].
    temp_mean_degc, temp_swing_degc, temp_cycle_s : the temperature's mean and amplitude [degC] and
        its period [s].
    """

    lowpass_hz: float | None = None
    moving_average: int = 1
    lsb: float | None = None
    markov_sigma: float = 0.0
    markov_tau_s: float = 1.0
    warmup_deg_s: float = 0.0
    warmup_s: float = 600.0
    cycle_deg_s: float = 0.0
    cycle_s: float = 1800.0
    tone_deg_s: float = 0.0
    tone_hz: float = 19.6
    thermal_deg_h_per_degc: float = 0.0
    thermal_lag_s: float = 0.0
    temp_mean_degc: float = 25.0
    temp_swing_degc: float = 0.0
    temp_cycle_s: float = 7200.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in ("lowpass_hz", "lsb"):
                continue
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise DataError(f"sensor effect {f.name} = {value!r}: must be a finite number >= 0")
        for name in ("lowpass_hz", "lsb", "markov_tau_s", "warmup_s", "cycle_s", "tone_hz", "temp_cycle_s"):
            value = getattr(self, name)
            if value is not None and value <= 0:
                raise DataError(f"sensor effect {name} = {value!r}: must be > 0")
        if int(self.moving_average) != self.moving_average or self.moving_average < 1:
            raise DataError(f"sensor effect moving_average = {self.moving_average!r}: a whole number >= 1")

    def temperature_degc(self, t: np.ndarray) -> np.ndarray:
        """The temperature [degC] at the times ``t`` [s] (the channel a recording logs)."""
        w = 2.0 * np.pi / self.temp_cycle_s
        return self.temp_mean_degc + self.temp_swing_degc * np.sin(w * np.asarray(t, dtype=float))

    def thermal_drift(self, t: np.ndarray) -> np.ndarray:
        """The rate's thermal drift [deg/s] at the times ``t`` [s] (see the module docstring)."""
        w = 2.0 * np.pi / self.temp_cycle_s
        wl = w * self.thermal_lag_s
        size = self.thermal_deg_h_per_degc / 3600.0 * self.temp_swing_degc / math.sqrt(1.0 + wl * wl)
        return size * np.sin(w * np.asarray(t, dtype=float) - math.atan(wl))

    @property
    def any(self) -> bool:
        """Whether any effect changes the output."""
        return self != SensorEffects()


class EffectsChain:
    """Applies :class:`SensorEffects` to blocks of ``n`` gyros' rates, carrying the filters' states.

    Parameters
    ----------
    effects : the effects.
    n : number of gyros.
    rate_hz : sample rate [Hz].
    rng : the generator of the Markov noise.
    """

    def __init__(self, effects: SensorEffects, n: int, rate_hz: float, rng: np.random.Generator) -> None:
        self.effects = effects
        self._rate_hz = rate_hz
        self._rng = rng
        self._done = 0
        e = effects
        self._markov_a = math.exp(-1.0 / (rate_hz * e.markov_tau_s))
        self._markov = rng.standard_normal((1, n)) * e.markov_sigma if e.markov_sigma > 0 else None
        self._lowpass_a = None if e.lowpass_hz is None else math.exp(-2.0 * math.pi * e.lowpass_hz / rate_hz)
        self._lowpass_zi = None  # set from the first sample (the filter starts settled)
        self._ma_zi = None

    def apply(self, block: np.ndarray) -> np.ndarray:
        """The block (count, n) [deg/s] as the sensor outputs it."""
        from scipy.signal import lfilter

        e = self.effects
        out = np.array(block, dtype=float)
        count = out.shape[0]
        if count == 0:
            return out
        t = (self._done + np.arange(count)) / self._rate_hz
        self._done += count
        if self._markov is not None:
            a = self._markov_a
            z = self._rng.standard_normal(out.shape) * (e.markov_sigma * math.sqrt(1.0 - a * a))
            y, zi = lfilter([1.0], [1.0, -a], z, axis=0, zi=a * self._markov)
            self._markov = zi / a
            out += y
        if e.warmup_deg_s:
            out += (e.warmup_deg_s * -np.expm1(-t / e.warmup_s))[:, None]
        if e.cycle_deg_s:
            out += (e.cycle_deg_s * np.sin(2.0 * np.pi * t / e.cycle_s))[:, None]
        if e.tone_deg_s:
            out += (e.tone_deg_s * np.sin(2.0 * np.pi * e.tone_hz * t))[:, None]
        if e.thermal_deg_h_per_degc and e.temp_swing_degc:
            out += e.thermal_drift(t)[:, None]
        if self._lowpass_a is not None:
            a = self._lowpass_a
            if self._lowpass_zi is None:
                self._lowpass_zi = a * out[:1]
            out, self._lowpass_zi = lfilter([1.0 - a], [1.0, -a], out, axis=0, zi=self._lowpass_zi)
        if e.moving_average > 1:
            length = int(e.moving_average)
            if self._ma_zi is None:  # as if the first sample had been there forever
                b = np.ones(length) / length
                self._ma_zi = np.cumsum(b[::-1])[::-1][1:, None] * out[:1]
            out, self._ma_zi = lfilter(np.ones(length) / length, [1.0], out, axis=0, zi=self._ma_zi)
        if e.lsb is not None:
            out = np.round(out / e.lsb) * e.lsb
        return out
