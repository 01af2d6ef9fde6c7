"""fuse(keep_outputs=False) keeps nothing of the record's length but the data it was given, and
changes no number (what ``vgyro fuse`` relies on for overnight records)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array

SAMPLES = 12_000


def _arrays(obj, path="result", seen=None):
    """(path, size) of every array reachable from ``obj`` through dataclasses, dicts and sequences."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        yield path, obj.size
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from _arrays(getattr(obj, f.name), f"{path}.{f.name}", seen)
    elif isinstance(obj, dict):
        for key, value in obj.items():
            yield from _arrays(value, f"{path}[{key!r}]", seen)
    elif isinstance(obj, (list, tuple)):
        for i, value in enumerate(obj):
            yield from _arrays(value, f"{path}[{i}]", seen)
    elif hasattr(obj, "__dict__"):
        for key, value in vars(obj).items():
            yield from _arrays(value, f"{path}.{key}", seen)


@pytest.fixture(scope="module")
def runs():
    data = simulate_array(PAPER_PRESET, SAMPLES, 100.0, seed=5)
    data[3000:3100] = np.nan  # a gap: the outputs are NaN there
    options = FusionOptions(compare=True, dynamic=False)
    kept = fuse(data, 100.0, options=options)
    rows = []
    bare = fuse(
        data,
        100.0,
        options=dataclasses.replace(options, keep_outputs=False),
        on_rows=lambda s, c: rows.append((s, c)),
    )
    return kept, bare, rows


def test_no_record_length_series_is_kept_but_the_data(runs):
    _, bare, _ = runs
    long = [path for path, size in _arrays(bare) if size >= SAMPLES // 4]
    assert long == ["result.fused"]
    assert bare.mean.size == bare.vg1.size == bare.vg2.size == 0 and bare.outputs == {}


def test_the_metrics_and_deviations_are_the_same_to_the_bit(runs):
    kept, bare, _ = runs
    assert bare.metrics == kept.metrics
    assert bare.allan.keys() == kept.allan.keys()
    for key, allan in kept.allan.items():
        assert np.array_equal(bare.allan[key].adev, allan.adev), key
    assert (bare.vg1_std, bare.vg2_std, bare.mean_std, bare.single_std) == (
        kept.vg1_std,
        kept.vg2_std,
        kept.mean_std,
        kept.single_std,
    )


def test_the_rows_handed_out_are_the_kept_outputs(runs):
    kept, _, rows = runs
    vg1 = np.concatenate([c["vg1"] for _, c in rows])
    vg2 = np.concatenate([c["vg2"] for _, c in rows])
    assert np.array_equal(vg1, kept.vg1, equal_nan=True) and np.array_equal(vg2, kept.vg2, equal_nan=True)


def test_the_gui_s_run_keeps_the_vgs_and_the_further_outputs_metrics_only(runs):
    """keep_further=False (the Fusion tab): VG1, VG2 and the mean kept for the plots; the comparison's
    series let go, their metrics and Allan deviations (what the tab draws) the same to the bit."""
    kept, _, _ = runs
    data = simulate_array(PAPER_PRESET, SAMPLES, 100.0, seed=5)
    data[3000:3100] = np.nan
    gui = fuse(data, 100.0, options=FusionOptions(compare=True, dynamic=False, keep_further=False))
    assert gui.outputs == {} and set(kept.outputs) <= set(gui.metrics)
    assert np.array_equal(gui.vg2, kept.vg2, equal_nan=True) and gui.mean.size == SAMPLES
    assert gui.metrics == kept.metrics
    for key in kept.outputs:
        assert np.array_equal(gui.allan[key].adev, kept.allan[key].adev), key
