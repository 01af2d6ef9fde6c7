"""``vgyro analyze A B C ... --summary summary.csv --report report.html``: many recordings at once.

The inputs are files, folders (the recordings in them: CSV/TSV/TXT, ``.npz``, ROS bags; not
recursive; vgyro's own result CSVs left out, :data:`RESULT_FILE_STARTS`) or quoted glob patterns,
expanded in that order (a folder's and a pattern's matches sorted by name). Each recording is read
and analysed with the same options as a single ``vgyro analyze FILE`` (``analyze.read_input`` and
``analyze.settings_of``, handed to :func:`run_batch`), one at a time; each prints one progress line
on stderr (``[2/8] b.csv: 3 gyros, 360,000 samples used, 2 notes``) or, when it cannot be read or
analysed, one ``error: ...`` line, and the others go on. At the end the summary CSV
(:mod:`vgyro_gui.io.summary`) gets one row per recording and gyro (an ``error`` row for each failed
file) and the report (:mod:`vgyro_gui.io.report_html`) compares the recordings analysed; the exit
status is 2 when any input failed, else 0. Nothing goes to stdout.

With one FILE, ``vgyro analyze FILE`` prints its table or JSON as always and ``--summary`` /
``--report`` are written beside it (:func:`write_outputs`).
"""

from __future__ import annotations

import argparse
import glob
import sys
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

from vgyro_gui.errors import DataError

#: a folder's recordings: the loader's text and NumPy formats, and the ROS bags
RECORDING_SUFFIXES = (".csv", ".tsv", ".tab", ".txt", ".npz", ".bag", ".mcap", ".db3")
#: the first line of vgyro's own result CSVs (the summary, the coefficient and Allan curve exports), left
#: out of a folder's recordings: a summary written into the folder it summarises is not read next time
RESULT_FILE_STARTS = ("# vgyro analyze summary", "# vgyro Allan coefficients", "# vgyro Allan curves")
#: options that write or print one thing per recording, refused with several
_SINGLE_FILE_OPTIONS = {
    "json": "--json",
    "csv": "--csv",
    "allan_csv": "--allan-csv",
    "kalibr": "--kalibr",
    "vins": "--vins",
    "gyro": "--gyro",
    "accel_noise_density": "--accel-noise-density",
    "accel_random_walk": "--accel-random-walk",
    "deviation": "--deviation",
    "array": "--array",
    "array_csv": "--array-csv",
}


def add_batch_options(p: argparse.ArgumentParser) -> None:
    """The further FILEs, ``--summary CSV`` and ``--report HTML``."""
    p.add_argument(
        "more_files",
        nargs="*",
        metavar="FILE",
        help="more recordings, folders of recordings or quoted glob patterns (with --summary/--report)",
    )
    p.add_argument(
        "--summary",
        metavar="SUMMARY.csv",
        help="write one CSV row per recording and gyro: coefficients with sigma, bounds, flags, the record",
    )
    p.add_argument(
        "--report",
        metavar="REPORT.html",
        help="write a self-contained HTML characterisation report (printable to A4); with several "
        "recordings, one report comparing them",
    )


def _is_pattern(name: str) -> bool:
    return any(c in name for c in "*?[") and not Path(name).exists()


def _is_folder(name: str) -> bool:
    from vgyro_gui.io.rosbag import is_bag

    return Path(name).is_dir() and not is_bag(name)


def is_batch(args: argparse.Namespace) -> bool:
    """Whether the command runs on several recordings: more than one FILE, a folder or a pattern."""
    return bool(args.more_files) or _is_folder(args.file) or _is_pattern(args.file)


def expand_inputs(names: Sequence[str]) -> list[tuple[str, str | None]]:
    """``[(source, problem)]``: each recording named, with ``problem`` None, and for a folder without
    recordings or a pattern matching nothing, the name and why (the batch reports it as an error)."""
    from vgyro_gui.io.rosbag import is_bag

    out: list[tuple[str, str | None]] = []
    for name in names:
        if _is_folder(name):
            found = sorted(
                str(p)
                for p in Path(name).iterdir()
                if not p.name.startswith(".")
                and (
                    (p.is_file() and p.suffix.lower() in RECORDING_SUFFIXES and not _is_result_file(p))
                    or (p.is_dir() and is_bag(p))
                )
            )
            what = f"no recordings in the folder (files ending {', '.join(RECORDING_SUFFIXES)})"
        elif _is_pattern(name):
            found = sorted(glob.glob(name))
            what = "the pattern matches no file"
        else:
            found, what = [name], ""
        out += [(s, None) for s in found] or [(name, f"{name}: {what}")]
    return out


