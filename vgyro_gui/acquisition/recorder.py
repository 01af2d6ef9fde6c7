"""The crash-safe recorder: an append-only CSV and a JSON sidecar, written by their own thread.

``FILE`` gets comment lines, the header ``t,host_t,seq,gyro1..gyroN`` (a frame description's gyro
names instead, then its other channels, ``acc*``, ``temp*``, ``mag*``) and one row per frame:

- ``t``: s since the first frame, from the reader's time base (its counter over the nominal rate, or
  the device's own time stamps, reconciled with host time: :mod:`vgyro_gui.acquisition.time_base`);
  strictly increasing, so a gap in the data shows as a jump;
- ``host_t``: monotonic host time of arrival, s since the first frame's;
- ``seq``: the unwrapped sequence number;
- ``gyro1``.. : rates in ``units``; a rate that is not finite or beyond the loaders' limit
  (:data:`vgyro_gui.io.readers.MAX_RATE_DEG_S`) is
  written as ``nan`` (the header declares ``missing: nan``, so the file loads) and counted in the
  sidecar's ``invalid_values`` (per channel); a frame with no valid rate at all is left out (counted
  in ``counters.invalid_frames``);
- the other channels, if any: acc in m/s^2, temp in degC, mag in uT.

``FILE.json`` (port settings, wire format, start time, units, gaps, counters, operator markers) is
rewritten atomically (:func:`vgyro_gui.io.outputs.replace_text`: a temporary file, then ``os.replace``;
in place on a full disk, where the temporary file finds no room). Both are flushed and fsync'ed every
:data:`SYNC_INTERVAL_S`, so a recorder killed with ``kill -9`` loses at most about the last second and
leaves a file that :func:`vgyro_gui.io.loader.load_recording` reads (it drops a partial last line).
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import threading
import time
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.ring_buffer import FrameBlock
from vgyro_gui.errors import DataError
from vgyro_gui.io.channel_names import check_gyro_names, column_name_problem, repeated_name
from vgyro_gui.io.loader import SIDECAR_MARKER, sidecar_path
from vgyro_gui.io.outputs import check_recording_target, replace_text
from vgyro_gui.io.readers import MAX_RATE_DEG_S, MISSING_NAN

#: the CSV and the sidecar reach the disk at least this often, s
SYNC_INTERVAL_S = 0.5
_STOP = object()


class Recorder:
    """Writes frames to ``path`` from a thread of its own; :meth:`submit` only queues them.

    Parameters
    ----------
    path : path-like
        The CSV to create. Its sidecar is ``path + ".json"``.
    n_gyros : int
        Rates per frame.
    rate_hz : float
        Nominal frame rate, Hz: ``t = (seq - first seq) / rate_hz`` without device time stamps.
    fmt_name : str
        Wire format ("ascii", "binary"), for the sidecar.
    port_settings : PortSettings or mapping
        How the port was opened, for the sidecar.
    units : str
        Units of the rates as recorded.
    force : bool
        Replace an existing ``path``; without it, an existing file raises :class:`DataError`.
    port : str, optional
        The port's path, for the sidecar.
    gyro_names : sequence of str, optional
        The gyro columns' names (a frame description's); default ``gyro1`` .. ``gyroN``.
    aux_names : sequence of str
        Other channels (names starting ``acc``, ``temp``, ``mag``), written after the gyros from each
        block's ``aux``: acc in m/s^2, temp in degC, mag in uT.

    Notes
    -----
    ``submit``, ``mark`` and ``update_counters`` are safe from any thread and never block; they are
    applied in order by the writer thread. A write error (disk full...) stops the writing and is
    raised by :meth:`close` and reported by :attr:`error`.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        n_gyros: int,
        rate_hz: float,
        fmt_name: str,
        port_settings: PortSettings | Mapping[str, Any],
        units: str = "deg/s",
        force: bool = False,
        port: str | None = None,
        gyro_names: Sequence[str] | None = None,
        aux_names: Sequence[str] = (),
    ) -> None:
        if n_gyros < 1 or not rate_hz > 0:
            raise DataError(f"{path}: a recording needs n_gyros >= 1 and rate_hz > 0")
        names = _channel_names(path, n_gyros, gyro_names, aux_names)
        self.aux_names = tuple(aux_names)
        self.path = check_recording_target(path, force=force)
        self.sidecar = Path(os.path.realpath(check_recording_target(sidecar_path(self.path), force=True)))
        self.n_gyros = int(n_gyros)
        self.rate_hz = float(rate_hz)
        settings = port_settings.to_dict() if isinstance(port_settings, PortSettings) else dict(port_settings)
        if not force and self.sidecar.exists():
            raise DataError(f"{self.sidecar}: file already exists (use --force to overwrite it)")
        try:
            self._file: TextIO = open(self.path, "w" if force else "x", encoding="utf-8", newline="\n")
        except FileExistsError:
            raise DataError(f"{self.path}: file already exists (use --force to overwrite it)") from None
        except OSError as exc:
            raise DataError(f"{self.path}: cannot create the recording: {exc.strerror or exc}") from None
        self._row_format = "%.9f,%.6f,%d" + ",%.9g" * (self.n_gyros + len(self.aux_names)) + "\n"
        self._meta: dict[str, Any] = {
            SIDECAR_MARKER: 1,
            "file": self.path.name,
            "data_type": "rate",
            "units": units,
            "rate_hz": self.rate_hz,
            "n_gyros": self.n_gyros,
            "columns": ["t", "host_t", "seq", *names],
            "wire_format": fmt_name,
            "port": port,
            "port_settings": settings,
            "seq": "unwrapped",
            "time_source": None,
            "start_time": None,
            "created": _now_iso(),
            "complete": False,
            "seconds": 0.0,
            "gaps": [],
            "markers": [],
            "counters": {"frames": 0, "dropped": 0, "rejected": 0, "invalid_frames": 0},
            "invalid_values": {name: 0 for name in names[: self.n_gyros]},
        }
        if self.aux_names:
            self._meta["aux_columns"] = list(self.aux_names)
            self._meta["aux_units"] = dict(AUX_UNITS)
        self._file.write(f"# vgyro recording; metadata in {self.sidecar.name}\n")
        self._file.write(f"# units: {units}\n# data: rate\n# missing: {MISSING_NAN}\n")
        self._file.write(",".join(self._meta["columns"]) + "\n")
        self._first: tuple[int, float, float | None, float] | None = None  # seq, host_t, device_t, t
        self._last: tuple[int, float, float] | None = None  # seq, t, host_t (relative)
        self._host_rate = (0, 0.0)  # rows after a gap-free step, host seconds those steps took
        self._queue: queue.SimpleQueue[Any] = queue.SimpleQueue()
        self._error: OSError | DataError | None = None  # the CSV's write error, or the sidecar's
        self._closed = False
        try:
            self._sync()
        except (OSError, DataError) as exc:  # e.g. the disk is full: no empty or half-open file is left
            with contextlib.suppress(OSError):  # closing flushes the same unwritable buffer
                self._file.close()
            self.path.unlink(missing_ok=True)  # the sidecar's temporary file went with its failure
            raise DataError(f"{self.path}: cannot write the recording: {_reason(exc)}") from None
        self._thread = threading.Thread(target=self._run, name=f"recorder {self.path.name}", daemon=True)
        self._thread.start()

    # -- called from any thread -------------------------------------------------------------------

    def submit(self, block: FrameBlock) -> None:
        """Queue a block of frames for writing (cheap: usable as a reader's ``on_frames``)."""
        self._queue.put(block)

    def mark(self, label: str) -> None:
        """Add an operator marker at the current time (stored in the sidecar with ``t`` and wall time)."""
        self._queue.put(("mark", str(label), time.monotonic(), _now_iso()))

    def update_counters(self, **counts: int) -> None:
        """Store the reader's counters (parse_errors, checksum_errors, reconnects...) in the sidecar."""
        self._queue.put(("counters", counts))

    @property
    def frames(self) -> int:
        """Rows written so far."""
        return int(self._meta["counters"]["frames"])

    @property
    def dropped(self) -> int:
        """Sequence numbers between the first and the last row that never arrived."""
        return int(self._meta["counters"]["dropped"])

    @property
    def seconds(self) -> float:
        """``t`` of the last row written, s."""
        return float(self._meta["seconds"])

    @property
    def time_source(self) -> str | None:
        """Where ``t`` comes from: "sequence", "device" (the frames' own clock), or None before a frame."""
        return self._meta["time_source"]

    @property
    def measured_rate_hz(self) -> float | None:
        """Frames per second of host time over the gap-free stretches, or None before 1 s of them.

        The host time of a frame is when its read returned (to about ``READ_TIMEOUT_S``), so over
        1 s or more it measures the device's rate to about 5 %.
        """
        frames, span = self._host_rate
        return frames / span if span >= 1.0 else None

    @property
    def error(self) -> OSError | DataError | None:
        """The write error that stopped the recording, if any."""
        return self._error

    def close(self, complete: bool = True, note: str | None = None) -> None:
        """Write what is queued, fsync both files and stop the thread.

        Parameters
        ----------
        complete : bool
            Whether the recording holds what was asked for: the sidecar's ``complete`` (False when it
            stopped early: the device fell silent, a signal, a full disk).
        note : str, optional
            Why it stopped early, stored as the sidecar's ``note``. A recording with no frame is always
            incomplete, with a note saying so.

        Raises
        ------
        DataError
            After a write error (disk full...), naming the file, the error and the counters; every row
            written before it stays in the file.
        """
        if self._closed:
            return
        self._closed = True
        self._queue.put(_STOP)
        self._thread.join()
        if self.frames == 0:
            complete, note = False, note or "no frame was recorded: the file holds its header only"
        self._meta["complete"] = bool(complete and self._error is None)
        if note is not None:
            self._meta["note"] = note
        if self._error is not None:
            self._meta["note"] = f"recording stopped: {_reason(self._error)}"
            with contextlib.suppress(DataError):  # the CSV cannot take more; the small sidecar may
                self._write_sidecar()
        else:
            self._guarded(self._sync)
        with contextlib.suppress(OSError):  # a full disk: what reached it stays, the rest is lost
            self._file.close()
        if self._error is not None:
            counters = self._meta["counters"]
            raise DataError(
                f"{self.path}: recording stopped: {_reason(self._error)} "
                f"({self._trim_to_whole_rows()} frames in the file, of {counters['frames']} received up to "
                f"t = {self.seconds:.2f} s; {counters['dropped']} dropped)"
            )

    def _trim_to_whole_rows(self) -> int:
        """Cut a row the write error left half-written, and count the whole data rows in the file.

        A row cut after a digit still parses, as a wrong number: truncating the file at its last newline
        (which frees space, so it works on a full disk) leaves only the rows that reached it whole.
        """
        lines, end = 0, 0
        with contextlib.suppress(OSError), open(self.path, "r+b") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                if b"\n" in block:
                    end = stream.tell() - len(block) + block.rindex(b"\n") + 1
                lines += block.count(b"\n")
            stream.truncate(end)
        return max(0, lines - _HEADER_LINES)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    # -- the writer thread ----------------------------------------------------------------------------

    def _run(self) -> None:
        next_sync = time.monotonic() + SYNC_INTERVAL_S
        while True:
            try:
                item = self._queue.get(timeout=max(0.0, next_sync - time.monotonic()))
            except queue.Empty:
                item = None
            if item is _STOP:
                return
            if item is not None and self._error is None:
                self._guarded(self._apply, item)
            if time.monotonic() >= next_sync:
                if self._error is None:
                    self._guarded(self._sync)
                next_sync = time.monotonic() + SYNC_INTERVAL_S

    def _guarded(self, func: Any, *args: Any) -> None:
        try:
            func(*args)
        except (OSError, DataError) as exc:
            self._error = exc

    def _apply(self, item: Any) -> None:
        if isinstance(item, FrameBlock):
            self._write_block(item)
        elif item[0] == "mark":
            _, label, host_now, wall = item
            first_host = self._first[1] if self._first else host_now
            t = self._last[1] if self._last else 0.0
            self._meta["markers"].append(
                {"label": label, "t": t, "host_t": host_now - first_host, "time": wall}
            )
        else:
            self._meta["counters"].update(item[1])

    def _write_block(self, block: FrameBlock) -> None:
        if len(block) == 0:
            return
        block = self._valid_rates(block)
        if len(block) == 0:
            return
        if self._first is None:
            device_t0 = None if block.device_t is None else float(block.device_t[0])
            t0 = 0.0 if block.t is None else float(block.t[0])
            self._first = (int(block.seq[0]), float(block.host_t[0]), device_t0, t0)
            self._meta["time_source"] = "sequence" if device_t0 is None else "device"
            lag = time.monotonic() - self._first[1]
            self._meta["start_time"] = _now_iso(time.time() - lag)
        seq0, host0, device_t0, t0 = self._first
        if block.t is not None:
            t = np.asarray(block.t, dtype=float) - t0
        elif device_t0 is None or block.device_t is None:
            t = (block.seq - seq0) / self.rate_hz
        else:
            t = np.asarray(block.device_t, dtype=float) - device_t0
        host_t = np.asarray(block.host_t, dtype=float) - host0
        keep = _strictly_after(block.seq, t, self._last)
        counters = self._meta["counters"]
        counters["rejected"] += int(len(block) - np.count_nonzero(keep))
        seq, t, host_t, rates = block.seq[keep], t[keep], host_t[keep], block.rates[keep]
        if self.aux_names:
            rates = np.hstack([rates, _aux_of(block, len(self.aux_names))[keep]])
        if len(seq) == 0:
            return
        before = self._last or (int(seq[0]) - 1, float(t[0]), float(host_t[0]))
        prev_seq, prev_t, prev_host = (
            np.concatenate([[b], a[:-1]]) for b, a in zip(before, (seq, t, host_t))
        )
        missing = seq - prev_seq - 1
        counters["dropped"] += int(np.sum(missing))
        # gaps worth listing: the port's interruptions, and a second or more of frames missing
        long_gap = missing >= self.rate_hz
        if block.gap_before is not None and self._last is not None:
            long_gap[0] = True
        for i in np.flatnonzero(long_gap):
            reason = block.gap_before.reason if i == 0 and block.gap_before is not None else "lost"
            self._meta["gaps"].append(
                {
                    "t_before": float(prev_t[i]),
                    "t_after": float(t[i]),
                    "host_t_before": float(prev_host[i]),
                    "host_t_after": float(host_t[i]),
                    "seq_before": int(prev_seq[i]),
                    "seq_after": int(seq[i]),
                    "missing": int(missing[i]),
                    "reconnect": reason == "reconnect",
                    "reason": reason,
                }
            )
        self._file.writelines(  # from Python numbers: a quarter faster than numpy's scalars
            self._row_format % (ti, hi, si, *ri)
            for ti, hi, si, ri in zip(t.tolist(), host_t.tolist(), seq.tolist(), rates.tolist())
        )
        # the rate by the host clock, from steps of at most 1 s between rows (no gap, no silence),
        # after the first half second (frames queued while the port was closed come in a burst)
        steps = host_t - prev_host
        usable = (steps >= 0) & (steps <= 1.0) & (missing == 0) & (host_t >= 0.5)
        frames, span = self._host_rate
        self._host_rate = (frames + int(np.count_nonzero(usable)), span + float(np.sum(steps[usable])))
        counters["frames"] += len(seq)
        self._last = (int(seq[-1]), float(t[-1]), float(host_t[-1]))
        self._meta["seconds"] = float(t[-1])

    def _valid_rates(self, block: FrameBlock) -> FrameBlock:
        """``block`` with its invalid rates (not finite, beyond :data:`MAX_RATE_DEG_S`) made NaN and
        counted; frames with no valid rate left out (counted)."""
        rates = np.asarray(block.rates, dtype=float)
        bad = ~(np.abs(rates) <= MAX_RATE_DEG_S)  # NaN compares false: it is bad too
        if not bad.any():
            return block
        invalid = self._meta["invalid_values"]
        for name, count in zip(list(invalid), bad.sum(axis=0)):
            invalid[name] += int(count)
        empty = bad.all(axis=1)
        self._meta["counters"]["invalid_frames"] += int(empty.sum())
        rates = np.where(bad, np.nan, rates)
        cleaned = FrameBlock(
            block.host_t, block.seq, rates, block.device_t, block.gap_before, block.aux, block.t
        )  # fmt: skip
        return cleaned.select(~empty) if empty.any() else cleaned

    def _sync(self) -> None:
        """Flush and fsync the CSV, then replace the sidecar atomically."""
        self._file.flush()
        os.fsync(self._file.fileno())
        self._write_sidecar()

    def _write_sidecar(self) -> None:
        """Replace the sidecar atomically; on a full disk, where a temporary file finds no room,
        rewrite it in place (its own blocks are room enough): :func:`~vgyro_gui.io.outputs.replace_text`."""
        replace_text(
            self.sidecar, json.dumps(self._meta, indent=1) + "\n", what="sidecar", in_place_when_full=True
        )


