"""The array board a recording came with: the ``[[imus]]`` of the frame description it was read
with (``acquisition.frame_spec``), named by its format ``"spec:NAME"`` (a live source's
``LiveSource.format_name``, a recorded file's sidecar ``wire_format``) and found among the
descriptions shipped with vgyro by that name. A description the user loads by hand is read by the
Allan tab itself (``io.array_description``). No Qt here.
"""

from __future__ import annotations

from vgyro_gui.acquisition.frame_spec import load_frame_spec, shipped_descriptions
from vgyro_gui.core.array.board import Board
from vgyro_gui.errors import DataError
from vgyro_gui.workspace.markers import vgyro_sidecar

#: the prefix of a frame description's format name (``protocol_spec``)
SPEC_PREFIX = "spec:"


def board_of_format(format_name: str | None) -> tuple[Board | None, str]:
    """``(board, where from)`` of a format name ``"spec:NAME"`` whose shipped description has
    ``[[imus]]``; ``(None, "")`` otherwise (a built-in format, a description not shipped)."""
    if not format_name or not format_name.startswith(SPEC_PREFIX):
        return None, ""
    name = format_name[len(SPEC_PREFIX) :]
    for path in shipped_descriptions():
        try:
            spec = load_frame_spec(path)
        except DataError:  # a broken shipped description is the Acquisition tab's to report
            continue
        if spec.name == name and spec.imus is not None:
            return spec.imus, f"the frame description {path.name}"
    return None, ""


def board_of_recording(recording) -> tuple[Board | None, str]:
    """The board of a recorded file's frame description (its sidecar's ``wire_format``), if any."""
    document, _path, _note = vgyro_sidecar(recording)
    wire_format = None if document is None else document.get("wire_format")
    return board_of_format(wire_format if isinstance(wire_format, str) else None)
