"""The Kalibr imu.yaml, loaded as Kalibr's ImuParameters loads it (PyYAML safe_load, then its checks)."""

from __future__ import annotations

import math

import pytest
import yaml

from vgyro_gui.core.noise.terms import TERMS, Coefficient, NoiseTerms
from vgyro_gui.errors import DataError
from vgyro_gui.io.kalibr import (
    KALIBR_KEYS,
    KALIBR_NOISE_DENSITY_FACTOR,
    KALIBR_RANDOM_WALK_FACTOR,
    kalibr_yaml,
    write_kalibr_yaml,
)
from vgyro_gui.io.results import CoefficientExport

N, K = "angle_random_walk", "rate_random_walk"


def load_as_kalibr(text: str) -> dict:
    """What Kalibr's ImuParameters accepts: every key, rostopic a str, the rest floats > 0."""
    data = yaml.safe_load(text)
    for key in KALIBR_KEYS:
        assert key in data, f"Kalibr raises 'Field {key} missing'"
    assert isinstance(data["rostopic"], str)
    for key in KALIBR_KEYS:
        if key != "rostopic":
            assert isinstance(data[key], float) and data[key] > 0.0, key
    return data


def terms(n=None, k=None, n_bound=None, k_bound=None) -> NoiseTerms:
    empty = {t: Coefficient(None, None, None, "u") for t in TERMS}
    return NoiseTerms(
        **{
            **empty,
            N: Coefficient(n, None if n is None else 0.01 * n, n_bound, "deg/h^0.5"),
            K: Coefficient(k, None if k is None else 0.1 * k, k_bound, "deg/h^1.5"),
        }
    )


def export(gyros, accels=(), mode="joint", joint=(), rate=200.0, rostopic=None) -> CoefficientExport:
    return CoefficientExport(
        gyros=tuple(gyros), mode=mode, rate_hz=rate, samples=1000, source="rec.csv",
        joint_gyros=tuple(joint), accels=tuple(accels), rostopic=rostopic,
    )  # fmt: skip


def test_the_factors_are_the_unit_conversions():
    assert KALIBR_NOISE_DENSITY_FACTOR == pytest.approx(math.radians(1.0) / math.sqrt(3600.0), rel=1e-15)
    assert KALIBR_RANDOM_WALK_FACTOR == pytest.approx(math.radians(1.0) / 3600.0**1.5, rel=1e-15)


def test_every_key_in_si_with_ten_digits():
    gyros = [("gx", terms(0.31234567891, 12.3456789)), ("gy", terms(0.35, 9.0))]
    accels = [("acc_x", terms(0.12, 64.8)), ("acc_y", terms(0.125, 60.0))]
    text, notes = kalibr_yaml(export(gyros, accels, rostopic="/imu/data"))
    data = load_as_kalibr(text)
    assert not notes and data["rostopic"] == "/imu/data" and data["update_rate"] == 200.0
    # the largest over the axes: gy's N, gx's K; acc_y's N, acc_x's K
    assert data["gyroscope_noise_density"] == pytest.approx(0.35 * math.pi / 180 / 60, rel=1e-9)
    assert data["gyroscope_random_walk"] == pytest.approx(12.3456789 * math.pi / 180 / 3600**1.5, rel=1e-9)
    assert data["accelerometer_noise_density"] == pytest.approx(0.125 / 60, rel=1e-9)
    assert data["accelerometer_random_walk"] == pytest.approx(64.8 / 3600**1.5, rel=1e-9)
    line = next(x for x in text.splitlines() if x.startswith("gyroscope_random_walk:"))
    assert len(line.split(":")[1].split("#")[0].strip().split("e")[0].replace(".", "")) == 10
    picked, _ = kalibr_yaml(export(gyros, accels), gyro="gx")
    assert load_as_kalibr(picked)["gyroscope_noise_density"] == pytest.approx(
        0.31234567891 * KALIBR_NOISE_DENSITY_FACTOR, rel=1e-9
    )
    assert load_as_kalibr(picked)["rostopic"] == "/imu0"
    bag = [("gyro_x:/imu/a", terms(0.2, 3.0)), ("gyro_x:/imu/b", terms(0.4, 2.0))]  # two topics of a bag
    assert load_as_kalibr(kalibr_yaml(export(bag, accels))[0])["rostopic"] == "/imu/b"  # N's gyro


def test_a_term_not_identified_is_its_bound_said_in_a_comment_and_a_note():
    text, notes = kalibr_yaml(export([("g", terms(0.3, None, k_bound=40.0))], [("acc_x", terms(0.1, 50.0))]))
    data = load_as_kalibr(text)
    assert data["gyroscope_random_walk"] == pytest.approx(40.0 * KALIBR_RANDOM_WALK_FACTOR, rel=1e-9)
    assert "#   gyroscope_random_walk: NOT IDENTIFIED: from the 2-sigma upper bound of K = 40" in text
    assert notes == (
        "gyroscope_random_walk is the 2-sigma upper bound of a term the fit did not identify (g)",
    )
    # an identified value on another gyro wins over a bound, however large
    both = export(
        [("a", terms(0.3, None, k_bound=400.0)), ("b", terms(0.3, 5.0))], [("acc", terms(0.1, 1.0))]
    )
    assert load_as_kalibr(kalibr_yaml(both)[0])["gyroscope_random_walk"] == pytest.approx(
        5.0 * KALIBR_RANDOM_WALK_FACTOR
    )


def test_slope_fit_mode_falls_back_on_the_joint_fit():
    shown = [("g", terms(0.3, None))]  # K not ticked in the slope fits: no value, no bound
    text, _ = kalibr_yaml(
        export(shown, [("acc", terms(0.1, 1.0))], mode="range", joint=[("g", terms(0.31, 7.0))])
    )
    data = load_as_kalibr(text)
    assert data["gyroscope_noise_density"] == pytest.approx(0.3 * KALIBR_NOISE_DENSITY_FACTOR)
    assert data["gyroscope_random_walk"] == pytest.approx(7.0 * KALIBR_RANDOM_WALK_FACTOR)
    assert "K = 7 deg/h^1.5 of g (joint fit)" in text and "N = 0.3 deg/h^0.5 of g (slope fit)" in text


def test_accelerometer_values_given_or_refused(tmp_path):
    gyros = [("g", terms(0.3, 5.0))]
    text, _ = kalibr_yaml(export(gyros), accel_noise_density=2e-3, accel_random_walk=3e-4)
    data = load_as_kalibr(text)
    assert data["accelerometer_noise_density"] == 2e-3 and data["accelerometer_random_walk"] == 3e-4
    assert "accelerometer_noise_density: given by the user" in text
    with pytest.raises(DataError, match=r"imu\.yaml: Kalibr needs accelerometer_noise_density and "):
        write_kalibr_yaml(tmp_path / "imu.yaml", export(gyros))
    assert not (tmp_path / "imu.yaml").exists()
    with pytest.raises(DataError, match="give both --accel-noise-density and --accel-random-walk"):
        kalibr_yaml(export(gyros), accel_noise_density=2e-3)
    with pytest.raises(DataError, match="positive numbers"):
        kalibr_yaml(export(gyros), accel_noise_density=-1.0, accel_random_walk=1.0)
    with pytest.raises(DataError, match="no gyro named 'gz'"):
        kalibr_yaml(export(gyros, [("acc", terms(0.1, 1.0))]), gyro="gz")
    with pytest.raises(DataError, match="K has no value and no bound for any gyro"):
        kalibr_yaml(export([("g", terms(0.3, None))], [("acc", terms(0.1, 1.0))]))
