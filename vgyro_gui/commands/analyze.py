"""``vgyro analyze FILE``: Allan deviation and IEEE Std 952 noise coefficients of each gyro.

A readable table by default; ``--json`` prints the issue's shape (``rate_hz``, ``samples``,
``gyros[{name, allan, coefficients}]``, ``correlation``) plus ``settings``, ``notes``, and per gyro
``segments``, ``range_fits`` and ``joint_fit``; ``tones`` (each tone of the spectrum in the model)
and, on a gyro with one, ``coefficients.sinusoid`` (amplitude in deg/s, ``frequency_hz``); with a
``temp*`` column, ``temperature`` (sensitivity in deg/h/degC, plain and lagged, correlation;
``--temp-compensate`` removes the thermal model first). Non-finite numbers are written as ``null``.
Notes (gaps, detrending, loader warnings) go to stderr.

FILE may be a ROS bag (``.bag``, ``.mcap``, ``.db3`` or a ROS 2 bag folder; ``--topic``). Exports,
beside the printed output: ``--csv`` the coefficients (as the Allan tab's CSV), ``--allan-csv`` the
curves of every deviation with bounds, ``--kalibr`` a Kalibr ``imu.yaml``. ``--deviation`` shows the
modified Allan, Hadamard or total deviation instead of the Allan deviation in the table (and adds a
``deviation`` object per gyro to the JSON); the noise-term fit is always on the Allan variance.
``--display-units`` (deg/s, deg/h or rad/s) sets the units of the table only: with rad/s the
coefficients read in SI (:mod:`vgyro_gui.core.display_units`); the JSON keeps its documented units.
``--array DESC`` adds an array board's summary per board axis (:mod:`vgyro_gui.commands.array_analyze`).
``--summary`` and ``--report`` (one FILE or many, folders, patterns):
:mod:`vgyro_gui.commands.analyze_batch`.

Accelerometers (the ``acc*`` columns, m/s^2; a file in g or mg is converted by the loader) are
analysed as the gyros are and reported after them (``--channels gyro|acc|all``, default all): a
second table in m/s^2 with the IEEE Std 1293 names and units, the JSON's ``accelerometers`` (shaped
as ``gyros``; :mod:`vgyro_gui.io.channel_results`), rows in ``--csv`` and ``--allan-csv``; each
axis's mean (gravity and bias) is removed before the Allan deviation, as for gyros, and a note says
so. ``--kalibr`` and ``--vins`` (VINS-Fusion's acc_n, gyr_n, acc_w, gyr_w) take the accelerometer
terms from these fits unless ``--accel-noise-density`` and ``--accel-random-walk`` are given.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace

from vgyro_gui.commands.accelerometers import (
    accelerometer_names,
    accelerometers_json,
    add_accelerometer_options,
    analyze_accelerometers,
)
from vgyro_gui.commands.analyze_batch import (
    add_batch_options,
    check_channels,
    is_batch,
    run_batch,
    write_outputs,
)
from vgyro_gui.commands.array_analyze import ArraySummary, add_array_options, read_board
from vgyro_gui.commands.data_quality import add_data_quality_options, reading_options
from vgyro_gui.commands.progress_line import ProgressLine
from vgyro_gui.core.channel_kinds import ACCELEROMETER, GYRO, ChannelKind
from vgyro_gui.core.display_units import DISPLAY_UNITS, display_coefficient, rate_scale
from vgyro_gui.core.flags import analysis_flags, flags_text, range_fit_flags
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.core.number_text import bound_text, rounded, sigma_text, with_sigma
from vgyro_gui.errors import DataError

#: ``--deviation`` choices: ``core.allan.deviations.DEVIATIONS`` (not imported here: it loads SciPy)
DEVIATION_CHOICES = ("adev", "mdev", "hdev", "totdev")


#: ``vgyro analyze --help``, written for a terminal
ANALYZE_HELP = """\
Allan deviation and the five IEEE Std 952 noise coefficients of each gyro
(Q quantization, N angle random walk, B bias instability, K rate random walk,
R rate ramp), each with its 1-sigma, and the correlation between gyros.

  vgyro analyze two_hours.csv
  vgyro analyze two_hours.csv --json > terms.json
  vgyro analyze imu.mcap --topic /imu/data --kalibr imu.yaml --csv coeffs.csv
  vgyro analyze imu.csv --channels acc --vins vins_imu.yaml
  vgyro analyze two_hours.csv --report two_hours.html
  vgyro analyze bench/ 'runs/*.csv' --summary summary.csv --report compared.html

