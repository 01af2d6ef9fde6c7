"""The Kalibr ``imu.yaml`` (Kalibr's ``ImuParameters``) from a :class:`~.results.CoefficientExport`.

The Kalibr file holds every key Kalibr's ``ImuParameters`` reads (:data:`KALIBR_KEYS`), the
continuous-time white-noise densities in SI units converted from the IEEE Std 952 coefficients as

    gyroscope_noise_density [rad/s/sqrt(Hz)] = N [deg/h^0.5] * pi/180 / 60
    gyroscope_random_walk [rad/s^2/sqrt(Hz)] = K [deg/h^1.5] * pi/180 / 3600^1.5

(1 deg/h^0.5 = 1/60 deg/s^0.5 and deg/s^0.5 = deg/s/sqrt(Hz); 1 deg/h^1.5 = 3600^-1.5 deg/s^1.5);
the accelerometer's from its ``acc*`` channels' fits the same way without pi/180, or as given.
Numbers are written to 10 significant digits in a form YAML 1.1 (PyYAML, which Kalibr uses) reads
as floats. Where each came from is written as comments; a term the fit did not identify is written
from its 2-sigma upper bound only with a comment saying so, and :func:`kalibr_yaml` returns a note.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from vgyro_gui.core.channel_kinds import ACCELEROMETER
from vgyro_gui.core.display_units import SI_COEFFICIENTS
from vgyro_gui.core.flags import flags_text
from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.errors import DataError
from vgyro_gui.io.results import CoefficientExport, export_file_atomically, export_flags

_ARW, _RRW = TERM_INFO["angle_random_walk"], TERM_INFO["rate_random_walk"]
#: N [deg/h^0.5] -> gyroscope_noise_density [rad/s/sqrt(Hz)]
KALIBR_NOISE_DENSITY_FACTOR = SI_COEFFICIENTS["angle_random_walk"][1]
#: K [deg/h^1.5] -> gyroscope_random_walk [rad/s^2/sqrt(Hz)]
KALIBR_RANDOM_WALK_FACTOR = SI_COEFFICIENTS["rate_random_walk"][1]
#: every key Kalibr's ImuParameters reads, in the order written
KALIBR_KEYS = (
    "accelerometer_noise_density",
    "accelerometer_random_walk",
    "gyroscope_noise_density",
    "gyroscope_random_walk",
    "rostopic",
    "update_rate",
)
KALIBR_UNITS = {
    "accelerometer_noise_density": "m/s^2/sqrt(Hz)",
    "accelerometer_random_walk": "m/s^3/sqrt(Hz)",
    "gyroscope_noise_density": "rad/s/sqrt(Hz)",
    "gyroscope_random_walk": "rad/s^2/sqrt(Hz)",
}
# key -> (term, factor from the customary value, customary unit). An accelerometer channel in m/s^2
# is analysed as a gyro in deg/s would be: its "N" is a velocity random walk in m/s/h^0.5 and its
# "K" in m/s/h^1.5, so the factors are the gyro's without pi/180.
_KALIBR_SOURCES = {
    "accelerometer_noise_density": (
        "angle_random_walk",
        1.0 / _ARW.to_customary,
        _ARW.unit.replace("deg", "m/s"),
    ),
    "accelerometer_random_walk": (
        "rate_random_walk",
        1.0 / _RRW.to_customary,
        _RRW.unit.replace("deg", "m/s"),
    ),
    "gyroscope_noise_density": ("angle_random_walk", KALIBR_NOISE_DENSITY_FACTOR, _ARW.unit),
    "gyroscope_random_walk": ("rate_random_walk", KALIBR_RANDOM_WALK_FACTOR, _RRW.unit),
}


@dataclass(frozen=True)
class KalibrValue:
    """One number of the Kalibr file and where it came from.

    Attributes
    ----------
    key : the Kalibr key.
    si : the value in SI (see :data:`KALIBR_UNITS`).
    channel : the gyro or accelerometer column it came from ("" for a value given by the user).
    origin : "slope fit", "joint fit", "upper bound" (the term was not identified: its 2-sigma
        bound) or "given".
    customary : the coefficient it was converted from, in ``unit`` (None when given in SI).
    """

    key: str
    si: float
    channel: str
    origin: str
    customary: float | None = None
    unit: str = ""


def _coefficient_of(name: str, term_name: str, export: CoefficientExport, shown: dict, joint: dict):
    """(coefficient, origin): the shown value, else the joint fit's value or bound."""
    c = shown[name][term_name]
    if c.value is not None:
        return c, "slope fit" if export.mode == "range" else "joint fit"
    if c.upper_bound is None and name in joint:
        c = joint[name][term_name]
        if c.value is not None:
            return c, "joint fit"
    return (c, "upper bound") if c.upper_bound is not None else (None, "")


