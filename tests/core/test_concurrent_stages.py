"""The stages that run in threads of their own: the fusion's comparison job beside the filters (with its
share of the dynamic check, the comparison outputs' turntable twins), the analysis' gyros side by side,
and the single BLAS thread of the small-matrix work: the same numbers as run one after the other,
failures and cancellation reaching the caller, no thread left running."""

from __future__ import annotations

import threading
from functools import partial

import numpy as np
import pytest

from vgyro_gui.core.analysis import AnalysisSettings, analyze_array, analyze_gyro
from vgyro_gui.core.blas_threads import _thread_setters, single_blas_thread
from vgyro_gui.core.fusion import beside
from vgyro_gui.core.fusion.beside import (
    BESIDE_WORK_COLUMNS,
    CONCURRENT_MAX_GYROS,
    FIXED_BYTES,
    MEMORY_BUDGET_BYTES,
    PIPELINE_WORK_COLUMNS,
    BesideJob,
    runs_beside,
)
from vgyro_gui.core.fusion.comparison_job import run_comparison_job
from vgyro_gui.core.fusion.pipeline import fuse
from vgyro_gui.core.progress import Cancelled
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.errors import DataError

RATE_HZ = 100.0


@pytest.fixture(scope="module")
def array() -> np.ndarray:
    return simulate_array(PAPER_PRESET, 6000, RATE_HZ, seed=21)


def _job(array: np.ndarray, rate_hz: float = RATE_HZ):
    """A comparison job as the pipeline makes it (caught on its way to the thread)."""
    import vgyro_gui.core.fusion.pipeline as pipeline

    jobs = []
    original = pipeline.run_comparison_job

    def caught(job, progress=None):
        jobs.append(job)
        return original(job, progress)

    pipeline.run_comparison_job = caught
    try:
        fuse(array, rate_hz)
    finally:
        pipeline.run_comparison_job = original
    return jobs[0]


def test_the_comparison_thread_gives_the_job_s_numbers_to_the_bit(array):
    job = _job(array)
    expected = run_comparison_job(job)
    got = BesideJob(partial(run_comparison_job, job), job.fused.shape[1], "test").result()
    assert got.metrics.keys() == expected.metrics.keys() and got.metrics
    for key in expected.metrics:
        assert got.metrics[key].std == expected.metrics[key].std
        np.testing.assert_array_equal(got.allan[key].adev, expected.allan[key].adev)
    for name in expected.gyro_allan:
        np.testing.assert_array_equal(got.gyro_allan[name].adev, expected.gyro_allan[name].adev)


def test_a_wide_array_s_comparison_runs_after_the_filters_with_the_same_numbers():
    wide = simulate_array(
        [PAPER_PRESET[i % 3] for i in range(CONCURRENT_MAX_GYROS + 1)], 3000, RATE_HZ, seed=4
    )
    job = _job(wide)
    waiting = BesideJob(partial(run_comparison_job, job), job.fused.shape[1], "test")
    assert not waiting.threaded  # no second engine's segments at once: run by result()
    seen = []
    got, expected = waiting.result(seen.append), run_comparison_job(job)
    assert seen[-1] == 1.0
    for key in expected.metrics:
        assert got.metrics[key].std == expected.metrics[key].std


def test_an_overnight_record_s_comparison_runs_after_the_filters():
    """Beside the filters the job's work adds to theirs: past the memory budget it waits for them."""
    assert runs_beside(3, 2_880_000)  # 8 h at 100 Hz
    assert not runs_beside(3, 43_200_000)  # 12 h at 1 kHz: the record and both stages' work pass 2.5 GB
    assert not runs_beside(CONCURRENT_MAX_GYROS + 1, 3000)
    room = MEMORY_BUDGET_BYTES - FIXED_BYTES
    largest = int(room / (8 * (3 + 1 + PIPELINE_WORK_COLUMNS + BESIDE_WORK_COLUMNS)))
    assert runs_beside(3, largest) and not runs_beside(3, largest + 1)
    job = BesideJob(lambda _progress: 1, 3, "test", samples=43_200_000)
    assert not job.threaded and job.result() == 1


