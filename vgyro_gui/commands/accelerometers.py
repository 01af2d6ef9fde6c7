"""``vgyro analyze``'s accelerometers: ``--channels`` and ``--vins``, which acc* channels are analysed,
their analysis, and the keys they add to the JSON.

The accelerometer axes (the ``acc*`` columns, m/s^2) are analysed as the gyros are
(:func:`vgyro_gui.core.analysis.analyze_channels`) and reported after them; ``--channels gyro``
leaves them out of the report (they are still analysed when the Kalibr or VINS-Fusion file takes
its accelerometer terms from them), ``--channels acc`` leaves out the gyros. A dead or unusable
axis (a constant column, too few samples) is a note, not an error, unless the accelerometers were
asked for (``--channels acc``, or ``--kalibr``/``--vins`` without ``--accel-*``).
"""

from __future__ import annotations

import argparse

from vgyro_gui.core.channel_kinds import ACCELEROMETER
from vgyro_gui.errors import DataError

#: ``--channels`` choices: the gyros, the accelerometers, or both
CHANNELS = ("gyro", "acc", "all")


def add_accelerometer_options(p: argparse.ArgumentParser) -> None:
    """``--vins FILE`` and ``--channels gyro|acc|all``."""
    p.add_argument(
        "--vins",
        metavar="vins.yaml",
        help="write VINS-Fusion's IMU noise keys acc_n, gyr_n, acc_w, gyr_w (the Kalibr numbers)",
    )
    p.add_argument(
        "--channels",
        choices=CHANNELS,
        default="all",
        help="what is analysed and reported: gyro, acc (the accelerometer acc* columns, m/s^2) or all "
        "(default: the accelerometers after the gyros)",
    )


def accelerometer_names(recording, args) -> list[str]:
    """The acc* channels analysed: all of them unless ``--channels gyro``; with ``--channels gyro``
    the ones the Kalibr or VINS file takes its values from (none when given). DataError when a file
    asked for cannot be written (no accelerometer values, an unknown --gyro, no gyros) or when
    ``--channels acc`` finds no accelerometer."""
    from vgyro_gui.io.column_roles import aux_channels
    from vgyro_gui.io.kalibr import check_accelerometer

    names = list(aux_channels(recording.aux, ACCELEROMETER.unit))
    if args.channels == "acc" and not names:
        where = f"{recording.path}: " if recording.path is not None else ""
        raise DataError(f"{where}--channels acc: the recording has no accelerometer (acc*) columns")
    target = args.kalibr or args.vins
    if not target:
        return names if args.channels != "gyro" else []
    try:
        if args.channels == "acc":
            raise DataError("Kalibr and VINS-Fusion need the gyros too: leave out --channels acc")
        if args.gyro is not None:
            recording.gyro(args.gyro)
        given = check_accelerometer(bool(names), args.accel_noise_density, args.accel_random_walk)
    except DataError as exc:
        raise DataError(f"{target}: {exc}") from None
    return names if args.channels != "gyro" or not given else []


def analyze_accelerometers(recording, names, settings, args):
    """``(RecordingAnalysis | None, skipped notes)``: the accelerometers ``names`` analysed with
    ``settings``; an analysis that fails is a note unless the accelerometers were asked for."""
    from vgyro_gui.core.analysis import analyze_channels

    if not names:
        return None, []
    try:
        return analyze_channels(recording, names, settings), []
    except DataError as exc:  # a dead axis does not cost the gyros' report, unless it was asked for
        given = args.accel_noise_density is not None
        if args.channels == "acc" or ((args.kalibr or args.vins) and not given):
            raise
        return None, [f"the accelerometers are not analysed: {exc}"]


def accelerometers_json(reported, skipped) -> dict[str, object]:
    """The keys the accelerometers add to the ``--json`` document: ``accelerometers`` (empty without
    any), and with an analysis :func:`vgyro_gui.io.channel_results.accelerometer_json`'s; the
    ``skipped`` notes as ``accelerometer_notes``."""
    from vgyro_gui.io.channel_results import accelerometer_json

    keys: dict[str, object] = {"accelerometers": []}
    if skipped:
        keys["accelerometer_notes"] = list(skipped)
    if reported is not None:
        keys.update(accelerometer_json(reported))
    return keys
