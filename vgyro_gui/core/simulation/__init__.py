"""Simulated gyro data with known coefficients.

- :mod:`.noise_sources`: each IEEE Std 952 term as a streaming source (white angle and rate noise,
  the flicker bank, rate random walk, rate ramp);
- :mod:`.gyro_array`: an array of gyros with the five terms (``simulate_array``, ``ArraySimulator``),
  what ``vgyro simulate``, the simulated serial device and the tests use;
- :mod:`.paper_array`: the paper's Section 5 data (Eq. 20: a common ARMA residual) and the
  turntable rate profile of the dynamic check.

The simulated serial device itself (a pseudo-terminal) is :mod:`vgyro_gui.acquisition.simulated_device`.
"""
