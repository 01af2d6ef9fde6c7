"""`--display-units`: the printed tables of `vgyro analyze` and `vgyro fuse` in deg/s, deg/h or rad/s."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array

RATE = 100.0
DEG = math.pi / 180


def _write(tmp_path_factory, values):
    path = tmp_path_factory.mktemp("units") / "static.csv"
    t = np.arange(len(values)) / RATE
    names = ",".join(f"gyro{i + 1}" for i in range(values.shape[1]))
    np.savetxt(
        path, np.column_stack([t, values]), delimiter=",", header=f"t,{names}", comments="", fmt="%.17g"
    )
    return str(path)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    return _write(tmp_path_factory, simulate_array(PAPER_PRESET, 3000, RATE, seed=5))


@pytest.fixture(scope="module")
def white(tmp_path_factory):
    """Gyros whose noise is white at 1 s (the paper's are quantization there: no ARW level to read)."""
    return _write(tmp_path_factory, simulate_array([GyroNoise(N=0.5, K=0.05)] * 3, 12_000, RATE, seed=5))


def _out(capsys, *argv) -> str:
    assert main(list(argv)) == 0
    return capsys.readouterr().out


def _coefficient(text: str, symbol: str) -> tuple[float, str]:
    """The first gyro's joint-fit value and unit of ``symbol`` in `vgyro analyze`'s table."""
    return _coefficient_sigma(text, symbol)[::2]


def _coefficient_sigma(text: str, symbol: str) -> tuple[float, float, str]:
    """The first gyro's joint-fit value, 1-sigma and unit of ``symbol`` in `vgyro analyze`'s table."""
    match = re.search(rf"^  \w+ +{symbol} +([-+.\deE]+) +(\S+) +(\S+)$", text, re.M)
    return float(match.group(1)), float(match.group(2)), match.group(3)


def _allan_row(text: str) -> list[float]:
    """The first gyro's first Allan deviation row: tau, adev, lo, hi."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if "tau [s]" in line)
    return [float(v) for v in lines[start + 1].split()[:4]]


def test_analyze_rad_s_converts_the_table_and_not_the_json(capsys, recording):
    default = _out(capsys, "analyze", recording)
    assert default == _out(capsys, "analyze", recording, "--display-units", "deg/s")
    si = _out(capsys, "analyze", recording, "--display-units", "rad/s")
    hours = _out(capsys, "analyze", recording, "--plot-units", "deg/h")
    n_deg, unit = _coefficient(default, "N")
    n_rad, sigma_rad, unit_rad = _coefficient_sigma(si, "N")
    assert (unit, unit_rad) == ("deg/h^0.5", "rad/s^0.5")
    # each value is rounded where its 1-sigma has two significant digits
    assert n_rad == pytest.approx(n_deg * DEG / 60, abs=0.1 * sigma_rad)
    assert _coefficient(hours, "N") == (n_deg, unit)  # deg/h keeps the IEEE units
    assert "adev [rad/s]" in si and "adev [deg/h]" in hours
    row, row_rad, row_h = _allan_row(default), _allan_row(si), _allan_row(hours)
    assert row_rad[0] == row[0]
    assert row_rad[1:] == pytest.approx([v * DEG for v in row[1:]], rel=1e-4)
    assert row_h[1:] == pytest.approx([v * 3600 for v in row[1:]], rel=1e-4)
    plain = json.loads(_out(capsys, "analyze", recording, "--json"))
    assert json.loads(_out(capsys, "analyze", recording, "--json", "--display-units", "rad/s")) == plain


def test_fuse_rad_s_converts_the_rates_and_the_levels(capsys, white):
    default = _out(capsys, "fuse", white)
    si = _out(capsys, "fuse", white, "--display-units", "rad/s")

    def std(text, name):
        """The 1-sigma of ``name`` and half its last printed digit (the digits follow its error)."""
        printed = re.search(rf"^{name} +([-+.\deE]+)", text, re.M).group(1)
        mantissa, exponent = printed.split("e")
        decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
        return float(printed), 0.5 * 10.0 ** (int(exponent) - decimals)

    assert "1-sigma deg/s" in default and "1-sigma rad/s" in si and "ARW rad/s^0.5" in si
    for name in ("gyro1", "mean", "vg1", "vg2"):
        (value, half), (value_si, half_si) = std(default, name), std(si, name)
        assert value_si == pytest.approx(value * DEG, abs=half_si + half * DEG)

    def arw(text):  # the comparison table's ARW column, row "mean"
        table = text[text.index("ARW ") :]
        return float(re.search(r"^mean +\S+ +(\S+)", table, re.M).group(1))

    assert arw(si) == pytest.approx(arw(default) * DEG / 60, rel=1e-3)

    def sigma2(text):  # the ARMA model's innovation variance, in the display unit squared
        return float(re.search(r"sigma2=(\S+) \(([^)]+)\)\^2", text).group(1))

    assert "(rad/s)^2" in si and "(deg/s)^2" in default
    assert sigma2(si) == pytest.approx(sigma2(default) * DEG**2, rel=1e-3)


def test_unknown_display_unit_is_refused(capsys, recording):
    with pytest.raises(SystemExit) as exc:
        main(["analyze", recording, "--display-units", "mrad/s"])
    assert exc.value.code == 2
    assert "--display-units" in capsys.readouterr().err
