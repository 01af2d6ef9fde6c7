"""MDEV, HDEV and TOTDEV against Stable32's own result files (tests/data/stable32, from allantools'
test suite) on the reference data sets in ../shared/reference.

Each table is run at its own averaging factors. Deviations must agree to Stable32's five printed
digits (2e-4 relative, as for ADEV), the term counts exactly, the noise type on most rows, and where
the noise type agrees and Stable32 printed bounds, the 68.3 % bounds to 0.1 %.
"""

from __future__ import annotations

import functools
import gzip
from pathlib import Path

import numpy as np
import pytest

from vgyro_gui.core.allan.deviations import deviation

TABLES = Path(__file__).resolve().parent.parent / "data" / "stable32"
# name: (data file under ../shared/reference/stable32, data type, Stable32's tau0 in s)
SETS = {
    "gps": ("gps/gps_1pps_phase_data.txt.gz", "angle", 1.0),
    "phasedat": ("phasedat/PHASE.DAT", "angle", 1.0),
    "ocxo": ("ocxo/ocxo_frequency.txt", "rate", 1.0),
    "pink": ("pink_frequency/pink_frequency.txt", "rate", 42.0),
}
KINDS = ("mdev", "hdev", "totdev")
AF, TAU, TERMS, ALPHA, MIN_SIGMA, SIGMA, MAX_SIGMA = range(7)
VALUE_RTOL = 2e-4
BOUND_RTOL = 1e-3  # measured worst: 4.4e-4 (PHASE.DAT TOTDEV), Stable32 prints five digits
ALPHA_AGREEMENT_MIN = 0.75  # per table; the measured agreement is printed
# tables where Stable32 ran without noise identification (alpha 0 on every row, no bounds)
NO_NOISE_ID = {("ocxo", "totdev"), ("pink", "totdev")}


def _load(path: Path) -> np.ndarray:
    with gzip.open(path, "rt") if path.suffix == ".gz" else path.open() as stream:
        return np.loadtxt(stream, comments="#")


@functools.cache
def _data(reference: Path, name: str) -> np.ndarray:
    values = _load(reference / "stable32" / SETS[name][0])
    if name == "ocxo":  # counted 10 MHz in Hz -> fractional frequency
        values = (values - values.mean()) / 1e7
    return values


@functools.cache
def _compare(reference: Path, name: str, kind: str):
    table = _load(TABLES / f"{name}_{kind}_octave.txt")
    _, data_type, tau0 = SETS[name]
    rate = 1.0 / tau0
    ours = deviation(_data(reference, name), rate, kind, taus=table[:, TAU], data_type=data_type)
    return table, ours


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", SETS)
def test_deviation_and_term_count(reference_dir, name, kind):
    table, ours = _compare(reference_dir, name, kind)
    np.testing.assert_array_equal(ours.m, table[:, AF].astype(int))
    np.testing.assert_array_equal(ours.n, table[:, TERMS].astype(int))
    relative = np.abs(ours.adev / table[:, SIGMA] - 1.0)
    worst_af = table[relative.argmax(), AF]
    print(f"{name} {kind}: worst relative difference {relative.max():.2e} at AF {worst_af:.0f}")
    assert relative.max() <= VALUE_RTOL


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", SETS)
def test_noise_type_and_bounds(reference_dir, name, kind):
    table, ours = _compare(reference_dir, name, kind)
    assert np.all((ours.lo < ours.adev) & (ours.adev < ours.hi))
    if (name, kind) in NO_NOISE_ID:
        assert not np.any(table[:, ALPHA]) and not np.any(table[:, MAX_SIGMA])
        return
    same = ours.alpha == table[:, ALPHA].astype(int)
    print(f"{name} {kind}: alpha agrees on {same.sum()}/{same.size} rows")
    assert same.mean() >= ALPHA_AGREEMENT_MIN
    with_bounds = same & (table[:, MAX_SIGMA] > 0)
    if name in ("pink", "ocxo"):  # Stable32 printed no bounds for these tables
        assert not with_bounds.any()
        return
    assert with_bounds.sum() >= 0.75 * same.size
    for ours_bound, column in ((ours.lo, MIN_SIGMA), (ours.hi, MAX_SIGMA)):
        relative = np.abs(ours_bound[with_bounds] / table[with_bounds, column] - 1.0)
        label = "min" if column == MIN_SIGMA else "max"
        print(f"  {label} sigma: worst relative difference {relative.max():.2e}")
        assert relative.max() <= BOUND_RTOL