def _pick(key: str, channels: dict, export: CoefficientExport, joint: dict, kind: str) -> KalibrValue:
    """The Kalibr value of ``key`` from the largest of the channels' coefficients (identified ones
    first: a bound is used only when no channel identified the term)."""
    term_name, factor, customary_unit = _KALIBR_SOURCES[key]
    found = [(name, *_coefficient_of(name, term_name, export, channels, joint)) for name in channels]
    found = [(name, c, origin) for name, c, origin in found if c is not None]
    identified = [f for f in found if f[2] != "upper bound"]
    candidates = identified or found
    if not candidates:
        symbol = TERM_INFO[term_name].symbol
        raise DataError(
            f"{key}: {symbol} has no value and no bound for any {kind} ({', '.join(channels)}): "
            "Kalibr needs a number (use the joint fit, or fit that term's range)"
        )
    name, c, origin = max(
        candidates, key=lambda f: f[1].value if f[1].value is not None else f[1].upper_bound
    )
    value = c.value if c.value is not None else c.upper_bound
    return KalibrValue(key, value * factor, name, origin, value, customary_unit)


def check_accelerometer(has_channels: bool, noise_density: float | None, random_walk: float | None) -> bool:
    """Whether the accelerometer values are the given ones (True) or the channels' (False).

    Raises
    ------
    DataError
        Only one value given, or one not a positive number; or none given and no channels.
    """
    given = (noise_density, random_walk)
    if any(v is not None for v in given):
        if any(v is None or not (math.isfinite(v) and v > 0) for v in given):
            raise DataError(
                "give both --accel-noise-density and --accel-random-walk as positive numbers (SI: "
                "m/s^2/sqrt(Hz) and m/s^3/sqrt(Hz))"
            )
        return True
    if not has_channels:
        raise DataError(
            "Kalibr needs accelerometer_noise_density and accelerometer_random_walk, and the recording "
            "has no accelerometer (acc*) columns: give them with --accel-noise-density X "
            "--accel-random-walk Y (SI: m/s^2/sqrt(Hz), m/s^3/sqrt(Hz))"
        )
    return False


def kalibr_values(
    export: CoefficientExport,
    gyro: str | None = None,
    accel_noise_density: float | None = None,
    accel_random_walk: float | None = None,
) -> tuple[KalibrValue, ...]:
    """The four noise numbers of a Kalibr ``imu.yaml`` (see :func:`kalibr_yaml`).

    Raises
    ------
    DataError
        An unknown ``gyro``; a term with neither value nor bound; no accelerometer values (the
        recording has no ``acc*`` channels and the two densities were not given), or only one given,
        or one not a positive number.
    """
    shown = dict(export.gyros)
    if gyro is not None:
        if gyro not in shown:
            raise DataError(f"no gyro named {gyro!r} (the gyros are {', '.join(shown)})")
        shown = {gyro: shown[gyro]}
    joint = dict(export.joint_gyros)
    values = [_pick(key, shown, export, joint, "gyro") for key in KALIBR_KEYS[2:4]]
    if check_accelerometer(bool(export.accels), accel_noise_density, accel_random_walk):
        given = (accel_noise_density, accel_random_walk)
        accel = [
            KalibrValue(k, float(v), "", "given") for k, v in zip(KALIBR_KEYS[:2], given) if v is not None
        ]
    else:
        accels = dict(export.accels)
        accel = [_pick(key, accels, export, accels, "accelerometer") for key in KALIBR_KEYS[:2]]
    return (*accel, *values)


def _yaml_float(x: float) -> str:
    """``x`` to 10 significant digits as YAML 1.1 reads a float: with a decimal point (``1e+20``
    alone would be a string)."""
    text = repr(float(f"{float(x):.10g}"))
    return text if "." in text else f"{float(x):.9e}"


