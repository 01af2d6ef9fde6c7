"""Stuck and clipped samples: found where a channel stops measuring, quiet on noise and on real data."""

from __future__ import annotations

import numpy as np
import pytest
from mimu4444 import GYRO_LSB_DEG_S, MIMU_DIR, gyro_counts, static_segments

from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.core.stuck import MIN_RUN, find_stuck
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording


def test_quiet_on_gaussian_noise_fine_or_quantized_down_to_a_fifth_of_its_quantum():
    rng = np.random.default_rng(0)
    fine = rng.normal(0.0, 0.1, (10**6, 2))
    assert find_stuck(fine).count == 0
    for sigma_lsb in (1.0, 0.5, 0.2):  # at 0.2 LSB nine samples in ten are on one level: long runs
        quantized = np.round(rng.normal(0.3, sigma_lsb, (10**6, 2)))
        assert find_stuck(quantized).count == 0, sigma_lsb


def test_a_channel_stuck_for_its_second_half_is_found_where_it_sticks():
    x = np.round(np.random.default_rng(1).normal(0.0, 6.0, (200_000, 2))) * 0.05  # 0.05 deg/s steps
    x[120_000:, 1] = x[120_000, 1]
    found = find_stuck(x)
    assert [(r.gyro, r.start, r.length) for r in found.runs] == [(1, 120_000, 80_000)]
    assert found.rails == () and found.constant == ()
    note = found.note(np.arange(len(x)) / 100.0, ("a", "b"))
    assert (
        note.startswith("b is stuck in 1 run (80,000 samples): 80,000 samples at")
        and "t = 1200.000 s" in note
    )


def test_a_run_of_ten_equal_samples_in_fine_grained_data_is_stuck_but_nine_are_not():
    x = np.random.default_rng(2).normal(size=(10_000, 1))
    x[500 : 500 + MIN_RUN - 1, 0] = 1.0
    assert find_stuck(x).count == 0
    x[500 : 500 + MIN_RUN, 0] = 1.0
    assert [(r.start, r.length) for r in find_stuck(x).runs] == [(500, MIN_RUN)]


def test_a_saturated_plateau_and_a_clipped_side_are_rails_a_dead_channel_is_constant():
    rng = np.random.default_rng(3)
    x = np.round(rng.normal(0.0, 4.0, (100_000, 3))) * 0.05
    x[30_000:32_000, 0] = 300.0  # full scale for 20 s at 100 Hz
    x[:, 1] = np.maximum(x[:, 1], -0.1)  # a side clipped: its tail piled up on the rail
    x[:, 2] = 0.25
    found = find_stuck(x)
    assert [(r.gyro, r.value, r.samples) for r in found.rails] == [
        (0, 300.0, 2_000),
        (1, -0.1, int(np.count_nonzero(x[:, 1] == -0.1))),
    ]
    assert found.constant == (2,)
    assert [(r.gyro, r.start, r.length) for r in found.runs] == [(0, 30_000, 2_000)]


def test_missing_samples_are_left_out_and_runs_keep_their_rows():
    x = np.random.default_rng(4).normal(size=(5_000, 1))
    x[100:110, 0] = np.nan
    x[1_000:1_050, 0] = 2.0
    assert [(r.start, r.length) for r in find_stuck(x).runs] == [(1_000, 50)]


def test_the_real_board_is_clipped_only_where_it_spun_past_full_scale():
    if not MIMU_DIR.is_dir():
        pytest.skip(f"real data not found at {MIMU_DIR}")
    counts = gyro_counts()
    gyros = counts.reshape(len(counts), 24) * GYRO_LSB_DEG_S
    for first, last in static_segments():
        assert find_stuck(gyros[first : last + 1]).count == 0
    found = find_stuck(gyros)  # with the motion from 470 s on: the MPU-9150's +-2000 deg/s range
    assert found.runs == () and len(found.rails) > 0
    assert all(abs(rail.value) == pytest.approx(32767 * GYRO_LSB_DEG_S, abs=0.1) for rail in found.rails)


