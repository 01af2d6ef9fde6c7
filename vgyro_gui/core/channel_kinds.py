"""The kinds of channel an IMU recording holds, their IEEE names and units, and how one is analysed.

A gyro (IEEE Std 952) and an accelerometer (IEEE Std 1293) have the same five noise terms under
other names. The analysis runs on an accelerometer axis in m/s^2 exactly as on a gyro in deg/s
(the Allan deviation, its bounds, the noise ID, the joint fit, gaps, spikes, stuck samples), so its
coefficients come out in the gyro's units with ``deg`` read as ``m/s``; :meth:`ChannelKind.coefficient`
renames them and gives each its accelerometer unit:

========================== ==================== ============ ==================================
gyro term (deg/s data)     accelerometer term   unit         from the analysis's value
========================== ==================== ============ ==================================
quantization (deg)         quantization         m/s          as is
angle_random_walk          velocity_random_walk m/s/h^0.5    as is
bias_instability (deg/h)   bias_instability     mg           m/s/h / 3600 / g0 * 1000
rate_random_walk           acceleration_random_walk m/s/h^1.5 as is
rate_ramp                  acceleration_ramp    m/s/h^2      as is
========================== ==================== ============ ==================================

with ``g0`` = :data:`STANDARD_GRAVITY`. The velocity random walk in m/s/h^0.5 over 60 is the noise
density in m/s^2/sqrt(Hz) (Kalibr's ``accelerometer_noise_density``).

Gravity: an accelerometer at rest measures about 9.81 m/s^2 on its vertical axis. The Allan deviation
removes each channel's mean before it sums (as for gyros, where it is the Earth rate and the bias):
the analysis is of the fluctuations about the mean, which neither gravity nor a constant bias enters;
:func:`gravity_note` says so to the user with each axis's mean.

A channel analysis runs on a :func:`channel_recording`: the recording with the chosen auxiliary
channels in place of its gyros and ``units`` set to the kind's unit, so that every gyro policy
(:mod:`vgyro_gui.core.gridded`: gaps, spikes, stuck samples; and what reads the auxiliary channels,
temperatures or motion) applies to them unchanged; :func:`data_unit` reads it back for the
notes. Temperature channels (degC) are not noise-analysed: :func:`channels_on_grid` gives them on the
analysis's grid (NaN where missing) for a drift plot or a thermal regression.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms
from vgyro_gui.errors import DataError

#: standard gravity [m/s^2] (CGPM 1901), the g of a bias instability in mg
STANDARD_GRAVITY = 9.80665
_HOUR = 3600.0


@dataclass(frozen=True)
class ChannelKind:
    """One kind of channel and its noise terms.

    Attributes
    ----------
    name : "gyro", "accelerometer" or "temperature".
    unit : the unit of its samples inside the program (deg/s, m/s^2, degC).
    terms : its names of the five terms, in the order of :data:`~vgyro_gui.core.noise.terms.TERMS`
        (empty for a kind that is not noise-analysed).
    units : each term's unit.
    factors : each term's unit per the analysis's customary unit (1 but for the accelerometer's B).
    """

    name: str
    unit: str
    terms: tuple[str, ...] = ()
    units: tuple[str, ...] = ()
    factors: tuple[float, ...] = ()

    def term_name(self, gyro_term: str) -> str:
        """This kind's name of the gyro term ``gyro_term`` (one of ``TERMS``)."""
        return self.terms[TERMS.index(gyro_term)]

    def coefficient(self, gyro_term: str, c: Coefficient) -> Coefficient:
        """``c``, fitted as the gyro term ``gyro_term`` on this kind's data, in this kind's unit."""
        i = TERMS.index(gyro_term)
        f = self.factors[i]

        def scaled(x: float | None) -> float | None:
            return None if x is None else x * f

        return Coefficient(scaled(c.value), scaled(c.sigma), scaled(c.upper_bound), self.units[i])

    def coefficients(self, terms: NoiseTerms) -> dict[str, Coefficient]:
        """The five coefficients of a fit on this kind's data, keyed by this kind's term names."""
        return {self.term_name(t): self.coefficient(t, terms[t]) for t in TERMS}


GYRO = ChannelKind("gyro", "deg/s", TERMS, tuple(TERM_INFO[t].unit for t in TERMS), (1.0,) * len(TERMS))
ACCELEROMETER = ChannelKind(
    "accelerometer",
    "m/s^2",
    (
        "quantization",
        "velocity_random_walk",
        "bias_instability",
        "acceleration_random_walk",
        "acceleration_ramp",
    ),
    ("m/s", "m/s/h^0.5", "mg", "m/s/h^1.5", "m/s/h^2"),
    (1.0, 1.0, 1000.0 / (_HOUR * STANDARD_GRAVITY), 1.0, 1.0),
)
TEMPERATURE = ChannelKind("temperature", "degC")
#: display units of an acceleration (an accelerometer's Allan deviation) and their factor from m/s^2,
#: as ``core.display_units.RATE_SCALE`` is for rates
ACCELERATION_SCALE = {"m/s^2": 1.0, "mg": 1e3 / STANDARD_GRAVITY, "ug": 1e6 / STANDARD_GRAVITY}
#: the kinds by the unit of their samples
KIND_OF_UNIT: dict[str, ChannelKind] = {k.unit: k for k in (GYRO, ACCELEROMETER, TEMPERATURE)}


def data_unit(recording) -> str:
    """The unit of ``recording.gyros``: a :func:`channel_recording`'s kind unit, else deg/s."""
    unit = getattr(recording, "units", "deg/s")
    return unit if unit in KIND_OF_UNIT and unit != GYRO.unit else GYRO.unit


def channel_recording(recording, names: Sequence[str], kind: ChannelKind = ACCELEROMETER):
    """The ``Recording`` with its auxiliary channels ``names`` (samples in ``kind.unit``) in place of
    its gyros: same time, gaps, clock, warnings and auxiliary channels (so that a policy reading the
    temperatures or the accelerometers, for a thermal term or to find motion, reads the same ones
    for the gyros and for the accelerometers), ``units = kind.unit``.

    Raises
    ------
    DataError
        Naming the file: no channel given, or a name that is not one of its auxiliary channels.
    """
    where = f"{recording.path}: " if recording.path is not None else ""
    if not names:
        raise DataError(f"{where}no {kind.name} channel to analyse")
    missing = [n for n in names if n not in recording.aux]
    if missing:
        raise DataError(
            f"{where}no channel named {', '.join(missing)} (its other channels are "
            f"{', '.join(recording.aux) or 'none'})"
        )
    data = np.column_stack([np.asarray(recording.aux[n], dtype=float) for n in names])
    return dataclasses.replace(recording, gyros=data, names=tuple(names), units=kind.unit)


def gravity_note(recording, names: Sequence[str]) -> str:
    """What the accelerometer analysis did with each axis's mean (gravity and bias), for the user."""
    means = ", ".join(f"{n} {float(np.nanmean(recording.aux[n])):.4g}" for n in names)
    return (
        f"accelerometers: each axis's mean ({means} m/s^2: gravity on the axis and its bias) is "
        "removed before the Allan deviation, as for gyros: it is of the fluctuations about the mean"
    )


def channels_on_grid(recording, names: Sequence[str], segment: str = "all") -> tuple[np.ndarray, np.ndarray]:
    """``(t (M,) s, values (M, k))``: the auxiliary channels ``names`` (e.g. temperatures in degC) on
    the grid the analysis uses (``segment`` "all": the whole span, NaN where a sample is missing;
    "longest": the longest gap-free segment), to plot beside the Allan curves or regress on."""
    if segment == "longest":
        recording = recording.longest_segment()
    t, values, _ = channel_recording(recording, names, TEMPERATURE).on_grid()
    return np.asarray(t), np.asarray(values)
