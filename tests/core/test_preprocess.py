"""Preprocessing: units, angle and delta-angle to rate, detrending, mean removal, sample ranges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vgyro_gui.core.preprocess import (
    angle_to_rate,
    angle_unit,
    delta_angle_to_rate,
    detrend,
    normalize_data_type,
    normalize_units,
    remove_mean,
    sample_range,
    to_deg_per_s,
)
from vgyro_gui.errors import DataError


@pytest.mark.parametrize(
    ("value", "units", "expected"),
    [
        (2.5, "deg/s", 2.5),
        (math.pi, "rad/s", 180.0),
        (7200.0, "deg/h", 2.0),
        (math.pi / 2, "rad", 90.0),
        (3.0, "deg", 3.0),
        (1.0, "DPS", 1.0),
        (3600.0, "deg/hr", 1.0),
    ],
)
def test_units_convert_to_degrees(value, units, expected):
    assert to_deg_per_s(np.array([value, -value]), units) == pytest.approx([expected, -expected])


def test_unknown_units_name_the_known_ones():
    with pytest.raises(DataError, match=r"unknown units 'furlong/s'.*deg/s, rad/s, deg/h"):
        to_deg_per_s([1.0], "furlong/s")


def test_angle_part_of_rate_units():
    assert [angle_unit(u) for u in ("deg/s", "deg/h", "rad/s", "rad", "deg")] == [
        "deg",
        "deg",
        "rad",
        "rad",
        "deg",
    ]
    assert normalize_units(" Rad/Sec ") == "rad/s"


def test_data_type_names():
    assert normalize_data_type("Delta_Angle") == "delta-angle"
    assert normalize_data_type("angle") == "angle"
    with pytest.raises(DataError, match="unknown data type 'phase'"):
        normalize_data_type("phase")


def test_angle_to_rate_differences_and_drops_one_sample():
    rate_hz = 100.0
    true_rate = np.array([[0.5, -2.0]]) + np.random.default_rng(1).normal(0, 0.1, (1000, 2))
    angle = np.vstack([np.zeros((1, 2)), np.cumsum(true_rate / rate_hz, axis=0)])
    rate = angle_to_rate(angle, rate_hz)
    assert rate.shape == (1000, 2)
    np.testing.assert_allclose(rate, true_rate, rtol=0, atol=1e-12)


def test_delta_angle_to_rate_keeps_every_sample():
    rate_hz = 200.0
    true_rate = np.random.default_rng(2).normal(0.1, 0.01, 500)
    rate = delta_angle_to_rate(true_rate / rate_hz, rate_hz)
    assert rate.shape == (500,)
    np.testing.assert_allclose(rate, true_rate, rtol=1e-15)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_conversions_reject_bad_sample_rates(bad):
    with pytest.raises(DataError, match="sample rate"):
        delta_angle_to_rate([1.0], bad)
    with pytest.raises(DataError, match="sample rate"):
        angle_to_rate([1.0, 2.0], bad)


@pytest.mark.parametrize("order", [0, 1, 2, 3, 4, 5])
def test_detrend_removes_a_polynomial_of_its_order_exactly(order):
    # Longer than one fitting block, with a large offset: a naive fit on the raw index would lose
    # most of its digits here.
    n = 150_001
    x = np.linspace(-1.0, 1.0, n)
    trend = 1e4 + sum(((3.0 - k) * x**k for k in range(1, order + 1)), np.zeros(n))
    noise = np.random.default_rng(order).normal(0.0, 1e-3, (n, 2))
    residual = detrend(trend[:, None] + noise, order)
    expected = noise - np.polynomial.legendre.legval(
        x, np.polynomial.legendre.legfit(x, noise, order)
    ).T.reshape(n, 2)
    np.testing.assert_allclose(residual, expected, rtol=0, atol=1e-9)
    assert residual.shape == (n, 2)


def test_detrend_of_lower_order_leaves_the_higher_terms():
    x = np.linspace(0.0, 1.0, 1001)
    cubic = 5.0 * (x - 0.5) ** 3
    assert np.ptp(detrend(cubic, 3)) < 1e-12
    assert np.ptp(detrend(cubic, 1)) > 0.1


def test_detrend_one_dimensional_matches_polyfit():
    rng = np.random.default_rng(5)
    y = rng.normal(size=300) + np.arange(300) * 0.01
    idx = np.arange(300.0)
    expected = y - np.polyval(np.polyfit(idx, y, 2), idx)
    np.testing.assert_allclose(detrend(y, 2), expected, atol=1e-10)


@pytest.mark.parametrize(("order", "message"), [(6, "from 0 to 5"), (-1, "from 0 to 5"), (2.0, "integer")])
def test_detrend_rejects_bad_orders(order, message):
    with pytest.raises(DataError, match=message):
        detrend(np.ones(10), order)


def test_detrend_needs_more_samples_than_its_order():
    with pytest.raises(DataError, match="order 3 needs at least 4 samples, got 3"):
        detrend(np.ones(3), 3)


def test_remove_mean_per_column():
    data = np.array([[1.0, 10.0], [3.0, 30.0]])
    np.testing.assert_array_equal(remove_mean(data), [[-1.0, -10.0], [1.0, 10.0]])
    np.testing.assert_array_equal(detrend(data, 0), remove_mean(data))


def test_sample_range_and_its_bounds():
    data = np.arange(10.0)
    np.testing.assert_array_equal(sample_range(data, 2, 5), [2.0, 3.0, 4.0])
    np.testing.assert_array_equal(sample_range(data, None, 2), [0.0, 1.0])
    np.testing.assert_array_equal(sample_range(data, 8), [8.0, 9.0])
    for start, stop in [(5, 5), (-1, 3), (3, 11)]:
        with pytest.raises(DataError, match=r"outside the record's 0\.\.10 samples"):
            sample_range(data, start, stop)