def test_fuse_beside_equals_fuse_one_stage_after_the_other(array, monkeypatch):
    together = fuse(array, RATE_HZ)
    monkeypatch.setattr(beside, "CONCURRENT_MAX_GYROS", 0)  # every stage in the caller's thread
    alone = fuse(array, RATE_HZ)
    assert together.metrics.keys() == alone.metrics.keys()
    for key, metrics in alone.metrics.items():
        assert together.metrics[key] == metrics
    for key, allan in alone.allan.items():
        np.testing.assert_array_equal(together.allan[key].adev, allan.adev)
    assert together.dynamic.to_dict() == alone.dynamic.to_dict()
    np.testing.assert_array_equal(together.vg2, alone.vg2)


def test_a_stopped_comparison_thread_ends_and_says_cancelled(array):
    job = _job(array)
    running = BesideJob(partial(run_comparison_job, job), job.fused.shape[1], "test")
    running.stop()
    assert running.threaded and not running._thread.is_alive()
    try:
        running.result()  # stopped at its first progress point, or done before the stop was seen
    except Cancelled:
        pass


def test_a_cancelled_fusion_leaves_no_comparison_thread_running(array):
    def cancel(fraction):
        if fraction > 0.15:  # during VG1: the comparison thread is running
            raise Cancelled

    before = {t.ident for t in threading.enumerate()}
    with pytest.raises(Cancelled):
        fuse(array, RATE_HZ, progress=cancel)
    left = [t for t in threading.enumerate() if t.ident not in before and t.name.startswith("fusion-")]
    assert not left


def test_the_gyros_analysed_side_by_side_equal_one_after_the_other(array):
    result = analyze_array(array, RATE_HZ, ["g1", "g2", "g3"])
    for i, gyro in enumerate(result.gyros):
        alone = analyze_gyro(array[:, i], RATE_HZ, f"g{i + 1}")
        np.testing.assert_array_equal(gyro.allan.adev, alone.allan.adev)
        assert gyro.joint.terms.to_dict() == alone.joint.terms.to_dict()
        assert gyro.notes == alone.notes


def test_the_gyros_on_one_core_run_on_the_calling_thread_with_the_same_numbers(array, monkeypatch):
    """``cores=1`` (a live analysis on 2 cores leaves the other to the stream): no pool, the same result."""
    import vgyro_gui.core.analysis as analysis

    threads: set[int] = set()
    real = analysis.measure_gyro

    def spied(*args, **kwargs):
        threads.add(threading.get_ident())
        return real(*args, **kwargs)

    monkeypatch.setattr(analysis, "measure_gyro", spied)
    monkeypatch.setattr("os.sched_getaffinity", lambda _pid: {0, 1}, raising=False)  # two cores
    alone = analyze_array(array, RATE_HZ, ["g1", "g2", "g3"], cores=1)
    assert threads == {threading.get_ident()}
    threads.clear()
    side_by_side = analyze_array(array, RATE_HZ, ["g1", "g2", "g3"])
    assert threading.get_ident() not in threads  # in the pool's threads
    for one, other in zip(alone.gyros, side_by_side.gyros):
        np.testing.assert_array_equal(one.allan.adev, other.allan.adev)
        assert one.joint.terms.to_dict() == other.joint.terms.to_dict()


def test_the_gyros_side_by_side_compute_their_shared_avar_correlation_once(array, monkeypatch):
    """Every gyro's joint fit needs the correlation of the octave AVAR estimates, which depends on the
    record's length and rate only: it is computed beside the first gyro, once (it was once per thread)."""
    from vgyro_gui.core.allan.covariance import AvarCorrelation

    made = []
    original = AvarCorrelation.__init__

    def counted(self, m, rate_hz, progress=None):
        made.append(len(m))
        original(self, m, rate_hz, progress)

    monkeypatch.setattr(AvarCorrelation, "__init__", counted)
    monkeypatch.setattr("os.sched_getaffinity", lambda _pid: {0, 1}, raising=False)  # two cores at least
    analyze_array(array, 123.0, ["g1", "g2", "g3"])  # a rate no other test uses: nothing cached yet
    assert made == [made[0]] and made[0] > 5


