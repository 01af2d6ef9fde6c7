"""The array documents: ``vgyro fuse --array --json`` (``array``, ``axes``) and the array summary of
``vgyro analyze --array`` (JSON ``array``, CSV).

Per board axis, the fusion document is exactly a single fusion's (:func:`~.results.fusion_to_json`:
its ``single`` lists the axis's gyros as fused, ``"-gyro2_y"`` for a negated channel) plus
``single_lowpass`` (each IMU's axis through the comparison's low-pass, 1-sigma deg/s: one IMU at the
fused outputs' bandwidth) and ``imus`` (the IMU names, in the order of ``single``).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from vgyro_gui.core.array.board import Board
from vgyro_gui.io.outputs import write_output
from vgyro_gui.io.results import fusion_to_json, numbers

#: the columns of the array summary CSV
SUMMARY_COLUMNS = ("axis", "imu", "gyro", "term", "value", "unit", "minimum", "median", "maximum")


def board_fusion_to_json(board: Board, axes) -> dict[str, object]:
    """``{"array": the board, "axes": {"x": ..., "y": ..., "z": ...}}`` of :func:`fuse_board`'s result."""
    out = {}
    for done in axes:
        document = fusion_to_json(done.result)
        document["single_lowpass"] = [
            {"name": n, "std": s} for n, s in zip(done.channels.labels, numbers(done.single_lowpass_std))
        ]
        document["imus"] = [imu.name for imu in board.imus]
        out[done.axis] = document
    return {"array": board.to_dict(), "axes": out}


def summary_to_json(board: Board, summaries) -> dict[str, object]:
    """The ``array`` key of ``vgyro analyze --array --json``: the board, then per axis the gyros, the
    spread of each term (values per IMU, min, median, max; customary units) and the correlation."""
    axes = {}
    for s in summaries:
        axes[s.axis] = {
            "gyros": list(s.channels.labels),
            "terms": {
                sp.term: {
                    "unit": sp.unit,
                    "values": list(sp.values),
                    "min": sp.minimum,
                    "median": sp.median,
                    "max": sp.maximum,
                    "identified": sp.identified,
                }
                for sp in s.spreads
            },
            "correlation": [numbers(row) for row in s.correlation],
            "mean_correlation": numbers([s.mean_correlation])[0],
        }
    return {**board.to_dict(), "axes": axes}


def write_summary_csv(path: str | Path, board: Board, summaries) -> Path:
    """The summary as CSV, one row per axis, IMU and term (:data:`SUMMARY_COLUMNS`; the spread repeated
    on each row of its axis and term; empty cells where not identified)."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(SUMMARY_COLUMNS)
    for s in summaries:
        for sp in s.spreads:
            for imu, gyro, value in zip(board.imus, s.channels.labels, sp.values):
                spread = (_cell(sp.minimum), _cell(sp.median), _cell(sp.maximum))
                writer.writerow([s.axis, imu.name, gyro, sp.term, _cell(value), sp.unit, *spread])
    return write_output(path, lambda stream: stream.write(text.getvalue()), what="array summary")


def _cell(value: float | None) -> str:
    return "" if value is None else repr(float(value))
