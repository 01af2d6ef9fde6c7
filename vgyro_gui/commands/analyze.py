"""``vgyro analyze FILE``: Allan deviation and IEEE Std 952 noise coefficients of each gyro.

A readable table by default; ``--json`` prints the issue's shape (``rate_hz``, ``samples``,
``gyros[{name, allan, coefficients}]``, ``correlation``) plus ``settings``, ``notes``, and per gyro
``segments``, ``range_fits`` and ``joint_fit``. Non-finite numbers are written as ``null``. Notes
(gaps, detrending, loader warnings) go to stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from vgyro_gui.commands.data_quality import add_data_quality_options
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.errors import DataError


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    p = sub.add_parser(name, help="Allan deviation and noise coefficients of a recording")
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
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(run=run)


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
    if c.identified:
        return f"{c.value:12.5g}  {c.sigma:10.3g}"
    if c.upper_bound is not None:
        return f"{'n/i':>12s}  {'< ' + format(c.upper_bound, '.3g'):>10s}"
    return f"{'n/i':>12s}  {'':>10s}"


def format_table(result) -> str:
    """The default human-readable report of a ``RecordingAnalysis``."""
    lines = [f"{result.samples} samples at {result.rate_hz:g} Hz ({result.samples / result.rate_hz:g} s)"]
    if result.quality is not None:
        lines.append(result.quality.summary())
    for g in result.gyros:
        lines += [
            "",
            f"== {g.name}: noise coefficients (joint fit, octave taus; n/i = not identified, 2-sigma bound)",
        ]
        lines.append(f"  {'term':18s} {'':2s} {'value':>12s}  {'1-sigma':>10s}  unit")
        for name in TERMS:
            t = TERM_INFO[name]
            lines.append(f"  {name:18s} {t.symbol:2s} {_coefficient_text(g.joint.terms[name])}  {t.unit}")
        j = g.joint
        lines.append(
            f"  fit over tau {j.tau[0]:.4g} .. {j.tau[-1]:.4g} s: chi2 = {j.chi2:.4g} for {j.dof} dof, "
            f"p = {j.p_value:.3g}" + ("  (rejected)" if j.rejected else "")
        )
        lines += [f"  note: {note}" for note in g.notes]
        if g.range_fits:
            lines.append("  suggested segments (range fit):")
            for f in g.range_fits:
                c = f.coefficient
                lines.append(
                    f"    {f.term:18s} tau {f.tau_min:9.4g} .. {f.tau_max:<9.4g} s  "
                    f"{TERM_INFO[f.term].symbol} = {c.value:.5g} +- {c.sigma:.3g} {c.unit}"
                )
        lines.append(f"  Allan deviation ({result.settings.taus} taus):")
        lines.append(f"    {'tau [s]':>12s} {'adev [deg/s]':>14s} {'lo':>12s} {'hi':>12s} {'n':>9s}")
        a = g.allan
        for k in range(len(a.tau)):
            lo = f"{a.lo[k]:12.5g}" if a.lo is not None else f"{'':12s}"
            hi = f"{a.hi[k]:12.5g}" if a.hi is not None else f"{'':12s}"
            lines.append(f"    {a.tau[k]:12.5g} {a.adev[k]:14.6g} {lo} {hi} {int(a.n[k]):9d}")
    names = [g.name for g in result.gyros]
    order = result.settings.correlation_detrend_order
    lines += ["", f"correlation of the drift (detrend order {order}):"]
    lines.append("  " + " ".join(f"{n:>10s}" for n in ["", *names]))
    for name, row in zip(names, result.correlation):
        lines.append("  " + f"{name:>10s} " + " ".join(f"{v:10.4g}" for v in row))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from vgyro_gui.io.files import check_readable

    check_readable(args.file, "recording")  # before the numerical imports: a bad file fails at once
    from vgyro_gui.core.analysis import MIN_SAMPLES, AnalysisSettings, analyze_recording
    from vgyro_gui.io.loader import load_recording
    from vgyro_gui.io.results import analysis_to_json

    recording = load_recording(
        args.file,
        units=args.units,
        data_type=args.data,
        rate_hz=args.rate,
        min_samples=MIN_SAMPLES,
        time_unit=args.time_unit,
    )
    tau_range = parse_tau_range(args.tau_range)
    settings = AnalysisSettings(
        taus=args.taus,
        detrend_order=args.detrend,
        fit_tau_range=tau_range,
        segment=args.segment,
        despike=args.despike,
    )
    result = analyze_recording(recording, settings)
    for note in result.notes:
        sys.stderr.write(f"note: {note}\n")
    if args.json:
        sys.stdout.write(json.dumps(analysis_to_json(result), allow_nan=False) + "\n")
    else:
        sys.stdout.write(format_table(result) + "\n")
    return 0
