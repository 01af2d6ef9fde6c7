"""``vgyro analyze FILE --array DESC``: the array summary beside the per-gyro analysis.

Per board axis (the first IMU's frame): the spread of N, B and K over the IMUs (min, median, max) and
the correlation between the IMUs (:mod:`vgyro_gui.core.array.summary`); in the text after the table,
in the JSON as ``array`` (:func:`vgyro_gui.io.array_results.summary_to_json`) and with
``--array-csv`` as CSV (:data:`vgyro_gui.io.array_results.SUMMARY_COLUMNS`).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from vgyro_gui.commands.array_fuse import add_array_option


def add_array_options(p: argparse.ArgumentParser) -> None:
    """``--array DESC`` and ``--array-csv SUMMARY.csv``."""
    add_array_option(p, "add the spread of N, B, K per board axis and the correlation between IMUs")
    p.add_argument("--array-csv", type=Path, metavar="SUMMARY.csv", help="write the --array summary as CSV")


def read_board(args: argparse.Namespace, recording):
    """The board of ``--array`` (None without it), read and matched with ``recording``'s gyros before
    the analysis (``--array-csv`` is checked with the command's other outputs)."""
    from vgyro_gui.errors import DataError
    from vgyro_gui.io.array_description import read_array_description

    if args.array is None:
        if args.array_csv is not None:
            raise DataError("--array-csv needs --array DESC")
        return None
    board = read_array_description(args.array)
    board.axes(tuple(recording.names), str(args.file))
    return board


@dataclass(frozen=True)
class ArraySummary:
    """The board and its per-axis summaries, as the command prints and writes them."""

    board: object
    axes: tuple

    @classmethod
    def of(cls, board, recording, result, settings) -> ArraySummary:
        from vgyro_gui.core.array.summary import board_summary

        return cls(board, board_summary(recording, board, result, settings))

    def json(self) -> dict[str, object]:
        from vgyro_gui.io.array_results import summary_to_json

        return summary_to_json(self.board, self.axes)

    def text(self, units: str = "deg/s") -> str:
        """Per axis: the gyros, each term's min / median / max (display units) and the correlations."""
        from vgyro_gui.core.display_units import coefficient_unit

        lines = [
            f"array summary ({len(self.board.imus)} IMUs, board frame of IMU {self.board.imus[0].name}):"
        ]
        for s in self.axes:
            lines.append(f"  {s.axis}: {', '.join(s.channels.labels)}")
            for sp in s.spreads:
                if sp.minimum is None:
                    lines.append(f"    {sp.term}: not identified on any IMU")
                    continue
                unit, factor = coefficient_unit(sp.term, units, sp.unit)
                lines.append(
                    f"    {sp.term}: min {sp.minimum * factor:.4g}  median {sp.median * factor:.4g}  "
                    f"max {sp.maximum * factor:.4g} {unit} ({sp.identified} of {len(sp.values)} IMUs)"
                )
            off = s.correlation[~_eye(s.correlation.shape[0])]
            lines.append(
                f"    correlation between IMUs: mean {s.mean_correlation:.3f}, "
                f"from {off.min():.3f} to {off.max():.3f}"
                if off.size
                else "    correlation between IMUs: one IMU"
            )
        return "\n".join(lines) + "\n"

    def export(self, path: Path | None) -> None:
        if path is None:
            return
        from vgyro_gui.io.array_results import write_summary_csv

        write_summary_csv(path, self.board, self.axes)
        sys.stderr.write(f"note: wrote {path}\n")


def _eye(n: int):
    import numpy as np

    return np.eye(n, dtype=bool)
