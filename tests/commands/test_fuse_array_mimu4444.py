"""``vgyro fuse --array`` on the real MIMU4444 stream (eight MPU-9150, the even ones upside down;
../shared/realdata/mimu4444, MIT licence, (c) 2021 Håkan Carlsson), read by the tests' own decoder.

Turning: the noise model from a static stretch (``vgyro analyze``, passed as ``--params``), the turns
kept (``--detrend none``): each fused axis follows IMU 1's axis through the motion, and a wrong map
does not. At rest: each fused axis beats one IMU at the same bandwidth.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.mimu4444 import GYRO_LSB_DEG_S, MIMU_DIR, RATE_HZ, gyro_counts, static_segments
from vgyro_gui.assets import resource_path
from vgyro_gui.cli import main
from vgyro_gui.core.analysis import analyze_recording
from vgyro_gui.core.fusion.bandwidth import LowPass
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.results import analysis_to_json
from vgyro_gui.io.writer import write_recording

pytestmark = pytest.mark.skipif(
    not (MIMU_DIR / "exp_1_data.bin").exists(), reason=f"{MIMU_DIR} absent (the real MIMU4444 data)"
)
DESCRIPTION = resource_path("frames") / "mimu4444.toml"
NAMES = [f"gyro{i}_{a}" for i in range(1, 9) for a in "xyz"]
#: the slice fused through the turns: the end of static stretch 1, turn 1, stretch 2, turn 2 (packets)
TURNS = slice(1300, 3200)
BANDWIDTH_HZ = 5.0
#: VG2's ARMA of VG1's output: AR(1), whose least-squares fit stays stationary on the turns (the
#: default (2, 1) fits the turns as a unit root and falls back to a slow maximum-likelihood fit)
ARMA = ("--arma", "1,0")


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """(rates (packets, 8, 3) deg/s, static stretches, folder with rest.json, turns.csv, rest2.csv)."""
    folder = tmp_path_factory.mktemp("mimu")
    rates = gyro_counts() * GYRO_LSB_DEG_S
    flat = rates.reshape(len(rates), 24)
    t = np.arange(len(rates)) / RATE_HZ
    segments = static_segments()

    def write(name, rows):
        write_recording(folder / name, t[rows] - t[rows][0], flat[rows], NAMES, rate_hz=RATE_HZ)

    (a, b), (c, d) = segments[0], segments[1]
    write("rest.csv", slice(a, b + 1))
    write("rest2.csv", slice(c, d + 1))
    write("turns.csv", TURNS)
    rest = analyze_recording(load_recording(folder / "rest.csv"))
    (folder / "rest.json").write_text(json.dumps(analysis_to_json(rest)))
    return rates, segments, folder


def _follows_imu1(board, description, tmp_path, capsys) -> np.ndarray:
    """Correlation of each fused axis (VG1 at BANDWIDTH_HZ) with IMU 1's axis through the same
    first-order low-pass, over the moving packets of the slice."""
    rates, segments, folder = board
    out = tmp_path / "fused.csv"
    args = [
        "fuse",
        str(folder / "turns.csv"),
        "--array",
        str(description),
        "--params",
        str(folder / "rest.json"),
    ]
    args += ["--detrend", "none", "--bandwidth", str(BANDWIDTH_HZ), *ARMA, "--output", str(out)]
    assert main(args) == 0
    capsys.readouterr()
    vg1 = load_recording(out).gyros[:, :3]
    packets = np.arange(len(rates))[TURNS]
    moving = np.ones(packets.size, dtype=bool)
    for first, last in segments:
        moving &= (packets < first) | (packets > last)
    assert moving.sum() > 200  # two turns of about 3 s
    imu1 = rates[TURNS, 0, :]
    reference = np.column_stack([LowPass(BANDWIDTH_HZ, RATE_HZ).update(imu1[:, k]) for k in range(3)])
    return np.array([np.corrcoef(vg1[moving, k], reference[moving, k])[0, 1] for k in range(3)])


def test_while_the_board_turns_each_fused_axis_follows_imu_1s_axis(board, tmp_path, capsys):
    # VG1 at 5 Hz is a first-order 5 Hz response to the common rate: IMU 1 through the same low-pass
    # differs from it by the fused noise (about 0.05 deg/s) and the IMUs' misalignments (a degree:
    # 2 % of the other axes) against turns of 10 to 40 deg/s: a correlation above 0.999
    assert np.all(_follows_imu1(board, DESCRIPTION, tmp_path, capsys) > 0.999)


def test_with_a_wrong_map_the_fused_axes_do_not_follow(board, tmp_path, capsys):
    wrong = tmp_path / "wrong.toml"  # the bottom IMUs taken as mounted like the top ones
    wrong.write_text(DESCRIPTION.read_text().replace('map = "-y,-x,-z"', 'map = "x,y,z"'))
    follows = _follows_imu1(board, wrong, tmp_path, capsys)
    assert np.all(follows < 0.99), follows


def test_at_rest_each_fused_axis_beats_one_imu_at_the_same_bandwidth(board, capsys):
    folder = board[2]
    args = [
        "fuse",
        str(folder / "rest2.csv"),
        "--array",
        str(DESCRIPTION),
        "--bandwidth",
        "2",
        *ARMA,
        "--json",
    ]
    assert main(args) == 0
    doc = json.loads(capsys.readouterr().out)
    for axis, fused in doc["axes"].items():
        best = min(s["std"] for s in fused["single_lowpass"])  # each IMU through the same 2 Hz low-pass
        outputs = fused["outputs"]
        assert fused["bandwidth_hz"] == 2.0 and outputs["vg1"]["bandwidth_hz"] == pytest.approx(2.0, rel=0.01)
        for key in ("vg1", "weighted_mean_lowpass", "full_model"):
            assert outputs[key]["std"] < best, (axis, key, outputs[key]["std"], best)
