"""``vgyro fuse FILE --array DESC`` and ``vgyro analyze FILE --array DESC`` on a simulated board:
four IMUs (the even ones upside down, (x, y, z) -> (-y, -x, -z)), first at rest, then turning about
each axis at its own frequency; the turning record is fused with the noise model of the rest."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.analysis import analyze_recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.results import analysis_to_json
from vgyro_gui.io.writer import write_recording

RATE_HZ = 100.0
SAMPLES = 600
#: the board's rate about x, y, z, deg/s: 1 deg/s sines at 0.2, 0.3 and 0.45 Hz (nearly uncorrelated
#: over the record), far above the fused noise (about 0.01 deg/s) and well below the 5 Hz the VGs are
#: tuned to: a first-order 5 Hz response lags 0.45 Hz by 5 degrees, a correlation of cos 5 = 0.996
T = np.arange(SAMPLES) / RATE_HZ
BOARD_RATE = np.column_stack([np.sin(2 * np.pi * f * T) for f in (0.2, 0.3, 0.45)])
MAPS = ("x,y,z", "-y,-x,-z") * 2
BOTTOM = np.array([[0, -1, 0], [-1, 0, 0], [0, 0, -1]], dtype=float)
NAMES = [f"g{i}_{a}" for i in (1, 2, 3, 4) for a in "xyz"]
#: VG2's ARMA of VG1's output: AR(1), whose least-squares fit stays stationary on the turns (the default
#: (2, 1) fits the sines as a unit root there and falls back to a slow maximum-likelihood fit)
ARMA = ("--arma", "1,0")


def _description(path, maps=MAPS, gyros=None):
    blocks = []
    for i, m in enumerate(maps, start=1):
        channels = gyros[i - 1] if gyros else [f"g{i}_{a}" for a in "xyz"]
        blocks.append(f'[[imus]]\nname = "{i}"\ngyros = {json.dumps(channels)}\nmap = {json.dumps(m)}\n')
    path.write_text("\n".join(blocks))
    return path


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """(turning recording, description, rest recording, its analysis JSON) of the simulated board."""
    folder = tmp_path_factory.mktemp("board")
    rest = folder / "rest.csv"
    write_recording(
        rest, T, simulate_array(PAPER_PRESET * 4, SAMPLES, RATE_HZ, seed=29), NAMES, rate_hz=RATE_HZ
    )
    analysis = folder / "rest.json"
    analysis.write_text(json.dumps(analysis_to_json(analyze_recording(load_recording(rest)))))
    rotations = [np.eye(3), BOTTOM] * 2
    measured = np.hstack([BOARD_RATE @ r for r in rotations])  # imu = R^T board, row by row
    turning = folder / "turning.csv"
    noise = simulate_array(PAPER_PRESET * 4, SAMPLES, RATE_HZ, seed=30)
    write_recording(turning, T, noise + measured, NAMES, rate_hz=RATE_HZ)
    return turning, _description(folder / "board.toml"), rest, analysis


def _fuse(board, *extra: str, description=None) -> list[str]:
    """``vgyro fuse`` of the turning record with the rest's terms and correlation, VGs at 5 Hz."""
    turning, own, _, analysis = board
    where = own if description is None else description
    return [
        "fuse",
        str(turning),
        "--array",
        str(where),
        "--params",
        str(analysis),
        "--detrend",
        "none",
        *extra,
    ]


