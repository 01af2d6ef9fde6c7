"""core.array: axis maps checked as rotations, board axes over a recording's columns, saved noise
mapped onto an axis (a negated channel keeps its terms; its correlations change sign)."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.array.axis_map import checked_rotation, map_text, parse_axis_map
from vgyro_gui.core.array.board import Board, Imu
from vgyro_gui.core.array.fusion import ChannelNoise, axis_noise
from vgyro_gui.core.noise.terms import Coefficient, NoiseTerms
from vgyro_gui.errors import DataError

BOTTOM = np.array([[0, -1, 0], [-1, 0, 0], [0, 0, -1]], dtype=float)


def _imu(name: str, rotation: np.ndarray) -> Imu:
    return Imu(name, (f"g{name}_x", f"g{name}_y", f"g{name}_z"), (), rotation)


def test_a_map_string_is_the_matrix_of_board_axes_in_imu_axes():
    assert np.array_equal(parse_axis_map("-y,-x,-z"), BOTTOM)
    assert np.array_equal(parse_axis_map(" x, +y ,z"), np.eye(3))
    assert map_text(BOTTOM) == "-y,-x,-z"
    # board = M @ imu: an IMU turned upside down about its x=-y diagonal reads the board's x on its -y
    imu_rate = BOTTOM.T @ np.array([1.0, 2.0, 3.0])
    assert np.allclose(parse_axis_map("-y,-x,-z") @ imu_rate, [1.0, 2.0, 3.0])


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        ("x,y", "three signed axes"),
        ("x,x,z", "each of x, y and z must appear once"),
        ("x,y,w", "three signed axes"),
        ("-x,y,z", "mirror"),  # one sign flipped: determinant -1
        ([[1, 0, 0], [0, 1, 0], [0, 0, 2]], "not orthonormal"),
        ([[1, 0], [0, 1]], "not an axis map"),
        ([[1, 0, 0], [0, 1, 0], [0, 0, True]], "not an axis map"),
        (3, "not an axis map"),
    ],
)
def test_a_bad_map_is_refused_with_the_reason(value, problem):
    with pytest.raises(DataError, match=problem):
        parse_axis_map(value)


def test_a_rotation_typed_to_four_decimals_is_accepted_and_made_exact():
    c = 0.7071  # 45 degrees about z, as a user types it
    r = parse_axis_map([[c, -c, 0], [c, c, 0], [0, 0, 1]])
    assert np.allclose(r @ r.T, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(r), 1.0)
    with pytest.raises(DataError, match="not orthonormal"):
        checked_rotation(np.array([[0.8, -0.8, 0], [0.8, 0.8, 0], [0, 0, 1]]))


def test_the_board_frame_is_the_first_imus_and_a_nan_spreads_only_where_used():
    tilted = parse_axis_map("y,z,x")  # the description's frame is not IMU 1's
    board = Board((_imu("1", tilted), _imu("2", tilted @ BOTTOM)), "b.toml")
    assert np.allclose(board.rotation(0), np.eye(3)) and board.map_texts() == ("x,y,z", "-y,-x,-z")
    names = ("g1_x", "g1_y", "g1_z", "g2_x", "g2_y", "g2_z")
    x, y, z = board.axes(names)
    assert x.labels == ("g1_x", "-g2_y") and z.labels == ("g1_z", "-g2_z")
    data = np.arange(12, dtype=float).reshape(2, 6)
    data[1, 5] = np.nan  # g2_z missing: only the z axis loses IMU 2's value
    assert np.array_equal(x.rates(data), [[0.0, -4.0], [6.0, -10.0]])
    assert np.isnan(z.rates(data)[1, 1]) and np.isfinite(y.rates(data)).all()
    missing = r"^b\.toml: imus\[1\]\.gyros: 'g2_z' is not a gyro column of rec\.csv"
    with pytest.raises(DataError, match=missing):
        board.axes(names[:5], "rec.csv")


def test_a_mixing_map_weights_the_imus_gyros():
    c = np.sqrt(0.5)
    turned = np.array([[c, -c, 0], [c, c, 0], [0, 0, 1]])
    board = Board((_imu("1", np.eye(3)), _imu("2", turned)))
    x = board.axes(("g1_x", "g1_y", "g1_z", "g2_x", "g2_y", "g2_z"))[0]
    assert x.labels == ("g1_x", "2:x") and x.signed[1] is None
    rates = x.rates(np.array([[0.0, 0, 0, 1.0, 1.0, 5.0]]))
    assert np.allclose(rates, [[0.0, 0.0]])  # c * 1 - c * 1


def _terms(n_value: float) -> NoiseTerms:
    none = Coefficient(None, None, None, "")
    return NoiseTerms(none, Coefficient(n_value, 0.01, None, "deg/h^0.5"), none, none, none)


def test_saved_noise_maps_onto_an_axis_with_the_signs_of_its_channels():
    board = Board((_imu("1", np.eye(3)), _imu("2", BOTTOM), _imu("3", np.eye(3))))
    names = tuple(f"g{i}_{a}" for i in "123" for a in "xyz")
    rho = np.eye(9)
    rho[0, 4] = rho[4, 0] = 0.3  # g1_x with g2_y
    rho[0, 6] = rho[6, 0] = 0.2  # g1_x with g3_x
    noise = ChannelNoise(names, tuple(_terms(float(k + 1)) for k in range(9)), rho)
    x = board.axes(names)[0]
    terms, corr = axis_noise(x, noise)
    assert [t.angle_random_walk.value for t in terms] == [1.0, 5.0, 7.0]  # g1_x, g2_y, g3_x
    assert np.allclose(corr, [[1, -0.3, 0.2], [-0.3, 1, 0], [0.2, 0, 1]])  # -g2_y: sign flipped
    c = np.sqrt(0.5)
    mixed = Board((_imu("1", np.eye(3)), _imu("2", np.array([[c, -c, 0], [c, c, 0], [0, 0, 1]]))))
    with pytest.raises(DataError, match="IMU 2 mixes its gyros"):
        axis_noise(mixed.axes(names[:6])[0], noise)


def test_fuse_board_fuses_each_axis_with_the_gaps_of_its_channels():
    from vgyro_gui.core.array.fusion import fuse_board
    from vgyro_gui.core.fusion.pipeline import FusionOptions
    from vgyro_gui.core.fusion.recording_input import FusionInput
    from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

    samples, rate_hz = 400, 100.0
    data = simulate_array(PAPER_PRESET[:2] * 3, samples, rate_hz, seed=5)  # columns g1_x..g1_z, g2_x..g2_z
    data[100:110] = np.nan  # a gap: ten rows without any gyro
    data[200, 5] = np.nan  # g2_z alone missing once: only the z axis has a missing cell
    names = ("g1_x", "g1_y", "g1_z", "g2_x", "g2_y", "g2_z")
    given = FusionInput(data, np.arange(samples) / rate_hz, names, rate_hz)
    board = Board((_imu("1", np.eye(3)), _imu("2", BOTTOM)))
    done = []
    axes = fuse_board(given, board, FusionOptions(dynamic=False), on_axis=done.append)
    assert [a.axis for a in axes] == ["x", "y", "z"] and done == list(axes)
    assert [a.result.missing_rows for a in axes] == [10, 10, 10]
    assert [a.result.missing_cells for a in axes] == [0, 0, 1]
    assert axes[0].result.names == ("g1_x", "-g2_y")
    with pytest.raises(DataError, match="fusion needs at least 2 IMUs"):
        fuse_board(given, Board((_imu("1", np.eye(3)),), "one.toml"))


def test_the_summary_reuses_a_signed_channels_analysis_and_analyses_a_mixed_axis(tmp_path):
    from vgyro_gui.core.analysis import analyze_recording
    from vgyro_gui.core.array.summary import board_summary
    from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
    from vgyro_gui.io.loader import load_recording
    from vgyro_gui.io.writer import write_recording

    names = ["g1_x", "g1_y", "g1_z", "g2_x", "g2_y", "g2_z"]
    path = tmp_path / "rest.csv"
    write_recording(path, np.arange(600) / 100.0, simulate_array(PAPER_PRESET * 2, 600, 100.0, seed=8), names)
    recording = load_recording(path)
    analysis = analyze_recording(recording)
    turned = parse_axis_map([[np.sqrt(0.5), -np.sqrt(0.5), 0], [np.sqrt(0.5), np.sqrt(0.5), 0], [0, 0, 1]])
    x, _, z = board_summary(recording, Board((_imu("1", np.eye(3)), _imu("2", turned))), analysis)
    n_of = {g.name: g.joint.terms.angle_random_walk.value for g in analysis.gyros}
    assert z.channels.labels == ("g1_z", "g2_z") and z.spreads[0].values == (n_of["g1_z"], n_of["g2_z"])
    assert x.channels.labels == ("g1_x", "2:x")
    mixed = x.spreads[0].values[1]  # IMU 2's x: (g2_x - g2_y) / sqrt 2, analysed as mapped
    assert mixed is not None and mixed not in n_of.values()
    # two independent gyros of N1, N2 mixed half and half: N = sqrt((N1^2 + N2^2) / 2)
    assert mixed == pytest.approx(np.sqrt((n_of["g2_x"] ** 2 + n_of["g2_y"] ** 2) / 2), rel=0.15)
    assert x.spreads[0].minimum == min(n_of["g1_x"], mixed) and x.correlation.shape == (2, 2)
