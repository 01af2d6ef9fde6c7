"""The options ``vgyro analyze`` and ``vgyro fuse`` share about gaps, spikes and the clock."""

from __future__ import annotations

import argparse


def add_data_quality_options(p: argparse.ArgumentParser) -> None:
    """``--segment {all,longest}``, ``--despike``, ``--time-unit {s,ms,us}``."""
    p.add_argument(
        "--segment",
        choices=("all", "longest"),
        default="all",
        help="all: every sample, gaps skipped as missing samples (default); "
        "longest: only the longest gap-free segment",
    )
    p.add_argument(
        "--despike",
        action="store_true",
        help="remove the spikes found (always reported) as missing samples of their gyro",
    )
    p.add_argument(
        "--time-unit",
        choices=("s", "ms", "us"),
        help="unit of the file's t column (default: seconds)",
    )
