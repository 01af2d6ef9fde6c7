"""The gap and spike policy shared by the analysis and the fusion (core.gridded, core.analysis)."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.analysis import AnalysisSettings, analyze_recording
from vgyro_gui.core.fusion.recording_input import fusion_input
from vgyro_gui.core.recording import Recording
from vgyro_gui.core.simulation.gyro_array import GyroNoise, simulate_array
from vgyro_gui.errors import DataError
from vgyro_gui.io.gaps import find_gaps

RATE = 100.0


def _recording(data: np.ndarray, keep: np.ndarray) -> Recording:
    """The rows ``keep`` of ``data`` as a recording whose t shows the missing ones as gaps."""
    t = np.flatnonzero(keep) / RATE
    return Recording(path=None, t=t, gyros=data[keep], names=("a", "b"), rate_hz=RATE, gaps=find_gaps(t))


def test_on_grid_puts_every_sample_back_in_its_slot():
    # 100 rows (a gap is a step beyond the clock's own spread, read from the steps: 2 gaps in 6 steps
    # would be a clock of its own, io.gaps.gap_threshold)
    data = np.arange(200.0).reshape(100, 2)
    keep = np.ones(100, dtype=bool)
    keep[[3, 6, 7]] = False
    rec = _recording(data, keep)
    t, grid, present = rec.on_grid()
    assert np.array_equal(present, keep) and np.allclose(t, np.arange(100) / RATE)
    assert np.array_equal(grid[keep], data[keep]) and np.isnan(grid[~keep]).all()
    assert rec.missing == 3


def test_fusion_input_hands_over_all_samples_as_a_nan_grid():
    data = simulate_array([GyroNoise(N=0.5)] * 2, 3000, RATE, seed=1)
    keep = np.ones(3000, dtype=bool)
    keep[1000:1100] = False  # a 1 s burst
    keep[2000] = False
    given = fusion_input(_recording(data, keep))
    assert given.samples == 3000 and np.count_nonzero(~np.isnan(given.data[:, 0])) == 2899
    assert np.array_equal(given.data[keep], data[keep]) and np.isnan(given.data[~keep]).all()
    assert given.quality.samples_used == 2899 and given.quality.gaps == 2 and given.quality.longest_gap == 100
    assert "2 gaps" in given.note
    longest = fusion_input(_recording(data, keep), segment="longest")
    assert longest.samples == 1000 and not np.isnan(longest.data).any()


def test_more_gap_than_data_is_refused():
    data = simulate_array([GyroNoise(N=0.5)] * 2, 3000, RATE, seed=1)
    keep = np.zeros(3000, dtype=bool)
    keep[:700] = keep[-700:] = True
    with pytest.raises(DataError, match="more gap than data: 1,400 samples present over a span of 3,000"):
        analyze_recording(_recording(data, keep))


def test_spikes_are_reported_and_harmless_with_despike():
    rng = np.random.default_rng(5)
    clean = simulate_array([GyroNoise(N=0.356, B=0.5)] * 2, 60_000, RATE, seed=2)
    spiky = clean.copy()
    rows = rng.choice(60_000, 8, replace=False)
    spiky[rows, 0] += 50.0
    keep = np.ones(60_000, dtype=bool)
    truth = analyze_recording(_recording(clean, keep))
    kept = analyze_recording(_recording(spiky, keep))
    removed = analyze_recording(_recording(spiky, keep), AnalysisSettings(despike=True))
    spikes = kept.quality.spikes
    assert spikes.count == 8 and set(spikes.rows) == set(rows) and set(spikes.gyros) == {0}
    assert any("8 spikes" in n and "kept as recorded" in n for n in kept.notes)
    assert any("removed as gaps" in n for n in removed.notes)
    n_of = {
        name: r.gyros[0].joint.terms["angle_random_walk"].value
        for name, r in (("truth", truth), ("kept", kept), ("removed", removed))
    }
    assert n_of["kept"] > 1.5 * n_of["truth"]  # the spikes wreck N as recorded
    assert n_of["removed"] == pytest.approx(n_of["truth"], rel=0.01)
    assert removed.gyros[1].allan.adev.tolist() == truth.gyros[1].allan.adev.tolist()


def test_three_percent_of_rows_lost_keeps_n_and_b():
    """1 h at 100 Hz; 3 % of the rows removed: 0.2 % as single rows, the rest as 1 s bursts. B = 6
    deg/h: its floor reached well inside the hour (at B = 2 the record holds too little of the floor
    for B to count as identified, core.noise.resolved: a bound, with or without the gaps)."""
    samples = 360_000
    data = simulate_array([GyroNoise(N=0.356, B=6.0)] * 2, samples, RATE, seed=11)
    rng = np.random.default_rng(12)
    keep = np.ones(samples, dtype=bool)
    for start in rng.choice(samples - 100, int(0.028 * samples / 100), replace=False):
        keep[start : start + 100] = False
    keep[rng.choice(samples, int(0.002 * samples), replace=False)] = False
    assert 0.965 < keep.mean() < 0.975
    whole = analyze_recording(_recording(data, np.ones(samples, dtype=bool)))
    lossy = analyze_recording(_recording(data, keep))
    assert lossy.samples == keep.sum() >= 0.95 * samples and lossy.quality.gaps > 700
    for before, after in zip(whole.gyros, lossy.gyros):
        n0, n1 = (g.joint.terms["angle_random_walk"].value for g in (before, after))
        b0, b1 = (g.joint.terms["bias_instability"].value for g in (before, after))
        assert n1 == pytest.approx(n0, rel=0.03) and b1 == pytest.approx(b0, rel=0.20)


def test_a_recordings_spikes_are_found_once_for_its_analysis_and_its_fusion(monkeypatch):
    from vgyro_gui.core import gridded

    calls = []
    real = gridded.find_spikes
    monkeypatch.setattr(gridded, "find_spikes", lambda gyros: calls.append(gyros.shape) or real(gyros))
    data = simulate_array([GyroNoise(N=0.5)] * 2, 3000, RATE, seed=2)
    data[1500, 1] += 50.0
    keep = np.ones(3000, dtype=bool)
    rec = _recording(data, keep)
    analysis = analyze_recording(rec)
    given = fusion_input(rec)
    assert calls == [(3000, 2)]
    assert analysis.quality.spike_count == given.quality.spike_count == 1
    fusion_input(_recording(data, keep))  # another recording of the same data: its own search
    assert len(calls) == 2


def test_a_recordings_checks_are_found_side_by_side_and_once(monkeypatch):
    """find_all runs the spikes, motion and stuck searches at once (each finding has its own lock: one
    search waiting on another would time out here) and keeps them: asked again, none runs again."""
    import threading

    from vgyro_gui.core import gridded

    data = simulate_array([GyroNoise(N=0.5)] * 2, 3000, RATE, seed=5)
    rec = _recording(data, np.ones(3000, dtype=bool))
    stuck_running, runs = threading.Event(), []
    find_spikes, find_stuck = gridded.find_spikes, gridded.find_stuck

    def spikes(gyros):  # asked for first: under one lock for all findings, the others would wait for it
        runs.append("spikes")
        assert stuck_running.wait(5.0), "the stuck search waited for the spikes'"
        return find_spikes(gyros)

    def stuck(gyros):
        runs.append("stuck")
        stuck_running.set()
        return find_stuck(gyros)

    monkeypatch.setattr(gridded, "find_spikes", spikes)
    monkeypatch.setattr(gridded, "find_stuck", stuck)
    monkeypatch.setattr(gridded, "spikes_of", lambda r: gridded._found(r, spikes))
    monkeypatch.setattr(gridded, "stuck_of", lambda r: gridded._found(r, stuck))
    gridded.find_all(rec)
    assert sorted(runs) == ["spikes", "stuck"]
    assert gridded.spikes_of(rec) is gridded.spikes_of(rec) and gridded.stuck_of(rec).count == 0
    assert sorted(runs) == ["spikes", "stuck"]  # nothing found twice
    # every prepare asks find_all again: once all is found, it starts no threads
    monkeypatch.setattr(gridded, "ThreadPoolExecutor", None)
    gridded.find_all(rec)


def test_a_recordings_checks_go_one_after_the_other_past_the_work_budget(monkeypatch):
    """Side by side the spike and motion searches' work arrays add up (1.6 GB at 12 h x 3 at 1 kHz): past
    PARALLEL_WORK_BYTES they run one at a time."""
    import threading
    import time

    from vgyro_gui.core import gridded

    data = simulate_array([GyroNoise(N=0.5)] * 2, 3000, RATE, seed=6)
    running, most = [0], [0]
    lock = threading.Lock()

    def counted(find):
        def run(gyros):
            with lock:
                running[0] += 1
                most[0] = max(most[0], running[0])
            time.sleep(0.2)  # long enough for a second thread to start meanwhile
            with lock:
                running[0] -= 1
            return find(gyros)

        return run

    spikes, stuck = counted(gridded.find_spikes), counted(gridded.find_stuck)
    monkeypatch.setattr(gridded, "spikes_of", lambda r: gridded._found(r, spikes))
    monkeypatch.setattr(gridded, "stuck_of", lambda r: gridded._found(r, stuck))
    gridded.find_all(_recording(data, np.ones(3000, dtype=bool)))
    assert most[0] == 2  # a small record: side by side
    most[0] = 0
    monkeypatch.setattr(gridded, "PARALLEL_WORK_BYTES", 2 * gridded.CHECK_WORK_BYTES * data.size - 1)
    gridded.find_all(_recording(data, np.ones(3000, dtype=bool)))
    assert most[0] == 1
