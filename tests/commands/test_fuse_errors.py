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


def test_the_notes_name_the_file_once_and_the_gaps_once(capsys, tmp_path):
    data = simulate_paper_array(3000, seed=4)
    keep = np.ones(3000, dtype=bool)
    keep[1000:1050] = False  # a 0.5 s gap
    path = tmp_path / "gappy.csv"
    rows = "\n".join(",".join(f"{v:.9g}" for v in row) for row in data[keep])
    path.write_text("gx,gy,gz\n" + rows + "\n")  # no time column: the loader warns it assumes 100 Hz
    assert main(["fuse", str(path)]) == 0
    _, err = capsys.readouterr()
    assert f"warning: {path}: no sample rate given" in err and f"{path}: {path}" not in err
    path_t = tmp_path / "gappy_t.csv"
    write_recording(path_t, (np.arange(3000) / 100.0)[keep], data[keep], rate_hz=100.0)
    assert main(["fuse", str(path_t)]) == 0
    _, err = capsys.readouterr()
    assert err.count("2,950 samples used of a 3,000-sample span") == 1
