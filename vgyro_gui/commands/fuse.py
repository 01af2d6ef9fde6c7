"""``vgyro fuse``: the two virtual gyroscopes of a static recording, their 1-sigma and the dynamic check.

``vgyro fuse FILE [--samples N] [--arma P,Q] [--method ls|mle] [--omega-std X | --bandwidth HZ]
[--smooth] [--detrend ORDER] [--noise-detrend ORDER] [--r-without-quantization] [--warmup FRACTION]
[--params ANALYSIS.json] [--output FUSED.csv] [--array DESC] [--json]``

Beside VG1 and VG2 it reports the comparison at equal bandwidth (the low-passed plain and weighted
means, the full-noise-model VG), each output's ARW and bias-instability levels, and with ``--smooth``
the RTS-smoothed VGs. ``--output`` is written as the filters run. ``--display-units`` sets the units of
the printed text (rates; ARW and bias-instability levels in SI with rad/s), never of ``--json``.
``--array DESC`` fuses an array board once per board axis (:mod:`vgyro_gui.commands.array_fuse`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from vgyro_gui.commands.analyze import add_display_units_option
from vgyro_gui.commands.array_fuse import add_array_option
from vgyro_gui.commands.data_quality import add_data_quality_options, reading_options
from vgyro_gui.core.display_units import coefficient_unit, rate_scale
from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.core.number_text import ratio_text, scientific, with_sigma
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import check_output, check_readable

if TYPE_CHECKING:
    from vgyro_gui.core.fusion.pipeline import FusionResult

#: the largest --omega-std accepted, deg/s: a per-step random walk beyond the 1e6 deg/s of physical
#: sense (see vgyro_gui.io.readers.MAX_RATE_DEG_S)
MAX_OMEGA_STD = 1e6


#: ``vgyro fuse --help``, written for a terminal
FUSE_HELP = """\
The conventional (VG1) and ARMA-improved (VG2) virtual gyroscopes of a static
recording: the 1-sigma of each gyro, of their plain mean, of VG1 and of VG2
after a warm-up, the ratio VG1/VG2, and a dynamic check (the RMS error on a
simulated turntable profile). Rates in deg/s.

  vgyro fuse two_hours.csv --samples 90000
  vgyro fuse two_hours.csv --params terms.json --output fused.csv --json

