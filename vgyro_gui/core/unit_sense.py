"""Whether rates read as deg/s (a file that declares no units) look like deg/s at all: a note naming
``--units`` when their white-noise level is far outside every MEMS gyro's, and the unit that would
put it inside.

The level is IEEE Std 952's reading of N at tau = 1 s, ``N = adev(1 s) * 60`` deg/h^0.5 (the Allan
deviation of 1 s means; of single samples below 2 Hz, then ``adev(tau) sqrt(tau) * 60``), over at
most :data:`ROWS` rows: the bias and slow drift do not enter it, quantization and bias instability
add a little (a factor 57.3 or 3600 is far beyond that), motion raises it.

Thresholds, from datasheets: MEMS gyros' ARW spans :data:`MEMS_ARW_DEG_RH`, from about
0.01 deg/h^0.5 (tactical-grade parts, e.g. Silicon Sensing CRH03, ADIS1649x: 0.01 to 0.1) to a few
deg/h^0.5 (consumer parts: MPU-6050 0.3, BMI160 0.4, L3G4200D 1.8); below 0.01 lie fibre-optic and
ring-laser gyros, above 10 nothing that is sold as a gyro. A level below the range that x 57.3 puts
inside it suggests rad/s (the issue's case: N = 0.0068 read, 0.39 meant); one above it that / 3600
puts inside suggests deg/h. The widest MEMS range on datasheets is +-20,000 deg/s (ADXRS649): a
peak rate beyond :data:`MEMS_RANGE_DEG_S` that / 3600 brings within it suggests deg/h too. The note
is a question, not a conversion: a navigation-grade gyro is quieter than any MEMS one.
:func:`suggested_units` reads the units a note suggests back from a recording's warnings (the
GUI's "Read as rad/s" button, :mod:`vgyro_gui.gui.allan.unit_offer`).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence

import numpy as np

#: the ARW [deg/h^0.5] of MEMS gyros' datasheets, quietest to noisiest
MEMS_ARW_DEG_RH = (0.01, 10.0)
#: the widest MEMS measurement range on datasheets [deg/s]
MEMS_RANGE_DEG_S = 20_000.0
#: rows of each gyro the level is measured on
ROWS = 1 << 20
#: deg/s per unit, for the units a file may be in without saying so
_PER = {"rad/s": 180.0 / math.pi, "deg/h": 1.0 / 3600.0}
#: the note's words, written by :func:`units_note` and found by :func:`suggested_units`
_NOTE = ": no units declared, so read as deg/s"
_ADVICE = "say --units "
_SUGGESTED = re.compile(re.escape(_ADVICE) + r"(\S+)")


def white_level(rates_deg_s: np.ndarray, rate_hz: float) -> np.ndarray:
    """Each gyro's white-noise level N [deg/h^0.5] read at tau = 1 s from its first :data:`ROWS`
    rates (NaN-tolerant; NaN for a gyro with fewer than two means)."""
    x = np.asarray(rates_deg_s, dtype=float).reshape(len(rates_deg_s), -1)[:ROWS]
    m = max(1, round(rate_hz))
    blocks = len(x) // m
    if blocks < 2:
        return np.full(x.shape[1], np.nan)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a gyro without values: NaN
        means = np.nanmean(x[: blocks * m].reshape(blocks, m, -1), axis=1)
        avar = 0.5 * np.nanmean(np.diff(means, axis=0) ** 2, axis=0)
    return np.sqrt(avar * m / rate_hz) * 60.0


def _inside(level: float) -> bool:
    return MEMS_ARW_DEG_RH[0] <= level <= MEMS_ARW_DEG_RH[1]


def units_note(rates_deg_s: np.ndarray, rate_hz: float, names: Sequence[str], source: str) -> str:
    """A note for rates read as deg/s without a declared unit whose levels suggest another unit
    (module docstring), naming the gyros and ``--units``; "" when they look like deg/s."""
    levels = white_level(rates_deg_s, rate_hz)
    x = np.asarray(rates_deg_s, dtype=float).reshape(len(rates_deg_s), -1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a gyro without values: NaN
        # the largest |rate| from the extremes: no |x| copy of an overnight record (NaN left out)
        peaks = np.fmax(np.abs(np.fmax.reduce(x, axis=0)), np.abs(np.fmin.reduce(x, axis=0)))
    hints: dict[str, list[str]] = {"rad/s": [], "deg/h": []}
    for name, level, peak in zip(names, levels, peaks):
        if not math.isfinite(level) or level <= 0:
            continue
        if level < MEMS_ARW_DEG_RH[0] and _inside(level * _PER["rad/s"]):
            hints["rad/s"].append(f"{name} {level:.2g} (as rad/s {level * _PER['rad/s']:.2g})")
        elif (level > MEMS_ARW_DEG_RH[1] and _inside(level * _PER["deg/h"])) or (
            peak > MEMS_RANGE_DEG_S and peak * _PER["deg/h"] <= MEMS_RANGE_DEG_S
        ):
            hints["deg/h"].append(f"{name} {level:.3g} (as deg/h {level * _PER['deg/h']:.2g})")
    low, high = MEMS_ARW_DEG_RH
    notes = [
        f"{source}{_NOTE}, but the white-noise level N (deg/h^0.5) is "
        f"outside every MEMS gyro's ({low:g} to {high:g}): {', '.join(found)}: if the file is in {unit}, "
        f"{_ADVICE}{unit}"
        for unit, found in hints.items()
        if found
    ]
    return " ".join(notes)


def suggested_units(warnings: Sequence[str]) -> tuple[str, ...]:
    """The units the :func:`units_note` among a recording's ``warnings`` suggests (``rad/s``,
    ``deg/h``), in its order; () when there is none (the GUI offers to read the file in them)."""
    found: list[str] = []
    for warning in warnings:
        if _NOTE in warning:
            found += [u for u in _SUGGESTED.findall(warning) if u in _PER and u not in found]
    return tuple(found)