#: lines before the first data row: the comment lines (origin, units, data type, missing), the names
_HEADER_LINES = 5
#: units of the other channels as recorded, by column-name prefix
AUX_UNITS = {"acc": "m/s^2", "temp": "degC", "mag": "uT"}


def _reason(exc: OSError | DataError) -> str:
    """Why a write failed, for messages: the system's words for the CSV's error, the sidecar's line."""
    return (exc.strerror if isinstance(exc, OSError) else None) or str(exc)


def _channel_names(
    path: str | os.PathLike[str], n_gyros: int, gyro_names: Sequence[str] | None, aux_names: Sequence[str]
) -> list[str]:
    """The channel columns: gyros then the other channels (DataError if they clash or are misnamed)."""
    gyros = [f"gyro{i + 1}" for i in range(n_gyros)] if gyro_names is None else list(gyro_names)
    names = [*gyros, *aux_names]
    if len(gyros) != n_gyros:
        raise DataError(f"{path}: {len(gyros)} gyro names for {n_gyros} gyros")
    check_gyro_names(gyros, str(path))
    for name in aux_names:
        if (problem := column_name_problem(name)) is not None:
            raise DataError(f"{path}: channel {name!r}: {problem}")
        if not name.startswith(tuple(AUX_UNITS)):
            raise DataError(
                f"{path}: channel {name!r}: the other channels' names start with acc, temp or mag"
            )
    if (again := repeated_name(names)) is not None:
        raise DataError(
            f"{path}: the channel name {again!r} repeats another (names are compared ignoring case)"
        )
    return names


def _aux_of(block: FrameBlock, width: int) -> np.ndarray:
    """The block's other channels (NaN where a block carries none)."""
    if block.aux is None or block.aux.shape[1:] != (width,):
        return np.full((len(block), width), np.nan)
    return np.asarray(block.aux, dtype=float)


def _strictly_after(seq: np.ndarray, t: np.ndarray, last: tuple[int, float, float] | None) -> np.ndarray:
    """Mask of the frames whose seq and t both exceed every earlier kept frame's (no reordering)."""
    keep = np.ones(len(seq), dtype=bool)
    last_seq, last_t = (last[0], last[1]) if last else (None, None)
    for i in range(len(seq)):
        if last_seq is not None and (seq[i] <= last_seq or t[i] <= last_t):
            keep[i] = False
        else:
            last_seq, last_t = int(seq[i]), float(t[i])
    return keep


def _now_iso(timestamp: float | None = None) -> str:
    """Local wall time with its UTC offset, ISO 8601 to the millisecond."""
    moment = datetime.fromtimestamp(time.time() if timestamp is None else timestamp, tz=UTC)
    return moment.astimezone().isoformat(timespec="milliseconds")
