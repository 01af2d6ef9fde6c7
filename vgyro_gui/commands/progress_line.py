"""The progress of a long subcommand on stderr: ``vgyro analyze`` and ``vgyro fuse`` of an overnight record.

A 12 h record at 1 kHz (4.3e7 samples a gyro) takes minutes to read and minutes to analyse or fuse; the
user sees which stage runs and how far it is. On a terminal the line ``vgyro: analysing 42 %`` is
rewritten in place (``\\r``) whenever the whole percent changes, and cleared when the command ends, so
the notes and results that follow read as before. Anything else (a pipe, a log file, the tests) gets
nothing: a log of a hundred lines a stage would bury the notes; those runs read the stage from the
notes themselves.
"""

from __future__ import annotations

from typing import TextIO

from vgyro_gui.core.progress import ProgressCallback


class ProgressLine:
    """The one progress line of a command on ``stream`` (a terminal; silent on anything else).

    ``stage(label)`` gives the ``ProgressCallback`` of one stage (the fraction done, 0..1);
    ``close()`` clears the line (call it before writing anything else, also on an error).
    """

    def __init__(self, stream: TextIO):
        self.stream = stream
        self.shown = _is_terminal(stream)
        self._last: tuple[str, int] | None = None
        self._width = 0

    def stage(self, label: str) -> ProgressCallback | None:
        """The callback of the stage ``label`` (None when nothing is shown: the work skips its reports)."""
        if not self.shown:
            return None

        def progress(fraction: float) -> None:
            self._show(label, int(100 * min(1.0, max(0.0, fraction))))

        progress(0.0)
        return progress

    def _show(self, label: str, percent: int) -> None:
        if self._last == (label, percent):
            return
        self._last = (label, percent)
        text = f"vgyro: {label} {percent:3d} %"
        self.stream.write("\r" + text.ljust(self._width))
        self.stream.flush()
        self._width = len(text)

    def close(self) -> None:
        """Clear the line (nothing when none was shown)."""
        if self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
            self._width = 0
            self._last = None


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # a closed or bare stream
        return False
