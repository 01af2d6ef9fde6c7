"""``vgyro fuse``: the two virtual gyroscopes of a static recording, their 1-sigma and the dynamic check.

``vgyro fuse FILE [--samples N] [--arma P,Q] [--method ls|mle] [--omega-std X | --bandwidth HZ]
[--smooth] [--detrend ORDER] [--noise-detrend ORDER] [--r-without-quantization] [--warmup FRACTION]
[--params ANALYSIS.json] [--output FUSED.csv] [--array DESC] [--json]``

Beside VG1 and VG2 it reports the comparison at equal bandwidth (the low-passed plain and weighted
means, the full-noise-model VG), each output's ARW and bias-instability levels, and with ``--smooth``
the RTS-smoothed VGs. ``--output`` is written as the filters run. ``--display-units`` sets the units of
the printed text (rates; ARW and bias-instability levels in SI with rad/s), never of ``--json``.
``--array DESC`` fuses an array board once per board axis (:mod:`vgyro_gui.commands.array_fuse`).

Memory (issue 32: 12 h x 3 at 1 kHz, 4.32e7 samples a gyro, within 2.5 GB): the recording's samples
are read once and detrended in place (``fuse_input(..., overwrite_data=True)``, through
:func:`~vgyro_gui.core.fusion.recording_input.writeable_samples`: a recording's samples are read-only),
the time column is let go when no ``--output`` is written
(:meth:`~vgyro_gui.core.fusion.recording_input.FusionInput.without_times`), and each output (VG1, the
plain mean, VG2, the comparison's three) is measured as soon as it is whole and then let go: beside the
record (24 bytes a sample for 3 gyros) the fusion holds one output and its Allan phase at a time,
16 bytes a sample, and about 0.4 GB that does not grow with the record (the interpreter, its
libraries, the engines' segments). ``--output`` keeps the time column and VG1 through VG2's pass
(16 bytes a sample more) and writes block by block as VG2 runs. Measured on 12 h x 3 at 1 kHz (peak
RSS, ``/usr/bin/time -v``, round 12): 2.27 GB from the .npz, 2.32 GB from the CSV (round 11: 2.33 and
2.54 GB; 3.0 GB from the CSV in between, while the recording's spike and motion searches ran side by
side: :func:`~vgyro_gui.core.gridded.find_all` now runs them one after the other on so long a record).
The record alone is 1.04 GB and its time column 0.35 GB; a CSV's gyros now hold the parsed table's memory
alone (:mod:`vgyro_gui.io.readers`), so the time column is let go from a CSV as from an .npz.

``--smooth`` needs the whole record: the RTS smoother keeps every filtered state of the VG it smooths
(``n`` states x 8 bytes a sample: 4 for VG1's 3 gyros, 6 for VG2's; in a temporary file beyond 64 MB,
whose pages count in the resident set while they are mapped, see
:mod:`vgyro_gui.core.kalman.smoother`) and the smoothed output; at VG2's, the larger, 6 x 8 + 8 bytes a
sample and VG1's smoothed output (or VG2's Allan phase), 8 more: 64 bytes a sample above the record. Measured
on 1e7 x 3 at 1 kHz: 1.33 GB peak against 1.02 GB without ``--smooth`` (the comparison beside the
filters there), i.e. 1.33 GB = 0.4 GB + 1e7 x (32 + 64) bytes, the record and its time column
32 bytes a sample; 150 s of CPU against 65 s. For 12 h x 3 at 1 kHz that makes about
0.4 + 4.32e7 x (24 + 64) bytes = 4.2 GB; measured (round 12, the .npz): 4.38 GB peak, 432 s of CPU
(2.27 GB and 150 s without ``--smooth``).

The progress of the reading and the fusion is shown on a terminal's stderr
(:mod:`vgyro_gui.commands.progress_line`).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from vgyro_gui.commands.analyze import (
    add_display_units_option,
    add_temp_compensate_option,
    temp_channel_or_error,
)
from vgyro_gui.commands.array_fuse import add_array_option
from vgyro_gui.commands.data_quality import add_data_quality_options, reading_options
from vgyro_gui.commands.fusion_text import result_to_text
from vgyro_gui.commands.progress_line import ProgressLine
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import check_readable
from vgyro_gui.io.outputs import check_outputs

if TYPE_CHECKING:
    pass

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
    add_temp_compensate_option(p)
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
        check_outputs(
            {"--output": args.output}, force=args.force, inputs=(args.file, args.params, args.array)
        )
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
    from vgyro_gui.io.channel_names import writable_gyro_names
    from vgyro_gui.io.recording_stream import RecordingStream
    from vgyro_gui.io.results import fusion_to_json, read_analysis_terms
    from vgyro_gui.io.sources import open_recording

    board = None
    if args.array is not None:  # before the recording: a bad description fails at once
        from vgyro_gui.io.array_description import read_array_description

        board = read_array_description(args.array)
    line = ProgressLine(sys.stderr)
    try:
        rec = open_recording(
            args.file,
            topic=args.topic,
            min_samples=MIN_SAMPLES,
            progress=line.stage("reading"),
            **reading_options(args),
        )
    finally:
        line.close()
    given = fusion_input(rec, args.samples, segment=args.segment, despike=args.despike)
    if args.temp_compensate:
        given = _temp_compensated(given, rec, args)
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
    quality = None if given.quality is None else given.quality.to_dict()  # for --json, as read
    if args.output is None:  # no rows written: the time column (and the recording's others) let go
        given = given.without_times()
    del rec  # the recording is read no more: its samples are detrended in place (given.data)
    options = fusion_options(args)
    stream = None
    if args.output is not None:
        fused_names, renamed = writable_gyro_names(given.names, taken=("vg1", "vg2"))
        stream = RecordingStream(
            args.output,
            [*fused_names, "vg1", "vg2"],
            (
                f"vgyro fuse {args.file}: gyro columns as fused (detrend order {args.detrend})",
                "vg1, vg2: omega state of the conventional and the ARMA virtual gyroscope",
                *renamed,
            ),
            given.rate_hz,
        )

    def on_rows(start: int, columns: dict[str, np.ndarray]) -> None:
        rows = slice(start, start + len(columns["vg1"]))
        block = np.column_stack([columns["fused"], columns["vg1"], columns["vg2"]])
        stream.write(given.t[rows], block)

    try:
        result = fuse_input(
            given,
            options,
            terms,
            line.stage("fusing"),
            on_rows=on_rows if stream is not None else None,
            overwrite_data=True,  # the recording's samples are not read again: no second copy of them
        )
    except BaseException:
        if stream is not None:
            stream.abort()
        raise
    finally:
        line.close()
    if stream is not None:
        stream.close()
    if args.json:
        document = fusion_to_json(result)
        if quality is not None:  # the gaps, spikes, stuck samples and motion, as the analysis has them
            document["data_quality"] = quality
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


def _temp_compensated(given, rec, args):
    """``given`` with each gyro's thermal model removed (``--temp-compensate``), said on stderr."""
    from vgyro_gui.core.thermal import compensated_input

    temp_channel_or_error(rec, args.file)
    given, notes = compensated_input(given, rec, args.segment, args.despike)
    for note in notes:
        sys.stderr.write(f"note: {note}\n")
    return given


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
