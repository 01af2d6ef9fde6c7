"""A small recording with every fault the analysis reports, for the summary and report tests."""

from __future__ import annotations

import numpy as np

from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

RATE = 100.0
NAMES = ("gyro1", "gyro2", "gyro3")


def faulty_rates() -> tuple[np.ndarray, np.ndarray]:
    """``(t, rates)``: 8,000 samples of three gyros at 100 Hz, with a 100-sample gap (t = 20-21 s), a
    5 deg/s spike on gyro2 (t = 30 s), 40 stuck samples on gyro3 (t = 50 s) and a 2 deg/s turn of all
    three (t = 60-61.5 s): 7,900 rows."""
    x = simulate_array(PAPER_PRESET, 8000, RATE, seed=5)
    t = np.arange(len(x)) / RATE
    x[3000, 1] += 5.0
    x[5000:5040, 2] = x[5000, 2]
    x[6000:6150, :] += 2.0 * np.sin(np.linspace(0, np.pi, 150))[:, None]
    keep = np.r_[0:2000, 2100:8000]
    return t[keep], x[keep]