def origin_text(v: KalibrValue) -> str:
    """Where ``v`` came from, for a comment line: the term, its value and channel (an accelerometer's
    by its IEEE Std 1293 name), and whether it is a 2-sigma bound."""
    if v.origin == "given":
        return "given by the user"
    term_name = _KALIBR_SOURCES[v.key][0]
    symbol = TERM_INFO[term_name].symbol
    text = f"{symbol} = {v.customary:.7g} {v.unit} of {v.channel}"
    if v.key.startswith("accelerometer"):
        text = f"{ACCELEROMETER.term_name(term_name)} {text.replace(' of ', ' of accelerometer ')}"
    if v.origin == "upper bound":
        return f"NOT IDENTIFIED: from the 2-sigma upper bound of {text} (an upper limit, not a measurement)"
    return f"{text} ({v.origin})"


def bound_notes(key: str, v: KalibrValue) -> list[str]:
    """``[note]`` when the value written as ``key`` is a 2-sigma bound, else ``[]``."""
    if v.origin != "upper bound":
        return []
    return [f"{key} is the 2-sigma upper bound of a term the fit did not identify ({v.channel})"]


def kalibr_yaml(
    export: CoefficientExport,
    gyro: str | None = None,
    accel_noise_density: float | None = None,
    accel_random_walk: float | None = None,
) -> tuple[str, tuple[str, ...]]:
    """A Kalibr ``imu.yaml`` (every key ``ImuParameters`` reads) and the notes a user must see.

    Parameters
    ----------
    export : CoefficientExport
        The gyros' coefficients (``gyros``; ``joint_gyros`` where a slope fit has no value), the
        accelerometer channels' joint fits (``accels``, from their rates in m/s^2), ``rate_hz`` and
        ``rostopic``.
    gyro : str, optional
        The gyro whose N and K are written; by default the largest over the gyros (as for the
        accelerometer axes): a noise model should not understate any axis.
    accel_noise_density, accel_random_walk : float, optional
        SI values (m/s^2/sqrt(Hz), m/s^3/sqrt(Hz)) instead of the accelerometer channels.

    Returns
    -------
    text : str
        The YAML: the six keys with numbers written to 10 significant digits, and comments saying
        where each came from (a term not identified is marked as written from its bound).
    notes : tuple of str
        One line per value written from a bound, for the command line or the GUI.
    """
    values = kalibr_values(export, gyro, accel_noise_density, accel_random_walk)
    source = export.source or "a live recording"
    lines = [
        f"# Kalibr IMU noise model (ImuParameters) from the vgyro Allan analysis of {source}",
        f"# ({export.samples} samples at {export.rate_hz:g} Hz). Continuous-time densities in SI, from the",
        "# IEEE Std 952 coefficients (1 deg/h^0.5 = pi/180/60 rad/s/sqrt(Hz), 1 deg/h^1.5 =",
        "# pi/180/3600^1.5 rad/s^2/sqrt(Hz); accelerometer channels in m/s^2 the same without pi/180):",
    ]
    notes = []
    for v in values:
        flags = flags_text(export_flags(export, v.channel, _KALIBR_SOURCES[v.key][0])) if v.channel else ""
        lines.append(f"#   {v.key}: {origin_text(v)}" + (f" [flags: {flags}]" if flags else ""))
        notes += bound_notes(v.key, v)
    channel = values[2].channel  # the gyro N came from: "gyro_x:/topic" for a bag with several topics
    topic = export.rostopic or (channel.split(":", 1)[1] if ":" in channel else "/imu0")
    lines += [f"{v.key}: {v.si:.9e}  # {KALIBR_UNITS[v.key]}" for v in values]
    lines += [f"rostopic: {json.dumps(topic)}", f"update_rate: {_yaml_float(export.rate_hz)}  # Hz"]
    return "\n".join(lines) + "\n", tuple(notes)


def write_kalibr_yaml(
    path: str | Path,
    export: CoefficientExport,
    gyro: str | None = None,
    accel_noise_density: float | None = None,
    accel_random_walk: float | None = None,
) -> tuple[str, ...]:
    """Write :func:`kalibr_yaml` to ``path``; returns its notes. DataError names ``path``."""
    return write_noise_file(path, kalibr_yaml, export, gyro, accel_noise_density, accel_random_walk)


def write_noise_file(path: str | Path, make, export: CoefficientExport, *options) -> tuple[str, ...]:
    """Write ``make(export, *options) -> (text, notes)`` (a Kalibr or VINS-Fusion file) to ``path``
    atomically; returns the notes. A DataError names ``path``."""
    try:
        text, notes = make(export, *options)
    except DataError as exc:
        raise DataError(f"{path}: {exc}") from None
    export_file_atomically(path, export.source, lambda handle: handle.write(text))
    return notes