def _is_result_file(path: Path) -> bool:
    """Whether ``path`` starts as one of vgyro's result CSVs (:data:`RESULT_FILE_STARTS`)."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(64)
    except OSError:
        return False  # left in: reading it as a recording says what is wrong
    return head.startswith(tuple(start.encode() for start in RESULT_FILE_STARTS))


def _check_options(args: argparse.Namespace) -> None:
    given = [
        opt for dest, opt in _SINGLE_FILE_OPTIONS.items() if getattr(args, dest, None) not in (None, False)
    ]
    if given:
        raise DataError(
            f"{', '.join(given)}: one file per recording; with several recordings use --summary and --report"
        )
    if not (args.summary or args.report):
        raise DataError("several recordings: give --summary SUMMARY.csv and/or --report REPORT.html")
    check_channels(args)


def check_channels(args: argparse.Namespace) -> None:
    """Refuse ``--channels acc`` with ``--summary`` or ``--report`` (they characterise the gyros)."""
    if (args.summary or args.report) and args.channels == "acc":
        raise DataError("--summary and --report characterise the gyros: use --channels gyro or all")


def check_outputs(args: argparse.Namespace, sources: Sequence[str]) -> None:
    """Refuse an output that is a folder, one of the recordings or a sidecar, or an existing file
    without ``--force``, before any analysis."""
    from vgyro_gui.io.outputs import check_outputs as check_paths

    check_paths({"--summary": args.summary, "--report": args.report}, force=args.force, inputs=tuple(sources))


def run_batch(args: argparse.Namespace, read_input, settings) -> int:
    """Analyse every input (module docstring) with ``settings`` (``AnalysisSettings``), each read by
    ``read_input(args, path)`` (``vgyro analyze``'s); 2 when any failed, else 0."""
    from vgyro_gui.commands.accelerometers import accelerometer_names, analyze_accelerometers
    from vgyro_gui.core.analysis import analyze_recording
    from vgyro_gui.core.characterisation import characterise
    from vgyro_gui.io.summary import error_row, summary_rows

    _check_options(args)
    inputs = expand_inputs([args.file, *args.more_files])
    check_outputs(args, [s for s, problem in inputs if problem is None])
    created = datetime.now(UTC)
    items, rows, failed = [], [], 0
    for k, (source, problem) in enumerate(inputs, 1):
        try:
            if problem is not None:
                raise DataError(problem)
            recording = read_input(args, source)
            analysis = analyze_recording(recording, settings)
            accels, skipped = analyze_accelerometers(
                recording, accelerometer_names(recording, args), settings, args
            )
            item = characterise(source, recording, analysis, accels)
        except DataError as exc:
            message = str(exc) if source in str(exc) else f"{source}: {exc}"
            sys.stderr.write(f"error: {message}\n")
            rows.append(error_row(source, message))
            failed += 1
            continue
        items.append(item)
        rows += summary_rows(item)
        a = item.analysis
        notes = len(a.notes)
        axes = "" if accels is None else f"{_count(len(accels.gyros), 'accelerometer')}, "
        sys.stderr.write(
            f"[{k}/{len(inputs)}] {source}: {_count(len(a.gyros), 'gyro')}, {axes}"
            f"{a.samples:,} samples used, {_count(notes, 'note')}\n"
        )
        for note in skipped:
            sys.stderr.write(f"note: {source}: {note}\n")
    write_outputs(args, items, rows, [s for s, _ in inputs], created)
    if failed:
        sys.stderr.write(f"warning: {failed} of {len(inputs)} inputs could not be analysed (exit status 2)\n")
    return 2 if failed else 0


def _count(n: int, what: str) -> str:
    return f"{n} {what}{'s' if n != 1 else ''}"


def write_outputs(args: argparse.Namespace, items, rows=None, sources=None, created=None) -> None:
    """Write ``--summary`` (``rows``, else those of ``items``) and ``--report`` (of ``items``); a
    ``note: wrote ...`` line on stderr for each."""
    from vgyro_gui.io.report_html import write_report
    from vgyro_gui.io.summary import summary_rows, write_summary_csv

    created = created or datetime.now(UTC)
    sources = sources if sources is not None else [i.source for i in items]
    if args.summary:
        if rows is None:
            rows = [row for item in items for row in summary_rows(item)]
        write_summary_csv(args.summary, rows, sources, created)
        sys.stderr.write(f"note: wrote {args.summary}\n")
    if args.report:
        if not items:
            sys.stderr.write(f"error: {args.report}: not written, no recording could be analysed\n")
            return
        write_report(args.report, items, args.display_units, created)
        sys.stderr.write(f"note: wrote {args.report}\n")
