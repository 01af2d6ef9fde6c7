"""``vgyro fuse`` errors from the pipeline name the file (and the gyro) in one line."""

from __future__ import annotations

import numpy as np

from vgyro_gui.cli import main
from vgyro_gui.core.simulation.paper_array import simulate_paper_array
from vgyro_gui.io.writer import write_recording


def test_a_constant_gyro_names_the_file_and_the_gyro(capsys, tmp_path):
    data = simulate_paper_array(1000, seed=3)
    data[:, 2] = 0.5
    path = tmp_path / "stuck.csv"
    write_recording(path, np.arange(1000) / 100.0, data, rate_hz=100.0)
    status = main(["fuse", str(path)])
    _, err = capsys.readouterr()
    assert status == 2
    gyro = (
        "gyro3: the rate is constant over all 1000 samples: there is no noise to fit the noise terms to "
        "(a stuck or dead channel? leave it out with --gyro-columns)"
    )
    assert err.endswith(f"\nerror: {path}: {gyro}\n") and err.startswith("note: gyro3 is stuck: one value")
