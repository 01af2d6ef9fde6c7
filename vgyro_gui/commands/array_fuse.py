"""``vgyro fuse FILE --array DESC``: the whole fusion once per board axis of an array board.

The board frame is the first IMU's; every IMU's gyros are mapped into it
(:mod:`vgyro_gui.core.array`) and VG1, VG2 and the comparison at equal bandwidth run on x, y and z
in turn, with the options of a single fusion. ``--json``: ``{"array": ..., "axes": {"x": ...}}``
(:func:`vgyro_gui.io.array_results.board_fusion_to_json`); text: one section per axis;
``--output``: ``t, vg1_x, vg1_y, vg1_z, vg2_x, vg2_y, vg2_z``. ``--params`` (an analysis of the same
channels at rest) gives the terms and the correlation of each axis's gyros: on a record with turns
the noise model must come from rest, and ``--detrend none`` keeps the turns.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def add_array_option(p: argparse.ArgumentParser, what: str) -> None:
    """``--array DESC`` on ``vgyro fuse`` and ``vgyro analyze``."""
    p.add_argument(
        "--array",
        type=Path,
        metavar="DESC",
        help=f"an array board's [[imus]] (a frame description or a TOML/JSON file): {what}",
    )


def run_array(args: argparse.Namespace, given, board, options) -> int:
    """Fuse ``given`` (the recording's gyros, as ``vgyro fuse`` cut them) per axis of ``board`` (a
    ``core.array.board.Board``) with ``options`` (``FusionOptions``)."""
    from dataclasses import replace

    import numpy as np

    from vgyro_gui.commands.fusion_text import result_to_text
    from vgyro_gui.core.array.axis_map import AXES
    from vgyro_gui.core.array.fusion import fuse_board
    from vgyro_gui.io.array_results import board_fusion_to_json
    from vgyro_gui.io.recording_stream import RecordingStream
    from vgyro_gui.io.saved_noise import read_channel_noise

    noise = None
    if args.params is not None:
        noise = read_channel_noise(args.params, given.names, by_order=args.params_by_order)
    if args.output is not None:  # every axis's VG1 and VG2 are written once all are fused
        options = replace(options, keep_outputs=True)
    axes = fuse_board(given, board, options, noise, where=str(args.file))
    if args.output is not None:
        stream = RecordingStream(
            args.output,
            [f"{vg}_{axis}" for vg in ("vg1", "vg2") for axis in AXES],
            (
                f"vgyro fuse {args.file} --array {args.array}: board frame of IMU {board.imus[0].name}",
                "vg1_*, vg2_*: omega state of the conventional and the ARMA virtual gyroscope per board axis",
            ),
            given.rate_hz,
        )
        try:
            stream.write(
                given.t, np.column_stack([getattr(a.result, vg) for vg in ("vg1", "vg2") for a in axes])
            )
        except BaseException:
            stream.abort()
            raise
        stream.close()
    if args.json:
        json.dump(board_fusion_to_json(board, axes), sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    for done in axes:
        sys.stdout.write(f"== board axis {done.axis} (frame of IMU {board.imus[0].name}): ")
        sys.stdout.write(", ".join(done.channels.labels) + "\n")
        sys.stdout.write(result_to_text(done.result, args.display_units))
        sys.stdout.write(single_lowpass_line(done, args.display_units) + "\n")
    return 0


def single_lowpass_line(done, units: str) -> str:
    """One IMU at the comparison's bandwidth against VG1 and VG2, in ``units``."""
    import numpy as np

    from vgyro_gui.core.display_units import rate_scale

    scale = rate_scale(units)
    r = done.result
    stds = np.asarray(done.single_lowpass_std)
    if not np.isfinite(stds).any():
        return "one IMU at the comparison's bandwidth: not known"
    best = int(np.nanargmin(stds))
    return (
        f"one IMU at the comparison's bandwidth ({r.bandwidth_hz:.4g} Hz): "
        f"1-sigma {np.nanmin(stds) * scale:.4e} "
        f"(best, {done.channels.labels[best]}) to {np.nanmax(stds) * scale:.4e} {units}; "
        f"VG1 {r.vg1_std * scale:.4e}, VG2 {r.vg2_std * scale:.4e}"
    )
