"""A recording written as it is produced: ``vgyro fuse --output`` writes its rows block by block.

CSV/TSV rows go to a temporary file beside the target as they come and the file is renamed into place
on :meth:`RecordingStream.close` (so a run that fails or is cancelled leaves no half file behind, and
memory holds one block). ``.npz`` cannot be appended to: its blocks are kept and written on close.
Rows in which every gyro value is NaN (a gap) are not written: a gap is a missing row, as in any
recording; a single NaN value (one gyro missing) is written as ``nan``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vgyro_gui.errors import DataError
from vgyro_gui.io.writer import FORMATS, text_header, text_rows, write_recording


class RecordingStream:
    """Write ``t`` and named columns to ``path`` block by block.

    Parameters
    ----------
    path : str or PathLike
        ``.csv``/``.tsv`` (streamed) or ``.npz`` (kept until :meth:`close`).
    names : sequence of str
        Column names after ``t``.
    comments : sequence of str
        Comment lines.
    rate_hz : float
        Nominal sample rate, Hz.
    """

    def __init__(self, path, names: Sequence[str], comments: Sequence[str], rate_hz: float) -> None:
        self.path = Path(path)
        suffix = self.path.suffix.lower()
        if suffix not in FORMATS:
            raise DataError(f"{self.path}: unknown recording format '{suffix}' (use {', '.join(FORMATS)})")
        self.names, self.comments, self.rate_hz = tuple(names), tuple(comments), float(rate_hz)
        self._delimiter = FORMATS[suffix]
        self._blocks: list[np.ndarray] = []
        self._temporary = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self._out = None
        if self._delimiter is not None:
            try:
                self._out = open(self._temporary, "w", encoding="utf-8", newline="\n")
            except OSError as exc:
                raise DataError(f"{self.path}: cannot write the recording ({exc.strerror or exc})") from None
            meta = {"units": "deg/s", "data_type": "rate", "rate_hz": self.rate_hz}
            self._format = text_header(
                self._out, self._delimiter, ["t"], self.names, meta, list(self.comments)
            )

    def write(self, t: np.ndarray, columns: np.ndarray) -> None:
        """Append rows: times ``t`` (k,) in s and ``columns`` (k, len(names))."""
        table = np.column_stack([t, columns])
        table = table[~np.isnan(columns).all(axis=1)]
        if self._out is None:
            self._blocks.append(table)
            return
        try:
            text_rows(self._out, self._format, table)
        except OSError as exc:
            self.abort()
            raise DataError(f"{self.path}: cannot write the recording ({exc.strerror or exc})") from None

    def close(self) -> Path:
        """Finish the file and put it in place."""
        if self._out is None:
            table = np.vstack(self._blocks) if self._blocks else np.empty((0, len(self.names) + 1))
            write_recording(
                self.path,
                table[:, 0],
                table[:, 1:],
                names=self.names,
                comments=self.comments,
                rate_hz=self.rate_hz,
                missing=True,
            )
            return self.path
        self._out.close()
        os.replace(self._temporary, self.path)
        return self.path

    def abort(self) -> None:
        """Drop the file being written (the target is left as it was)."""
        if self._out is not None:
            self._out.close()
            self._temporary.unlink(missing_ok=True)
