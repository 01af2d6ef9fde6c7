"""The IMU noise block of a VINS-Fusion configuration file, from a :class:`~.results.CoefficientExport`.

VINS-Fusion reads its settings with OpenCV's ``cv::FileStorage`` from a YAML file whose first line is
``%YAML:1.0``; its IMU noise is four keys (``config/*/*.yaml`` of VINS-Fusion):

    acc_n  accelerometer white-noise density      m/s^2/sqrt(Hz)  = Kalibr accelerometer_noise_density
    gyr_n  gyroscope white-noise density          rad/s/sqrt(Hz)  = Kalibr gyroscope_noise_density
    acc_w  accelerometer bias random walk         m/s^3/sqrt(Hz)  = Kalibr accelerometer_random_walk
    gyr_w  gyroscope bias random walk             rad/s^2/sqrt(Hz) = Kalibr gyroscope_random_walk

The numbers are Kalibr's (:func:`~.kalibr.kalibr_values`: the same conversions, channel choice,
bounds and ``--accel-*`` values). The file holds the directive, comments saying where each number came
from, and the four keys, to paste into a VINS-Fusion configuration (which also needs the cameras');
``kalibr.write_noise_file(path, vins_yaml, export, ...)`` writes it (atomically, never over its source).
"""

from __future__ import annotations

from vgyro_gui.io.kalibr import KALIBR_UNITS, bound_notes, kalibr_values, origin_text
from vgyro_gui.io.results import CoefficientExport

#: VINS-Fusion key -> the Kalibr key of the same number, in the order VINS-Fusion's files list them
VINS_KEYS = {
    "acc_n": "accelerometer_noise_density",
    "gyr_n": "gyroscope_noise_density",
    "acc_w": "accelerometer_random_walk",
    "gyr_w": "gyroscope_random_walk",
}


def vins_yaml(
    export: CoefficientExport,
    gyro: str | None = None,
    accel_noise_density: float | None = None,
    accel_random_walk: float | None = None,
) -> tuple[str, tuple[str, ...]]:
    """``(text, notes)``: the ``%YAML:1.0`` block with VINS-Fusion's four IMU noise keys and the notes
    a user must see (a value from a 2-sigma bound). Parameters as :func:`~.kalibr.kalibr_yaml`.

    Raises
    ------
    DataError
        As :func:`~.kalibr.kalibr_values` (no accelerometer values, an unknown gyro, no value).
    """
    by_key = {v.key: v for v in kalibr_values(export, gyro, accel_noise_density, accel_random_walk)}
    lines = [
        "%YAML:1.0",
        f"# VINS-Fusion IMU noise from the vgyro Allan analysis of {export.source or 'a live recording'}",
        f"# ({export.samples} samples at {export.rate_hz:g} Hz): continuous-time densities in SI, as",
        "# Kalibr's imu.yaml (1 deg/h^0.5 = pi/180/60 rad/s/sqrt(Hz), 1 m/s/h^0.5 = 1/60 m/s^2/sqrt(Hz)).",
    ]
    notes = []
    for key, kalibr_key in VINS_KEYS.items():
        v = by_key[kalibr_key]
        lines.append(f"#   {key}: {origin_text(v)}")
        notes += bound_notes(key, v)
    lines += [
        f"{key}: {by_key[kalibr_key].si:.9e}  # {KALIBR_UNITS[kalibr_key]}"
        for key, kalibr_key in VINS_KEYS.items()
    ]
    return "\n".join(lines) + "\n", tuple(notes)
