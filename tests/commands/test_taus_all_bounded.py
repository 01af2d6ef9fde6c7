"""``--taus all`` on a long record: the curve on every tau, the range fits on the octave taus (their
AVAR covariance costs the square of the taus: 5,000 taus ran past 5 min and 7 GB), said in a note."""

from __future__ import annotations

import json

import numpy as np

from vgyro_gui.cli import main
from vgyro_gui.core.analysis import MAX_FIT_TAUS
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.writer import write_recording


def test_a_dense_grid_is_reported_whole_and_fitted_on_the_octave_taus(tmp_path, capsys):
    samples = 6000  # "all": samples // 4 = 1,500 taus, beyond MAX_FIT_TAUS
    path = tmp_path / "dense.csv"
    write_recording(path, np.arange(samples) / 100.0, simulate_array(PAPER_PRESET, samples, 100.0, seed=3))
    assert main(["analyze", str(path), "--taus", "all", "--json"]) == 0
    out, err = capsys.readouterr()
    assert f"range fits on the octave taus (1500 taus asked for: at most {MAX_FIT_TAUS}" in err
    gyro = json.loads(out)["gyros"][0]
    assert len(gyro["allan"]["tau_s"]) == 1500  # the curve the user asked for, whole
    octave = {0.01 * 2**k for k in range(12)}
    fitted = [fit for fit in gyro["range_fits"]]
    assert fitted and all(min(abs(fit["tau_min_s"] - t) for t in octave) < 1e-9 for fit in fitted), fitted
