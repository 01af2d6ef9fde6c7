"""The options ``vgyro analyze`` and ``vgyro fuse`` share about gaps, spikes, the clock and the columns."""

from __future__ import annotations

import argparse

#: ``--time-unit``'s choices: the keys of ``vgyro_gui.io.clock.TIME_UNITS`` (not imported: NumPy would
#: slow down ``--help``; a test checks they agree)
TIME_UNIT_CHOICES = ("s", "ms", "us", "ns")


def add_data_quality_options(p: argparse.ArgumentParser) -> None:
    """``--segment {all,longest,static}``, ``--despike``, ``--time-unit {s,ms,us,ns}``, ``--time-column``,
    ``--gyro-columns``, ``--skip-bad-rows``."""
    p.add_argument(
        "--segment",
        choices=("all", "longest", "static"),
        default="all",
        help="all: every sample, gaps skipped as missing samples (default); "
        "longest: only the longest gap-free segment; "
        "static: only the stretches at rest (the motion found left out as gaps, each stretch's mean removed)",
    )
    p.add_argument(
        "--despike",
        action="store_true",
        help="remove the spikes found (always reported) as missing samples of their gyro",
    )
    p.add_argument(
        "--time-unit",
        choices=TIME_UNIT_CHOICES,
        help="unit of the file's time column (default: as its name says, e.g. 'timestamp [ns]', else s)",
    )
    p.add_argument(
        "--time-column",
        metavar="NAME",
        help="the time column (default: t, else a column named time, timestamp, ...; 'none': no time)",
    )
    p.add_argument(
        "--gyro-columns",
        metavar="A,B,...",
        type=_names,
        help="the gyro columns, in this order (default: every column that is not time, a counter, "
        "an acc/temp/mag channel or a magnitude)",
    )
    p.add_argument(
        "--skip-bad-rows",
        action="store_true",
        help="skip rows that do not parse, hold NaN/inf or a time not after the rows before, and list "
        "them (count and first lines), instead of refusing the file",
    )


def _names(text: str) -> list[str]:
    """``--gyro-columns a,b,c`` as names (an empty name is refused)."""
    names = [name.strip() for name in text.split(",")]
    if not all(names):
        raise argparse.ArgumentTypeError(f"{text!r}: expected column names separated by commas")
    return names


def reading_options(args: argparse.Namespace) -> dict:
    """The keywords of :func:`~vgyro_gui.io.sources.open_recording` these options set."""
    return {
        "time_unit": args.time_unit,
        "time_column": args.time_column,
        "gyro_columns": args.gyro_columns,
        "skip_bad_rows": args.skip_bad_rows,
    }
