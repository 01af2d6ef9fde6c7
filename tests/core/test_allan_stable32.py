"""The Allan deviation against Stable32's results on its own reference data (../shared/reference).

Each set is run with the averaging factors of Stable32's result file (given as taus in s), and the
octave and decade grids are checked to reproduce Stable32's AF columns by themselves.
"""

from __future__ import annotations

import functools
import gzip
from pathlib import Path

import numpy as np
import pytest

from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation

# name: (data file, Stable32 result file, data type)
SETS = {
    "ocxo": ("ocxo/ocxo_frequency.txt", "ocxo/stable32_oadev_alltau.txt", "rate"),
    "pink_frequency": ("pink_frequency/pink_frequency.txt", "pink_frequency/s32_oadev_octave.txt", "rate"),
    "phasedat": ("phasedat/PHASE.DAT", "phasedat/phase_dat_oadev_octave.txt", "angle"),
    "gps": ("gps/gps_1pps_phase_data.txt.gz", "gps/stable32_OADEV_octave.txt", "angle"),
}
AF, TAU, TERMS, ALPHA, MIN_SIGMA, SIGMA, MAX_SIGMA = range(7)
ALPHA_AGREEMENT_MIN = 0.9  # per set; measured: ocxo 255/273, the other three every row


def _load(path: Path) -> np.ndarray:
    with gzip.open(path, "rt") if path.suffix == ".gz" else path.open() as stream:
        return np.loadtxt(stream, comments="#")


@functools.cache
def _data(stable32: Path, name: str) -> tuple[np.ndarray, str]:
    data_file, _, data_type = SETS[name]
    values = _load(stable32 / data_file)
    if name == "ocxo":  # counted 10 MHz in Hz -> fractional frequency
        values = (values - values.mean()) / 1e7
    return values, data_type


@pytest.fixture(scope="module")
def computed() -> dict[str, tuple[np.ndarray, AllanResult]]:
    """Cache of (Stable32's table, our result) per set, so that each set is computed once."""
    return {}


def _compare(reference_dir: Path, cache: dict, name: str) -> tuple[np.ndarray, AllanResult]:
    if name not in cache:
        stable32 = reference_dir / "stable32"
        table = _load(stable32 / SETS[name][1])
        values, data_type = _data(stable32, name)
        cache[name] = table, allan_deviation(values, 1.0, taus=table[:, TAU], data_type=data_type)
    return cache[name]


@pytest.mark.parametrize("name", SETS)
def test_adev_and_term_count(reference_dir, computed, name):
    table, ours = _compare(reference_dir, computed, name)
    np.testing.assert_array_equal(ours.m, table[:, AF].astype(int))
    np.testing.assert_array_equal(ours.n, table[:, TERMS].astype(int))
    np.testing.assert_allclose(ours.tau, table[:, TAU], rtol=1e-12)
    relative = np.abs(ours.adev / table[:, SIGMA] - 1.0)
    assert relative.max() <= 2e-4, f"{name}: worst row AF {table[relative.argmax(), AF]:.0f}"


@pytest.mark.parametrize("name", SETS)
def test_noise_type_and_bounds(reference_dir, computed, name):
    table, ours = _compare(reference_dir, computed, name)
    same = ours.alpha == table[:, ALPHA].astype(int)
    fraction = same.mean()
    print(f"{name}: alpha agrees with Stable32 on {same.sum()}/{same.size} rows ({fraction:.1%})")
    assert fraction >= ALPHA_AGREEMENT_MIN
    with_bounds = same & (table[:, MAX_SIGMA] > 0)
    if name != "ocxo":  # Stable32 computed no bounds for the ocxo file
        assert with_bounds.sum() == same.sum()
        np.testing.assert_allclose(ours.lo[with_bounds], table[with_bounds, MIN_SIGMA], rtol=0.01)
        np.testing.assert_allclose(ours.hi[with_bounds], table[with_bounds, MAX_SIGMA], rtol=0.01)
    assert np.all((ours.lo < ours.adev) & (ours.adev < ours.hi))


@pytest.mark.parametrize("name", ["pink_frequency", "phasedat", "gps"])
def test_octave_grid_is_stable32s(reference_dir, name):
    stable32 = reference_dir / "stable32"
    values, data_type = _data(stable32, name)
    ours = allan_deviation(values, 1.0, taus="octave", data_type=data_type, confidence=False)
    np.testing.assert_array_equal(ours.m, _load(stable32 / SETS[name][1])[:, AF].astype(int))


def test_decade_grid_is_stable32s(reference_dir):
    stable32 = reference_dir / "stable32"
    values, data_type = _data(stable32, "gps")
    ours = allan_deviation(values, 1.0, taus="decade", data_type=data_type, confidence=False)
    np.testing.assert_array_equal(ours.m, _load(stable32 / "gps/stable32_ADEV_decade.txt")[:, AF].astype(int))
