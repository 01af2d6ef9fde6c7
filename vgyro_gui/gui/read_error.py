"""A recording that failed to open on a bad row: the error dialog's "Skip bad rows and open".

The loader refuses a text recording at its first bad row (a cell that is not a number, a time not
after the rows before: :mod:`vgyro_gui.io.bad_rows`) with a message naming the file and the line.
:func:`offers_skip` says when that choice is worth offering: a text recording (not an ``.npz``, a
ROS bag or a session, which have no rows to skip) whose error names a line. An error naming a line
that skipping cannot cure (a header without names, binary data) gets the offer too: reading it again
with ``skip_bad_rows`` then fails with its own message, shown without the offer. A file read with
skipping lists the rows skipped (how many, the first lines with their problem) in its warnings,
which the Allan tab's notes show.
"""

from __future__ import annotations

import re
from pathlib import Path

from vgyro_gui.io.rosbag import is_bag

#: the button of the error dialog that reads the file again, skipping its bad rows
SKIP_TEXT = "Skip bad rows and open"
#: what it does, as its tooltip
SKIP_TIP = (
    "Read the file again without the rows that do not read; they become missing samples and the "
    "Allan tab's notes list them"
)
#: files with no rows to skip (their errors never name a data line)
_NO_ROWS = (".npz", ".vgyro")
_NAMES_A_LINE = re.compile(r" line \d+")


def offers_skip(path: str | Path, message: str) -> bool:
    """Whether the error ``message`` of opening ``path`` should offer to skip the bad rows: a text
    recording whose error names a line (module docstring)."""
    return (
        Path(path).suffix.lower() not in _NO_ROWS
        and not is_bag(path)
        and _NAMES_A_LINE.search(message) is not None
    )