Beside VG1 and VG2 it reports the comparison at equal bandwidth (the low-passed
plain and weighted means, the full-noise-model VG), each output's ARW and
bias-instability levels, and with --smooth the RTS-smoothed VGs. --output is
written as the filters run.
"""


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    p = sub.add_parser(
        name,
        help="fuse a static recording into the paper's two virtual gyroscopes",
        description=FUSE_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", help="recording (CSV/TSV/.npz, or a ROS bag), at least 2 gyro columns")
    p.add_argument("--topic", action="append", metavar="TOPIC", help="ROS bag: Imu topic(s) (default: all)")
    p.add_argument("--samples", type=int, metavar="N", help="use the first N samples (default: all)")
    p.add_argument("--arma", type=_arma_order, default=(2, 1), metavar="P,Q", help="ARMA order (2,1)")
    p.add_argument("--method", choices=("ls", "mle"), default="ls", help="ARMA fit (default ls)")
    p.add_argument(
        "--omega-std",
        type=float,
        metavar="X",
        help="per-step std of omega's random walk, deg/s (default: K_min sqrt(T) of the gyros)",
    )
    p.add_argument(
        "--bandwidth",
        type=float,
        metavar="HZ",
        help="tune each virtual gyroscope's omega step to this -3 dB bandwidth, Hz (instead of --omega-std)",
    )
    p.add_argument(
        "--smooth",
        action="store_true",
        help="also report the Rauch-Tung-Striebel smoothed VG1 and VG2 (offline, the whole record)",
    )
    p.add_argument(
        "--detrend",
        type=_order,
        default=3,
        metavar="ORDER",
        help="polynomial removed from the data fused, 0-5 or none (3)",
    )
    p.add_argument(
        "--noise-detrend",
        type=_order,
        default=None,
        metavar="ORDER",
        help="polynomial removed before the noise-term fit (none)",
    )
    p.add_argument(
        "--r-without-quantization",
        action="store_true",
        help="leave the quantization variance 2 Q^2 / T^2 out of R (default: in, where Q is identified)",
    )
    p.add_argument(
        "--warmup",
        type=float,
        default=0.1,
        metavar="FRACTION",
        help="leading fraction left out of the metrics (0.1)",
    )
    p.add_argument(
        "--params", type=Path, metavar="ANALYSIS.json", help="noise terms from a saved 'vgyro analyze --json'"
    )
    p.add_argument(
        "--params-by-order",
        action="store_true",
        help="pair the --params gyros with the recording's by position, not by name",
    )
    p.add_argument("--output", type=Path, metavar="FUSED.csv", help="write t, the gyros, VG1, VG2")
    p.add_argument("--force", action="store_true", help="overwrite an existing --output file")
    add_data_quality_options(p)
    add_array_option(p, "fuse once per board axis")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    add_display_units_option(p)
    p.set_defaults(run=run)


def _check_options(args: argparse.Namespace) -> None:
    """Every file and number checked before any work (nothing written over an input or without --force)."""
    check_readable(args.file, "recording", bag_ok=True)
    if args.params is not None:
        check_readable(args.params, "--params")
    if args.array is not None:
        check_readable(args.array, "array description")
    if args.output is not None:
        check_output(args.output, force=args.force, inputs=(args.file, args.params, args.array))
    if args.omega_std is not None and not 0 < args.omega_std <= MAX_OMEGA_STD:
        raise DataError(
            f"--omega-std {args.omega_std:g}: expected a number of deg/s above 0, up to {MAX_OMEGA_STD:g}"
        )
    if args.bandwidth is not None and args.omega_std is not None:
        raise DataError("--bandwidth and --omega-std both set the omega step: give one")
    if not 0 <= args.warmup < 1:
        raise DataError(f"--warmup {args.warmup:g}: expected a fraction from 0 to below 1")
    if args.samples is not None and args.samples < 1:
        raise DataError(f"--samples {args.samples}: expected a positive number of samples")


def run(args: argparse.Namespace) -> int:
    _check_options(args)
    import numpy as np

    from vgyro_gui.core.fusion.pipeline import MIN_SAMPLES
    from vgyro_gui.core.fusion.recording_input import fuse_input, fusion_input
    from vgyro_gui.io.recording_stream import RecordingStream
    from vgyro_gui.io.results import fusion_to_json, read_analysis_terms
    from vgyro_gui.io.sources import open_recording

    board = None
    if args.array is not None:  # before the recording: a bad description fails at once
        from vgyro_gui.io.array_description import read_array_description

        board = read_array_description(args.array)
    rec = open_recording(args.file, topic=args.topic, min_samples=MIN_SAMPLES, **reading_options(args))
    given = fusion_input(rec, args.samples, segment=args.segment, despike=args.despike)
    for warning in given.warnings:  # the loader's name their file already
        named = warning.startswith(f"{args.file}")
        sys.stderr.write(f"warning: {warning}\n" if named else f"warning: {args.file}: {warning}\n")
    if given.note:  # the gaps, spikes and stuck samples, as the analysis says them
        sys.stderr.write(f"note: {given.note}\n")
    if board is not None:  # one fusion per board axis
        from vgyro_gui.commands.array_fuse import run_array

        return run_array(args, given, board, fusion_options(args))
    terms = None
    if args.params is not None:
        terms = read_analysis_terms(args.params, rec.names, by_order=args.params_by_order)
    options = fusion_options(args)
    stream = None
    if args.output is not None:
        stream = RecordingStream(
            args.output,
            [*given.names, "vg1", "vg2"],
            (
                f"vgyro fuse {args.file}: gyro columns as fused (detrend order {args.detrend})",
                "vg1, vg2: omega state of the conventional and the ARMA virtual gyroscope",
            ),
            given.rate_hz,
        )

    def on_rows(start: int, columns: dict[str, np.ndarray]) -> None:
        rows = slice(start, start + len(columns["vg1"]))
        block = np.column_stack([columns["fused"], columns["vg1"], columns["vg2"]])
        stream.write(given.t[rows], block)

    try:
        result = fuse_input(given, options, terms, on_rows=on_rows if stream is not None else None)
    except BaseException:
        if stream is not None:
            stream.abort()
        raise
    if stream is not None:
        stream.close()
    if args.json:
        document = fusion_to_json(result)
        if given.quality is not None:  # the gaps, spikes, stuck samples and motion, as the analysis has them
            document["data_quality"] = given.quality.to_dict()
        json.dump(document, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(result_to_text(result, args.display_units))
    return 0


def fusion_options(args: argparse.Namespace):
    """The ``FusionOptions`` of the command line."""
    from vgyro_gui.core.fusion.pipeline import FusionOptions

    return FusionOptions(
        detrend_order=args.detrend,
        noise_detrend_order=args.noise_detrend,
        arma_order=args.arma,
        arma_method=args.method,
        omega_std=args.omega_std,
        warmup_fraction=args.warmup,
        quantization_in_r=not args.r_without_quantization,
        bandwidth_hz=args.bandwidth,
        smooth=args.smooth,
        keep_outputs=False,  # their metrics are all the CLI reports: memory stays bounded
    )


def result_to_text(result: FusionResult, units: str = "deg/s") -> str:
    """A readable summary: the 1-sigma table, the ARMA model and the dynamic check; rates in the
    display unit ``units`` (``sigma2``, the ARMA model's innovation variance, in units^2)."""
    scale = rate_scale(units)
    dyn = result.dynamic
    rms = {} if dyn is None else {**dict(zip(dyn.names, dyn.single_rms)), "mean": dyn.mean_rms}
    if dyn is not None:
        rms.update(vg1=dyn.vg1_rms, vg2=dyn.vg2_rms)
    rows = [*zip(result.names, result.single_std), ("mean", result.mean_std)]
    rows += [("vg1", result.vg1_std), ("vg2", result.vg2_std)]
    lines = [
        f"{result.samples} samples at {result.rate_hz:g} Hz, 1-sigma after the first "
        f"{result.warmup_samples} (warm-up); omega step {result.omega_std * scale:.3g} {units} "
        f"({result.omega_std_source})",
        f"{'output':<12}{'1-sigma ' + units:>16}{'dynamic RMS ' + units:>20}",
    ]
    for name, std in rows:
        dynamic = rms.get(name, float("nan")) * scale
        lines.append(f"{name:<12}{_std_text(result, name, std * scale):>16}{dynamic:>20.4e}")
    a = result.arma
    lines.append(ratio_line(result))
    lines.append(
        f"ARMA model of VG1: ar={[round(float(v), 5) for v in a.ar]} "
        f"ma={[round(float(v), 5) for v in a.ma]} sigma2={a.sigma2 * scale**2:.5g} ({units})^2 ({a.message})"
    )
    from vgyro_gui.core.fusion.diagnosis import why_text

    why = why_text(result, units)
    if why:
        lines.append(why)
    for t in result.terms:
        fallbacks = [k for k, s in t.sources.items() if s != "fit"]
        if fallbacks:
            lines.append(f"{t.name}: " + ", ".join(f"{k} {t.sources[k]}" for k in fallbacks))
    lines += comparison_lines(result, units)
    return "\n".join(lines) + "\n"


def _std_text(result: FusionResult, key: str, std: float) -> str:
    """A 1-sigma with the digits its own relative error gives (``OutputMetrics.std_rel_error``: the
    outputs; a single gyro's, from its many independent samples, keeps four decimals)."""
    m = result.metrics.get(key)
    return scientific(std, None if m is None else std * m.std_rel_error)


def ratio_line(result: FusionResult) -> str:
    """``"ratio VG1/VG2: 1.012 ± 0.035 (VG2's 1σ 1.2 % lower)"``: digits as sure as the two 1-sigma
    are (their relative errors, ``OutputMetrics.std_rel_error``, added in quadrature: an upper
    estimate, the two share the record's noise)."""
    errors = [result.metrics[k].std_rel_error for k in ("vg1", "vg2") if k in result.metrics]
    sigma = result.ratio * math.hypot(*errors) if len(errors) == 2 else None
    value = with_sigma(result.ratio, sigma) if sigma else f"{result.ratio:.4f}"
    return f"ratio VG1/VG2: {value} (VG2's 1σ {ratio_text(result.ratio, sigma)})"


def comparison_lines(result: FusionResult, units: str = "deg/s") -> list[str]:
    """Bandwidths, and every output's 1-sigma, ARW and bias-instability levels, dynamic RMS, in the
    display unit ``units`` (the levels in the IEEE units, or in SI with rad/s)."""
    scale = rate_scale(units)
    arw_unit, arw_scale = coefficient_unit("angle_random_walk", units, TERM_INFO["angle_random_walk"].unit)
    bi_unit, bi_scale = coefficient_unit("bias_instability", units, "deg/h")
    lines = [
        f"bandwidth (-3 dB, a rate common to all gyros): VG1 {result.vg1_bandwidth_hz:.4g} Hz, "
        f"VG2 {result.vg2_bandwidth_hz:.4g} Hz (omega step {result.vg2_omega_std * scale:.3g} {units}); "
        f"comparison at {result.bandwidth_hz:.4g} Hz",
        f"{'output':<24}{'1-sigma ' + units:>14}{'ARW ' + arw_unit:>15}{'BI level ' + bi_unit:>16}"
        f"{'dynamic RMS':>13}{'bandwidth Hz':>14}",
    ]

    def num(value: float | None, spec: str, factor: float = 1.0) -> str:
        return "-" if value is None else format(value * factor, spec)

    for key, m in result.metrics.items():
        lines.append(
            f"{key:<24}{_std_text(result, key, m.std * scale):>14}{num(m.arw_deg_rh, '.4g', arw_scale):>15}"
            f"{num(m.bi_deg_h, '.4g', bi_scale):>16}{num(m.dynamic_rms, '.4g', scale):>13}"
            f"{num(m.bandwidth_hz, '.4g'):>14}"
        )
    for key, m in result.metrics.items():
        if m.note:
            lines.append(f"{key}: {m.note}")
    if result.missing_rows or result.missing_cells:
        lines.append(
            f"gaps: {result.missing_rows} rows without any gyro (outputs NaN there), "
            f"{result.missing_cells} single missing values (the VGs update with the other gyros)"
        )
    return lines


def _arma_order(text: str) -> tuple[int, int]:
    try:
        p, q = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected P,Q such as 2,1") from None
    if p < 0 or q < 0 or p + q == 0 or p > 10 or q > 10:
        raise argparse.ArgumentTypeError(f"'{text}': P and Q must be 0 to 10, not both 0")
    return p, q


def _order(text: str) -> int | None:
    if text.lower() == "none":
        return None
    try:
        order = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected a polynomial order 0 to 5 or 'none'") from None
    if not 0 <= order <= 5:
        raise argparse.ArgumentTypeError(f"'{text}': the order must be 0 to 5 or 'none'")
    return order
