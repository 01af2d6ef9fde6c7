"""A recording written as it is produced: ``vgyro fuse --output`` writes its rows block by block.

CSV/TSV rows go to an :class:`~vgyro_gui.io.outputs.OutputFile` as they come (a temporary file beside
a plain target, renamed into place on :meth:`RecordingStream.close`, so a run that fails or is
cancelled leaves no half file behind; a stream such as ``-`` or a FIFO written through), and memory
holds one block. An ``.npz`` (a zip of ``.npy`` arrays, whose headers give the row count) cannot be
appended to: its ``t`` and value columns go, as raw float64, to two anonymous temporary files (beside
the target, or in the temporary directory for a stream) as they come, and :meth:`close` copies them
into the archive in chunks behind their headers (memory again one block; the disk briefly holds the
data twice). The archive has the arrays ``write_recording`` gives an ``.npz`` (``t``, ``gyros``,
``names``, ``units``, ``data_type``, ``rate_hz``, ``comments``). Rows in which every gyro value is NaN
(a gap) are not written: a gap is a missing row, as in any recording; a single NaN value (one gyro
missing) is written as ``nan`` (``NaN`` in an ``.npz``).
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import IO

import numpy as np

from vgyro_gui.errors import DataError
from vgyro_gui.io.outputs import STREAM, OutputFile, output_kind
from vgyro_gui.io.readers import MISSING_NAN
from vgyro_gui.io.writer import npz_metadata, recording_delimiter, text_header, text_rows

#: bytes copied at a time from a raw column file into the archive
_COPY_CHUNK = 1 << 24


class RecordingStream:
    """Write ``t`` and named columns to ``path`` block by block.

    Parameters
    ----------
    path : str or PathLike
        ``.csv``/``.tsv`` or ``.npz``, both streamed (see the module docstring).
    names : sequence of str
        Column names after ``t``.
    comments : sequence of str
        Comment lines.
    rate_hz : float
        Nominal sample rate, Hz.
    """

    def __init__(self, path, names: Sequence[str], comments: Sequence[str], rate_hz: float) -> None:
        self.path = Path(path)
        self.names, self.comments, self.rate_hz = tuple(names), tuple(comments), float(rate_hz)
        self._delimiter = recording_delimiter(self.path)
        # NaN cells (a gyro not measured) are declared, so that the loader reads the file back
        self._meta = {"units": "deg/s", "data_type": "rate", "rate_hz": self.rate_hz, "missing": MISSING_NAN}
        self._notes = [line for comment in self.comments for line in str(comment).splitlines()]
        self._rows, self._last_t = 0, -np.inf
        self._output: OutputFile | None = None
        self._out: dict[str, IO[bytes]] | IO[str] | None = (
            None  # the raw column files (.npz), or the text stream
        )
        try:
            if self._delimiter is None:
                streamed = output_kind(self.path) == STREAM  # a directory or a socket refused first
                scratch = None if streamed else self.path.resolve().parent
                self._out = {key: tempfile.TemporaryFile(dir=scratch) for key in ("t", "gyros")}
            else:
                self._output = OutputFile(self.path, what="recording")
                self._out = self._output.stream
                header = (self._delimiter, ["t"], self.names, self._meta, self._notes)
                self._format = text_header(self._out, *header)
        except OSError as exc:
            self.abort()
            raise DataError(f"{self.path}: cannot write the recording ({exc.strerror or exc})") from None

    def write(self, t: np.ndarray, columns: np.ndarray) -> None:
        """Append rows: times ``t`` (k,) in s, increasing, and ``columns`` (k, len(names))."""
        table = np.column_stack([t, columns])
        table = table[~np.isnan(columns).all(axis=1)]
        if np.isinf(table[:, 1:]).any() or not np.isfinite(table[:, 0]).all():
            raise ValueError("a recording cannot hold infinite values or a time that is not finite")
        if table.size and (table[0, 0] <= self._last_t or np.any(np.diff(table[:, 0]) <= 0)):
            raise ValueError("t must increase strictly")
        try:
            if isinstance(self._out, dict):
                self._out["t"].write(np.ascontiguousarray(table[:, 0]).tobytes())
                self._out["gyros"].write(np.ascontiguousarray(table[:, 1:]).tobytes())
            elif self._out is not None:
                text_rows(self._out, self._format, table)
        except OSError as exc:
            self.abort()
            raise DataError(f"{self.path}: cannot write the recording ({exc.strerror or exc})") from None
        if table.size:
            self._rows += len(table)
            self._last_t = float(table[-1, 0])

    def close(self) -> Path:
        """Finish the file and put it in place."""
        try:
            if isinstance(self._out, dict):
                self._output = OutputFile(self.path, binary=True, what="recording")
                self._write_npz(self._output.stream)
            assert self._output is not None  # the text output is opened with the stream
            self._output.commit()
        except OSError as exc:
            self.abort()
            raise DataError(f"{self.path}: cannot write the recording ({exc.strerror or exc})") from None
        self._close_raw()
        return self.path

    def _write_npz(self, stream) -> None:
        """The archive, from the raw column files, on the output's ``stream``."""
        shapes = {"t": (self._rows,), "gyros": (self._rows, len(self.names))}
        small = npz_metadata(self.names, self._meta, self._notes)
        assert isinstance(self._out, dict)  # the raw column files of an .npz
        with zipfile.ZipFile(stream, "w", zipfile.ZIP_STORED, allowZip64=True) as archive:
            for key, raw in self._out.items():
                raw.seek(0)
                with archive.open(f"{key}.npy", "w", force_zip64=True) as entry:
                    header = {"descr": "<f8", "fortran_order": False, "shape": shapes[key]}
                    np.lib.format.write_array_header_2_0(entry, header)
                    shutil.copyfileobj(raw, entry, _COPY_CHUNK)
            for key, value in small.items():
                with archive.open(f"{key}.npy", "w") as entry:
                    np.lib.format.write_array(entry, value, allow_pickle=False)

    def abort(self) -> None:
        """Drop the file being written (the target is left as it was)."""
        if self._output is not None:
            self._output.discard()
        self._close_raw()

    def _close_raw(self) -> None:
        """Close (and so delete) the anonymous raw column files of an ``.npz``."""
        if isinstance(self._out, dict):
            for raw in self._out.values():
                raw.close()
