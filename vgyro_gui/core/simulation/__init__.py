"""Simulated gyro data with known coefficients.

- :mod:`.noise_sources`: each IEEE Std 952 term as a streaming source (white angle and rate noise,
  the flicker bank, rate random walk, rate ramp);
- :mod:`.gyro_array`: an array of gyros with the five terms (``simulate_array``, ``ArraySimulator``),
  what ``vgyro simulate``, the simulated serial device and the tests use;
- :mod:`.paper_array`: the paper's Section 5 data (Eq. 20: a common ARMA residual) and the
  turntable rate profile of the dynamic check.

The simulated serial device itself (a pseudo-terminal) is :mod:`vgyro_gui.acquisition.simulated_device`.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

core.simulation.gyro_array (and core.simulation.noise_sources)

```python
GyroNoise(Q=0.0, N=0.0, B=0.0, K=0.0, R=0.0)   # frozen; Q deg, N deg/h^0.5, B deg/h, K deg/h^1.5, R deg/h^2
PAPER_PRESET: tuple[GyroNoise, GyroNoise, GyroNoise]   # the paper's Table 1 levels, Q = 0.001 deg, R = 0
simulate_array(noises, samples, rate_hz, seed=None, correlation=None, common_mode=None) -> ndarray (samples,
    n) deg/s
ArraySimulator(noises, rate_hz, seed=None, correlation=None, common_mode=None).next_block(count) -> ndarray
    (count, n)
```
`correlation` is an n x n matrix for the gyros' white (ARW) noise; `common_mode` is a callable or
array added to every gyro. `simulate_array` is the streaming generator run once, so both give the
same numbers for the same seed.
Also: `GyroNoise.in_seconds()` (Q deg, N deg/s^0.5, B deg/s, K deg/s^1.5, R deg/s^2);
`ArraySimulator.seed` (the seed in use, fresh entropy when None was given), `.samples_done`
(the next block starts at `t = samples_done / rate_hz`), `.n_gyros`, `.rate_hz`. Bad parameters
raise `DataError`. The terms live in `core.simulation.noise_sources`; B is a bank of 19 AR(1) processes
(time constants T..1e9 T) whose Allan deviation is flat at 0.664 B within 0.05 % from 2 T to 1e8 T
(0.02 s to 11.6 days at 100 Hz); `FLICKER_ADEV_FACTOR`, `flicker_bank().allan_variance(m)`.
`vgyro_gui.commands.simulate.write_simulation(path, preset, samples, rate_hz, seed, units, digits,
noises=None, names=None)` is the CLI's writer (used by `scripts/make_sample_recording.py`);
`vgyro simulate --params ANALYSIS.json` simulates the gyros of a saved analysis (identified
coefficients, 0 for the others; its rate and length unless given).

Real sensor effects (`core.simulation.sensor_effects`, issue 12), applied after the terms and the
common mode, from their own child seed (the terms' numbers do not change; `effects=None` or
`SensorEffects()` is bit-for-bit the old output):
```python
SensorEffects(lowpass_hz=None, moving_average=1, lsb=None, markov_sigma=0.0, markov_tau_s=1.0,
              warmup_deg_s=0.0, warmup_s=600.0, cycle_deg_s=0.0, cycle_s=1800.0)   # frozen, DataError
simulate_array(..., effects=None); ArraySimulator(..., effects=None)
core.simulation.from_terms
noise_from_terms(NoiseTerms) -> GyroNoise          # identified values, 0 for the others
simulated_allan(terms_seq, samples, rate_hz, taus="octave", seed=0, progress=None) -> [AllanResult]
```
Order: Markov (first-order Gauss-Markov, std deg/s, Tc s), warm-up `A (1 - e^(-t/T))` and cycle
`A sin(2 pi t / P)`, one-pole low-pass (-3 dB Hz), moving average (samples), rounding to `lsb` deg/s.
"""