def _follows(fused_path) -> np.ndarray:
    """Correlation of each of VG1's x, y, z with the board's rate on that axis, after the warm-up."""
    vg1 = load_recording(fused_path).gyros[SAMPLES // 10 :, :3]
    truth = BOARD_RATE[SAMPLES // 10 :]
    return np.array([np.corrcoef(vg1[:, k], truth[:, k])[0, 1] for k in range(3)])


#: the keys of a single fusion's --json document (io.results.fusion_to_json)
SINGLE_KEYS = {
    "samples", "rate_hz", "single", "mean", "vg1", "vg2", "ratio", "warmup", "parameters", "allan",
    "dynamic", "bandwidth_hz", "comparison", "outputs", "gaps", "notes",
}  # fmt: skip


def test_each_board_axis_is_a_single_fusion_of_its_gyros_with_the_rest_model(board, capsys, tmp_path):
    out = tmp_path / "fused.csv"
    assert main(_fuse(board, "--bandwidth", "5", "--json", "--output", str(out))) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["axes"]) == {"x", "y", "z"} and doc["array"]["frame"] == "IMU 1"
    for axis in "xyz":
        assert SINGLE_KEYS <= set(doc["axes"][axis])
    x_names = ("g1_x", "g2_y", "g3_x", "g4_y")
    assert [g["name"] for g in doc["axes"]["x"]["single"]] == ["g1_x", "-g2_y", "g3_x", "-g4_y"]
    assert [g["name"] for g in doc["axes"]["z"]["single"]] == ["g1_z", "-g2_z", "g3_z", "-g4_z"]
    # the rest's terms and correlation, the negated channels' correlations with their sign flipped
    saved = json.loads(board[3].read_text())
    rho = np.array(saved["correlation"])
    x = [NAMES.index(n) for n in x_names]
    expected = rho[np.ix_(x, x)] * np.outer([1, -1, 1, -1], [1, -1, 1, -1])
    assert np.allclose(doc["axes"]["x"]["parameters"]["correlation"], expected, atol=1e-12)
    n_saved = {g["name"]: g["coefficients"]["angle_random_walk"]["value"] for g in saved["gyros"]}
    used = [t["N"] for t in doc["axes"]["x"]["parameters"]["terms"]]
    assert np.allclose(used, [n_saved[n] for n in x_names])
    fused = load_recording(out)
    assert fused.names == ("vg1_x", "vg1_y", "vg1_z", "vg2_x", "vg2_y", "vg2_z")
    # the bottom IMUs' readings mapped back: VG1 follows the board's rate on every axis
    assert np.all(_follows(out) > 0.99)


def test_a_wrong_map_puts_the_bottom_imu_against_the_top_ones(board, capsys, tmp_path):
    wrong = _description(tmp_path / "wrong.toml", maps=("x,y,z",) * 4)
    out = tmp_path / "fused.csv"
    assert main(_fuse(board, "--bandwidth", "5", "--output", str(out), description=wrong)) == 0
    capsys.readouterr()
    follows = _follows(out)
    assert np.all(follows < 0.95)  # z: the bottom IMUs against the top ones; x and y: half the other axis


def test_the_text_has_one_section_per_axis_with_one_imu_at_the_same_bandwidth(board, capsys):
    _, description, rest, _ = board
    assert main(["fuse", str(rest), "--array", str(description), *ARMA]) == 0
    text = capsys.readouterr().out
    assert [line.split(":")[0] for line in text.splitlines() if line.startswith("==")] == [
        f"== board axis {a} (frame of IMU 1)" for a in "xyz"
    ]
    assert text.count("one IMU at the comparison's bandwidth (") == 3


def test_analyze_array_summarises_each_axis_in_text_json_and_csv(board, capsys, tmp_path):
    _, description, recording, _ = board
    csv = tmp_path / "summary.csv"
    assert (
        main(["analyze", str(recording), "--array", str(description), "--json", "--array-csv", str(csv)]) == 0
    )
    doc = json.loads(capsys.readouterr().out)
    by_name = {g["name"]: g["coefficients"] for g in doc["gyros"]}
    x = doc["array"]["axes"]["x"]
    assert x["gyros"] == ["g1_x", "-g2_y", "g3_x", "-g4_y"]
    arw = x["terms"]["angle_random_walk"]
    assert arw["values"] == [
        by_name[n]["angle_random_walk"]["value"] for n in ("g1_x", "g2_y", "g3_x", "g4_y")
    ]
    assert arw["min"] == min(arw["values"]) and arw["max"] == max(arw["values"])
    assert arw["median"] == float(np.median(arw["values"])) and arw["identified"] == 4
    assert np.array(x["correlation"]).shape == (4, 4)
    rows = csv.read_text().splitlines()
    assert rows[0] == "axis,imu,gyro,term,value,unit,minimum,median,maximum"
    assert len(rows) == 1 + 3 * 3 * 4 and rows[1].startswith("x,1,g1_x,angle_random_walk,")
    assert main(["analyze", str(recording), "--array", str(description)]) == 0
    text = capsys.readouterr().out
    assert "array summary (4 IMUs, board frame of IMU 1):" in text and "  y: g1_y, -g2_x, g3_y, -g4_x" in text


@pytest.mark.parametrize(
    ("command", "extra", "message"),
    [
        (
            "fuse",
            {"gyros": [None, ["g2_x", "g2_y", "g9_z"], None, None]},
            "imus[1].gyros: 'g9_z' is not a gyro column",
        ),
        (
            "analyze",
            {"gyros": [None, None, ["g3_x", "g9_y", "g3_z"], None]},
            "imus[2].gyros: 'g9_y' is not a gyro column",
        ),
        (
            "fuse",
            {"maps": ("x,y,z", "-y,-x,z", "x,y,z", "-y,-x,-z")},
            "imus[1].map: not a rotation but a mirror",
        ),
    ],
)
def test_a_bad_description_is_one_error_line_naming_the_key(board, capsys, tmp_path, command, extra, message):
    recording = board[2]
    gyros = extra.get("gyros")
    if gyros:
        gyros = [g or [f"g{i}_{a}" for a in "xyz"] for i, g in enumerate(gyros, start=1)]
    bad = _description(tmp_path / "bad.toml", maps=extra.get("maps", MAPS), gyros=gyros)
    assert main([command, str(recording), "--array", str(bad)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[-1].startswith(f"error: {bad}: {message}")
