"""A gyro column asked for twice (``--gyro-columns gyro1,gyro1``) is a one-line error, not a traceback
from a fusion of a gyro with itself."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording


def test_a_gyro_column_asked_for_twice_is_refused(tmp_path):
    path = tmp_path / "three.csv"
    rows = "\n".join(f"{k / 100:.2f},{v:.4f},{-v:.4f}" for k, v in enumerate(np.linspace(0, 1, 50)))
    path.write_text("t,gyro1,gyro2\n" + rows + "\n")
    with pytest.raises(DataError, match="the gyro columns asked for name gyro1 twice") as error:
        load_recording(path, gyro_columns=["gyro1", "GYRO1"])
    assert str(error.value).startswith(f"{path}") and "\n" not in str(error.value)
    assert load_recording(path, gyro_columns=["gyro2", "gyro1"]).names == ("gyro2", "gyro1")
