"""A failure of the Kalman, ARMA or fit code reaches the user as one line naming what could not be
computed and why, never a traceback (the CLI) or an "internal error" (the GUI's workers)."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzing import run_cli_output

from vgyro_gui.core.failures import computing, numerical_failure
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.errors import DataError
from vgyro_gui.io.writer import write_recording


def test_one_sensor_recorded_twice_is_one_line(tmp_path, capsys):
    gyro = simulate_array(PAPER_PRESET[:1], 6000, 100.0, seed=1)
    twin = gyro + 1e-9 * np.random.default_rng(1).normal(size=gyro.shape)
    path = tmp_path / "twice.csv"
    write_recording(path, np.arange(6000) / 100.0, np.hstack([gyro, gyro, twin]))
    code, err = run_cli_output(["fuse", str(path)], capsys)
    # refused before any filter runs (core.duplicates), in one line naming the pairs
    assert code == 2 and err.startswith(f"error: {path}: gyro1 and gyro2") and err.count("\n") == 1
    assert "recorded twice" in err


@pytest.mark.parametrize(
    ("exc", "expected"),
    [
        (ValueError("the Kalman gain does not converge (changes by 1e-6 per doubling)"), "no steady state"),
        (ValueError("R must be positive definite"), "white-noise covariance is singular"),
        (np.linalg.LinAlgError("Singular matrix"), "could not be computed: Singular matrix"),
        (ZeroDivisionError("float division by zero"), "could not be computed: float division by zero"),
        (MemoryError(), "not enough memory"),
    ],
)
def test_numerical_failures_become_one_data_error_line(exc, expected):
    with pytest.raises(DataError, match=expected) as info:
        with computing("the fusion", "rec.csv"):
            raise exc
    assert str(info.value).startswith("rec.csv: the fusion could not be computed") and "\n" not in str(
        info.value
    )


def test_errors_meant_for_the_user_and_bugs_pass_through():
    with pytest.raises(DataError, match="^mine$"):
        with computing("the fusion"):
            raise DataError("mine")
    with pytest.raises(KeyError):
        with computing("the fusion"):
            raise KeyError("a bug stays a bug")
    assert str(numerical_failure("x", ValueError("a\nb"))) == "x could not be computed: a b"
