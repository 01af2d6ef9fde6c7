"""Which IMUs of an array board the Fusion tab fuses: those whose three gyros are all ticked in the
channel picker (grouped by IMU, :func:`~vgyro_gui.gui.widgets.channel_picker.board_groups`).

The board frame is the first IMU's (``core.array``): with IMU 1 unticked it is the first IMU fused.
"""

from __future__ import annotations

from collections.abc import Sequence

from vgyro_gui.core.array.board import Board


def board_of(board: Board | None, names: Sequence[str]) -> Board | None:
    """``board`` when every one of its gyro channels is among ``names`` (the recording's), else None
    (the recording is not of this board: its gyros are fused as they are)."""
    if board is None:
        return None
    offered = set(names)
    return board if all(c in offered for imu in board.imus for c in imu.gyros) else None


def ticked_imus(board: Board, names: Sequence[str], selected: Sequence[int]) -> Board:
    """The IMUs of ``board`` whose three gyros are all among the ``selected`` indices of ``names``."""
    ticked = {names[i] for i in selected}
    imus = tuple(imu for imu in board.imus if all(c in ticked for c in imu.gyros))
    return Board(imus, board.source)