A table by default; --json prints one JSON object instead (numbers that are not
finite are null). Notes (gaps, detrending, the loader's warnings) go to stderr.
Accelerometer columns (acc*, m/s^2; 'acc_x [g]' is converted) are analysed the
same way and reported after the gyros, with their own terms: quantization m/s,
velocity random walk m/s/h^0.5, bias instability mg, acceleration random walk
m/s/h^1.5, acceleration ramp m/s/h^2 (--channels gyro|acc|all). --kalibr and
--vins use their measured noise unless --accel-* give it.
FILE may be a CSV/TSV, .npz or a ROS bag (.bag, .mcap, .db3, or a ROS 2 bag
folder; --topic). --deviation shows the modified Allan, Hadamard or total
deviation in the table instead; the noise-term fit is always on the Allan
variance. With several FILEs (or a folder, or a quoted glob pattern) the
recordings are analysed one by one, a line each on stderr, into --summary (one
CSV row per recording and gyro) and --report (one HTML report comparing them);
a file that fails is an error line and the others go on (exit 2 at the end).
"""


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    p = sub.add_parser(
        name,
        help="Allan deviation and noise coefficients of a recording",
        description=ANALYZE_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="recording (CSV/TSV or .npz)")
    p.add_argument("--rate", type=float, metavar="HZ", help="sample rate in Hz (default: from the file)")
    p.add_argument("--units", choices=("deg/s", "rad/s", "deg/h"), help="units of the file's columns")
    p.add_argument("--data", choices=("rate", "angle", "delta-angle"), help="what the columns hold")
    p.add_argument(
        "--detrend",
        type=int,
        choices=range(6),
        metavar="ORDER",
        help="remove a polynomial of ORDER 0..5 first (default: none; it lowers K and R)",
    )
    p.add_argument("--taus", choices=("octave", "decade", "log", "all"), default="octave", help="tau grid")
    p.add_argument(
        "--tau-range",
        metavar="MIN:MAX",
        help="fit the noise terms only over taus MIN..MAX s (default: automatic, the short taus bent by "
        "the sensor's bandwidth left out)",
    )
    add_data_quality_options(p)
    add_temp_compensate_option(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    add_display_units_option(p)
    p.add_argument(
        "--deviation",
        choices=DEVIATION_CHOICES,
        help="the deviation shown: adev (overlapping Allan, default), mdev (modified), hdev "
        "(overlapping Hadamard), totdev (total); the noise fit stays on the Allan variance",
    )
    p.add_argument(
        "--topic",
        action="append",
        metavar="TOPIC",
        help="ROS bag: the sensor_msgs/Imu topic to read (repeat for several; default: all, aligned)",
    )
    p.add_argument("--csv", metavar="COEFFS.csv", help="write the noise coefficients as CSV")
    p.add_argument(
        "--allan-csv",
        metavar="CURVE.csv",
        help="write every deviation's curve (tau, value, bounds, n) as CSV",
    )
    p.add_argument("--kalibr", metavar="imu.yaml", help="write a Kalibr IMU noise model")
    add_accelerometer_options(p)
    p.add_argument(
        "--force", action="store_true", help="overwrite existing --csv, --allan-csv, --kalibr files"
    )
    p.add_argument(
        "--gyro", metavar="NAME", help="the gyro for --kalibr (default: the largest N and K over the gyros)"
    )
    p.add_argument(
        "--accel-noise-density",
        type=float,
        metavar="X",
        help="--kalibr accelerometer_noise_density in m/s^2/sqrt(Hz) (default: from the acc* columns)",
    )
    p.add_argument(
        "--accel-random-walk",
        type=float,
        metavar="Y",
        help="--kalibr accelerometer_random_walk in m/s^3/sqrt(Hz) (default: from the acc* columns)",
    )
    add_array_options(p)
    add_batch_options(p)
    p.set_defaults(run=run)


def add_temp_compensate_option(p: argparse.ArgumentParser) -> None:
    """``--temp-compensate`` (analyze and fuse)."""
    p.add_argument(
        "--temp-compensate",
        action="store_true",
        help="remove each gyro's fitted thermal drift (slope on the temp column, with its lag) before "
        "the analysis; where the drift follows temperature it lowers K and R",
    )


def temp_channel_or_error(recording, path) -> None:
    """A ``DataError`` naming ``path`` when ``--temp-compensate`` has no temperature column."""
    from vgyro_gui.core.thermal import temperature_channel

    if temperature_channel(recording) is None:
        raise DataError(f"{path}: --temp-compensate: the file has no temperature column (temp...)")


def add_display_units_option(p: argparse.ArgumentParser) -> None:
    """``--display-units`` (alias ``--plot-units``): the units of the printed text, not of the JSON."""
    p.add_argument(
        "--display-units",
        "--plot-units",
        dest="display_units",
        choices=DISPLAY_UNITS,
        default="deg/s",
        help="units of the printed tables (default deg/s); with rad/s the noise coefficients are in SI "
        "(Q rad, N rad/s^0.5, B rad/s, K rad/s^1.5, R rad/s^2); --json keeps deg/s and the IEEE units; "
        "the accelerometers' table stays in m/s^2",
    )


def parse_tau_range(text: str | None) -> tuple[float, float] | None:
    """``"MIN:MAX"`` [s] -> ``(MIN, MAX)``; ``DataError`` naming the option otherwise."""
    if text is None:
        return None
    lo, sep, hi = text.partition(":")
    try:
        values = (float(lo), float(hi))
    except ValueError:
        values = None
    if (
        not sep
        or values is None
        or not all(math.isfinite(v) and v > 0 for v in values)
        or values[0] >= values[1]
    ):
        raise DataError(f"--tau-range {text}: expected MIN:MAX in seconds with 0 < MIN < MAX, e.g. 0.1:1000")
    return values


def _coefficient_text(c) -> str:
    """Value and 1-sigma with the digits the 1-sigma gives (``core.number_text``); a bound as one."""
    if c.identified:
        return f"{rounded(c.value, c.sigma):>12s}  {sigma_text(c.sigma):>10s}"
    if c.upper_bound is not None:
        return f"{'n/i':>12s}  {bound_text(c.upper_bound)}"
    return f"{'n/i':>12s}  {'':>10s}"


def format_table(result, shown: dict | None = None, units: str = "deg/s", kind: ChannelKind = GYRO) -> str:
    """The default human-readable report of a ``RecordingAnalysis``; ``shown`` (gyro -> AllanResult)
    replaces each gyro's Allan deviation in it (``--deviation``); ``units`` is the display unit of
    the deviations and, through it, of the coefficients (:mod:`vgyro_gui.core.display_units`).
    With ``kind`` ACCELEROMETER (an analysis of the accelerometer axes) the same layout in m/s^2 and
    the accelerometer's names and units (:mod:`vgyro_gui.core.channel_kinds`); ``units`` unused."""
    from vgyro_gui.core.allan.deviations import LABELS

    scale = rate_scale(units) if kind is GYRO else 1.0
    units = units if kind is GYRO else kind.unit
    width = max(18, *map(len, kind.terms))

    def shown_coefficient(name, c):
        return display_coefficient(name, c, units) if kind is GYRO else kind.coefficient(name, c)

    prefix = "" if kind is GYRO else "accelerometers: "
    lines = [
        f"{prefix}{result.samples} samples at {result.rate_hz:g} Hz ({result.samples / result.rate_hz:g} s)"
    ]
    if result.quality is not None:
        lines.append(result.quality.summary())
    flags_of = analysis_flags(result)
    for g in result.gyros:
        what = "" if kind is GYRO else f" ({kind.name})"
        lines += [
            "",
            f"== {g.name}{what}: noise coefficients (joint fit, octave taus; n/i = not identified, "
            "2-sigma bound)",
        ]
        lines.append(f"  {'term':{width}s} {'':2s} {'value':>12s}  {'1-sigma':>10s}  unit")
        for name in TERMS:
            c = shown_coefficient(name, g.joint.terms[name])
            label = kind.term_name(name)
            flags = flags_text(flags_of[g.name][name])
            lines.append(
                f"  {label:{width}s} {TERM_INFO[name].symbol:2s} {_coefficient_text(c)}  {c.unit}"
                + (f"  [{flags}]" if flags else "")
            )
        j = g.joint
        lines.append(
            f"  fit over tau {j.tau[0]:.4g} .. {j.tau[-1]:.4g} s: chi2 = {j.chi2:.4g} for {j.dof} dof, "
            f"p = {j.p_value:.3g}" + ("  (rejected)" if j.rejected else "")
        )
        lines += [f"  note: {note}" for note in g.notes]
        if g.range_fits:
            lines.append("  range fits (each over the taus where its term dominates the joint fit):")
            for f in g.range_fits:
                c = shown_coefficient(f.term, f.coefficient)
                flags = flags_text(range_fit_flags(f))
                lines.append(
                    f"    {kind.term_name(f.term):{width}s} tau {f.tau_min:9.4g} .. {f.tau_max:<9.4g} s  "
                    f"{TERM_INFO[f.term].symbol} = {with_sigma(c.value, c.sigma)} {c.unit}"
                    + (f"  [{flags}]" if flags else "")
                )
        a = g.allan if shown is None else shown[g.name]
        label = "Allan deviation" if a.kind == "adev" else LABELS[a.kind][0].upper() + LABELS[a.kind][1:]
        lines.append(f"  {label} ({result.settings.taus} taus):")
        if a.note:
            lines.append(f"    note: {a.note}")
        lines.append(f"    {'tau [s]':>12s} {a.kind + f' [{units}]':>14s} {'lo':>12s} {'hi':>12s} {'n':>9s}")
        for k in range(len(a.tau)):
            lo = f"{a.lo[k] * scale:12.5g}" if a.lo is not None else f"{'':12s}"
            hi = f"{a.hi[k] * scale:12.5g}" if a.hi is not None else f"{'':12s}"
            lines.append(f"    {a.tau[k]:12.5g} {a.adev[k] * scale:14.6g} {lo} {hi} {int(a.n[k]):9d}")
    names = [g.name for g in result.gyros]
    order = result.settings.correlation_detrend_order
    lines += ["", f"correlation of the drift (detrend order {order}):"]
    lines.append("  " + " ".join(f"{n:>10s}" for n in ["", *names]))
    for name, row in zip(names, result.correlation):
        lines.append("  " + f"{name:>10s} " + " ".join(f"{v:10.4g}" for v in row))
    return "\n".join(lines)


def _deviation_json(r) -> dict[str, object]:
    def nums(values):
        return None if values is None else [float(v) for v in values]

    return {
        "kind": r.kind,
        "tau_s": nums(r.tau),
        "value": nums(r.adev),
        "lo": nums(r.lo),
        "hi": nums(r.hi),
        "n": [int(v) for v in r.n],
        "alpha": None if r.alpha is None else [int(v) for v in r.alpha],
        "edf": nums(r.edf),
        "note": r.note,
    }


def _curves(recording, settings, kinds) -> tuple[tuple[str, dict], ...]:
    """Each gyro's deviations ``kinds`` on the data the analysis used (gaps as NaN, detrended); for
    accelerometers, pass their ``core.channel_kinds.channel_recording``."""
    from vgyro_gui.core.allan.deviations import deviation_curves
    from vgyro_gui.core.analysis import analysed_gyros

    data, rate = analysed_gyros(recording, settings)
    return tuple(
        (name, deviation_curves(data[:, i], rate, kinds, settings.taus))
        for i, name in enumerate(recording.names)
    )


def _export(args, recording, result, accels, settings) -> None:
    """The files asked for: ``result`` the gyros' analysis (None with ``--channels acc``), ``accels``
    the accelerometers' (None without)."""
    from vgyro_gui.core.channel_kinds import channel_recording
    from vgyro_gui.io.kalibr import kalibr_yaml, write_noise_file
    from vgyro_gui.io.results import coefficient_export, write_allan_curve_csv, write_coefficients_csv
    from vgyro_gui.io.rosbag import rostopic_of
    from vgyro_gui.io.vins import vins_yaml

    source = str(recording.path)
    if result is None:  # --channels acc: the accelerometers' rows only
        export = replace(coefficient_export(accels, source, accels), gyros=(), joint_gyros=())
    else:
        export = coefficient_export(result, source, accels, rostopic_of(recording, args.gyro))
    written = []
    if args.csv:
        shown = export if args.channels != "gyro" else replace(export, accels=())
        _write(args.csv, write_coefficients_csv, shown)
        written.append(args.csv)
    if args.allan_csv:
        curves = () if result is None else _curves(recording, settings, DEVIATION_CHOICES)
        names = () if accels is None or args.channels == "gyro" else tuple(g.name for g in accels.gyros)
        if names:
            curves += _curves(channel_recording(recording, names), settings, DEVIATION_CHOICES)
        rate, samples = (result or accels).rate_hz, (result or accels).samples
        _write(args.allan_csv, write_allan_curve_csv, curves, rate, samples, export.source, names)
        written.append(args.allan_csv)
    for path, make in ((args.kalibr, kalibr_yaml), (args.vins, vins_yaml)):
        if not path:
            continue
        given = (args.accel_noise_density, args.accel_random_walk)
        for note in _write(path, write_noise_file, make, export, args.gyro, *given):
            sys.stderr.write(f"warning: {path}: {note}\n")
        written.append(path)
    for path in written:
        sys.stderr.write(f"note: wrote {path}\n")


def _write(path, writer, *arguments):
    try:
        return writer(path, *arguments)
    except OSError as exc:
        raise DataError(f"{path}: cannot write: {exc.strerror or exc}") from None


def _shown(recording, settings, kind: str | None, result) -> dict | None:
    """``--deviation``: each channel's deviation ``kind`` (None without, or without ``result``)."""
    if kind is None or result is None:
        return None
    return {name: curves[kind] for name, curves in _curves(recording, settings, (kind,))}


def read_input(args: argparse.Namespace, path: str, progress=None):
    """The recording ``path`` read as the options say (checked readable first: fails at once);
    ``progress``: the reading's progress callback (a CSV's bytes, see ``open_recording``)."""
    from vgyro_gui.io.files import check_readable

    check_readable(path, "recording", bag_ok=True)  # before the numerical imports
    from vgyro_gui.core.analysis import MIN_SAMPLES
    from vgyro_gui.io.sources import open_recording

    return open_recording(
        path,
        topic=args.topic,
        units=args.units,
        data_type=args.data,
        rate_hz=args.rate,
        min_samples=MIN_SAMPLES,
        progress=progress,
        **reading_options(args),
    )


def settings_of(args: argparse.Namespace):
    """The ``AnalysisSettings`` the options say."""
    from vgyro_gui.core.analysis import AnalysisSettings

    return AnalysisSettings(
        taus=args.taus,
        detrend_order=args.detrend,
        fit_tau_range=parse_tau_range(args.tau_range),
        segment=args.segment,
        despike=args.despike,
        temp_compensate=args.temp_compensate,
    )


def run(args: argparse.Namespace) -> int:
    from vgyro_gui.io.files import check_readable
    from vgyro_gui.io.outputs import check_outputs

    if is_batch(args):
        return run_batch(args, read_input, settings_of(args))
    check_readable(args.file, "recording", bag_ok=True)  # before the numerical imports: fails at once
    outputs = {
        "--csv": args.csv,
        "--allan-csv": args.allan_csv,
        "--kalibr": args.kalibr,
        "--vins": args.vins,
        "--array-csv": args.array_csv,
        "--summary": args.summary,
        "--report": args.report,
    }
    check_outputs(outputs, force=args.force, inputs=(args.file, args.array))
    check_channels(args)
    line = ProgressLine(sys.stderr)
    try:
        recording = read_input(args, args.file, line.stage("reading"))
        result = _analysed(args, recording, line)
    finally:
        line.close()
    return _report(args, recording, *result)


def _analysed(args: argparse.Namespace, recording, line: ProgressLine):
    """``(settings, names, result, array, accels, skipped)``: the gyros' and the accelerometers'
    analyses of ``recording`` as the options say, each stage's progress on ``line``."""
    from vgyro_gui.core.analysis import analyze_recording

    settings = settings_of(args)
    if args.temp_compensate:
        temp_channel_or_error(recording, args.file)
    names = accelerometer_names(recording, args)  # refuses a file it cannot write before a long analysis
    board = read_board(args, recording)
    gyros = line.stage("analysing")
    result = analyze_recording(recording, settings, gyros) if args.channels != "acc" else None
    array = None
    if board is not None and result is not None:
        array = ArraySummary.of(board, recording, result, settings)
    accels, skipped = analyze_accelerometers(recording, names, settings, args)
    return settings, names, result, array, accels, skipped


def _report(args: argparse.Namespace, recording, settings, names, result, array, accels, skipped) -> int:
    """Write the notes, the table or JSON document and the files the options ask for."""
    from vgyro_gui.core.channel_kinds import channel_recording
    from vgyro_gui.io.results import analysis_to_json

    told = set()
    for note in (*(result.notes if result else ()), *(accels.notes if accels else ()), *skipped):
        if note not in told:  # the loader's warnings come with both analyses
            told.add(note)
            sys.stderr.write(f"note: {note}\n")
    reported = accels if args.channels != "gyro" else None
    shown = _shown(recording, settings, args.deviation, result)
    shown_acc = None
    if reported is not None and args.deviation is not None:
        shown_acc = _shown(channel_recording(recording, names), settings, args.deviation, reported)
    if args.json:
        if result is not None:
            document = analysis_to_json(result)
        else:
            document = {**analysis_to_json(accels), "gyros": [], "correlation": []}
        document.update(accelerometers_json(reported, skipped))
        for key, by_name in (("gyros", shown), ("accelerometers", shown_acc)):
            for entry in document[key] if by_name is not None else ():
                entry["deviation"] = _deviation_json(by_name[entry["name"]])
        if array is not None:
            document["array"] = array.json()
        sys.stdout.write(json.dumps(document, allow_nan=False) + "\n")
    else:
        tables = [] if result is None else [format_table(result, shown, args.display_units)]
        if reported is not None:
            tables.append(format_table(reported, shown_acc, kind=ACCELEROMETER))
        sys.stdout.write("\n\n".join(tables) + "\n")
        if array is not None:
            sys.stdout.write(array.text(args.display_units))
    _export(args, recording, result, accels, settings)
    if array is not None:
        array.export(args.array_csv)
    if result is not None and (args.summary or args.report):
        from vgyro_gui.core.characterisation import characterise

        write_outputs(args, [characterise(args.file, recording, result, reported)])
    return 0