def test_side_by_side_every_gyro_is_measured_before_any_waits_for_the_avar_correlation(array, monkeypatch):
    """The pool runs the AVAR correlation beside the gyros' measures (tones, Allan deviations), then the
    gyros' correlation matrix, then their fits: a fit, which waits for the AVAR correlation, starts only
    once every measure has started, so no thread idles while a measure is left (a gyro analysed whole
    held its thread in its joint fit until the correlation came); the calling thread computes nothing."""
    import vgyro_gui.core.analysis as analysis

    events: list[tuple[str, int]] = []
    lock = threading.Lock()

    def spy(name, real):
        def spied(*args, **kwargs):
            with lock:
                events.append((name, threading.get_ident()))
            return real(*args, **kwargs)

        monkeypatch.setattr(analysis, name, spied)

    for name in ("measure_gyro", "fit_gyro", "correlation_for", "correlation_matrix"):
        spy(name, getattr(analysis, name))
    monkeypatch.setattr("os.sched_getaffinity", lambda _pid: {0, 1}, raising=False)  # two cores
    result = analyze_array(array, 137.0, ["g1", "g2", "g3"])  # a rate no other test uses: nothing cached
    order = [name for name, _ in events]
    assert sorted(order) == sorted(
        ["correlation_for"] + ["measure_gyro"] * 3 + ["correlation_matrix"] + ["fit_gyro"] * 3
    )
    last_measure = max(i for i, name in enumerate(order) if name == "measure_gyro")
    assert order.index("fit_gyro") > last_measure
    assert order.index("correlation_for") < order.index("fit_gyro")
    assert threading.get_ident() not in {thread for _, thread in events}
    np.testing.assert_array_equal(result.correlation, analysis.correlation_matrix(array))
    for i, gyro in enumerate(result.gyros):
        assert gyro.name == f"g{i + 1}"


def test_one_gyro_at_a_time_the_shared_correlation_comes_first_and_cancel_reaches_it(array, monkeypatch):
    """Past 3.2e7 samples the gyros go one at a time and the correlation takes half a minute: it has
    its share of the progress, so Cancel stops it before any gyro is analysed."""
    import vgyro_gui.core.analysis as analysis

    analysed = []
    monkeypatch.setattr(analysis, "parallel_gyros", lambda samples: 1)
    monkeypatch.setattr(analysis, "measure_gyro", lambda *a, **k: analysed.append(a[2]))

    def cancel(fraction):
        if fraction > 0:
            raise Cancelled

    with pytest.raises(Cancelled):
        analyze_array(array, 131.0, ["g1", "g2", "g3"], AnalysisSettings(), cancel)  # nothing cached
    assert analysed == []


def test_the_analysis_progress_rises_to_the_end_and_cancels_every_gyro(array):
    seen = []
    analyze_array(array, RATE_HZ, ["g1", "g2", "g3"], AnalysisSettings(), seen.append)
    assert seen[-1] == 1.0 and max(seen[:-1]) <= 0.98 + 1e-12

    def cancel(fraction):
        if fraction > 0.2:
            raise Cancelled

    with pytest.raises(Cancelled):
        analyze_array(array, RATE_HZ, ["g1", "g2", "g3"], AnalysisSettings(), cancel)


def test_the_first_failing_gyro_in_order_is_raised_even_when_a_later_one_fails_first(array, monkeypatch):
    import vgyro_gui.core.analysis as analysis

    later_failed = threading.Event()

    def failing(x, rate_hz, name, *args):
        if name == "g2":
            later_failed.wait(5.0)  # g3 fails first (when the gyros run side by side)
            raise DataError("g2 failed")
        if name == "g3":
            later_failed.set()
            raise DataError("g3 failed")
        return None

    monkeypatch.setattr(analysis, "measure_gyro", failing)
    monkeypatch.setattr(analysis, "fit_gyro", lambda *a: None)
    with pytest.raises(DataError, match="g2 failed"):
        analyze_array(array, RATE_HZ, ["g1", "g2", "g3"])


def test_one_blas_thread_inside_and_the_count_restored_after():
    setters = _thread_setters()
    if not setters:
        pytest.skip("no OpenBLAS with openblas_set_num_threads_local in this process")
    before = [setter(1) for setter in setters]  # reading sets it: put it back at once
    for setter, count in zip(setters, before):
        setter(count)
    with single_blas_thread():
        inside = [setter(1) for setter in setters]
    after = [setter(1) for setter in setters]
    for setter, count in zip(setters, before):
        setter(count)
    assert inside == [1] * len(setters)
    assert after == before