def test_the_analysis_says_so_and_its_json_lists_them(tmp_path):
    rng = np.random.default_rng(5)
    x = rng.normal(0.0, 0.1, (20_000, 2))
    x[10_000:, 0] = x[10_000, 0]
    path = tmp_path / "stuck.csv"
    write_recording(path, np.arange(len(x)) / 100.0, x, rate_hz=100.0)
    analysis = analyze_recording(load_recording(path), AnalysisSettings())
    assert any(note.startswith("gyro1 is stuck in 1 run (10,000 samples)") for note in analysis.notes)
    [run] = analysis.quality.to_dict()["stuck_runs"]
    assert (run["gyro"], run["start"], run["length"]) == (0, 10_000, 10_000)
    assert run["value"] == pytest.approx(x[10_000, 0], rel=1e-9)


def test_the_gyros_with_stuck_or_clipped_samples_are_named_by_index():
    x = np.random.default_rng(6).normal(size=(5_000, 3))
    x[1_000:1_050, 1] = 2.0
    x[:, 2] = 0.5
    assert find_stuck(x).gyros == {1, 2}


def test_the_rails_of_many_gyros_at_one_value_are_one_clause():
    rng = np.random.default_rng(7)
    x = np.round(rng.normal(0.0, 4.0, (50_000, 5))) * 0.05
    x[10_000:10_100, :] = 300.0  # every gyro at full scale for 1 s (a plateau: stuck runs too)
    x[20_000:20_150, 0] = 300.0
    note = find_stuck(x).note(np.arange(len(x)) / 100.0, tuple("abcde"))
    assert "; 5 gyros (a, b, c and 2 more) are clipped at +300 deg/s (100 to 250 samples each" in note
    assert note.count("clipped at") == 1
    assert note.endswith("the results of those gyros are doubtful")


def test_the_rows_given_are_the_only_ones_looked_at():
    rng = np.random.default_rng(8)
    x = np.round(rng.normal(0.0, 4.0, (50_000, 2))) * 0.05
    x[30_000:32_000, 0] = 300.0  # clipped in a turn
    x[40_000:40_500, 1] = x[40_000, 1]  # stuck at rest
    rest = np.ones(len(x), bool)
    rest[29_000:33_000] = False
    found = find_stuck(x, rest)
    assert found.rails == ()
    assert [(r.gyro, r.start, r.length) for r in found.runs] == [(1, 40_000, 500)]


def test_with_the_motion_left_out_its_clipped_samples_do_not_make_the_results_doubtful():
    """A board spun past full scale between static stretches: ``segment="static"`` analyses the stretches,
    where nothing is clipped, so neither the note nor the flags say the results are doubtful; the note
    says what was left out."""
    from vgyro_gui.core.flags import CLIPPED, gyro_flags
    from vgyro_gui.core.gridded import prepare
    from vgyro_gui.core.recording import Recording

    rng = np.random.default_rng(9)
    x = np.round(rng.normal(0.0, 4.0, (60_000, 3))) * 0.05
    t = np.arange(len(x)) / 100.0
    for start in (150.0, 350.0):  # two turns, clipped at +-300 deg/s for most of a second
        inside = (t >= start) & (t < start + 3.0)
        x[inside] += np.clip(900.0 * np.sin(np.pi * (t[inside] - start) / 3.0), -300, 300)[:, None]
    x = np.clip(x, -300.0, 300.0)
    recording = Recording(path=None, t=t, gyros=x, names=("a", "b", "c"), rate_hz=100.0, gaps=())
    whole = prepare(recording, "all")
    assert len(whole.quality.stuck.rails) == 3 and CLIPPED in gyro_flags(whole.quality, 0)
    static = prepare(recording, "static")
    assert static.quality.stuck.count == 0 and not gyro_flags(static.quality, 0)
    assert not any("clipped at" in note for note in static.notes)
    assert any("stuck or clipped samples of 3 gyros" in note for note in static.notes)
