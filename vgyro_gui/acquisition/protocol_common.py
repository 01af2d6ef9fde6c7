"""Parts shared by the wire formats: the frame, the parser counters and the sequence counter.

Import these from :mod:`vgyro_gui.acquisition.protocol`, the public front door.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import NamedTuple

import numpy as np

from vgyro_gui.io.gaps import counter_slot

#: factors that convert a device's rate units to deg/s
RATE_UNITS: dict[str, float] = {"deg/s": 1.0, "rad/s": 180.0 / math.pi, "deg/h": 1.0 / 3600.0}


class Frame(NamedTuple):
    """One sample of the array as it came over the wire.

    Attributes
    ----------
    seq : int
        The device's sequence counter (it wraps, see :class:`SequenceCounter`).
    rates : tuple of float
        One angular rate per gyro, in deg/s (already converted from the device's units).
    device_t : float or None
        The device's own timestamp in s, when the format carries one (unwrapped: it keeps counting
        past the device clock's wrap-around).
    aux : tuple of float
        The other channels a frame description names (acc in m/s^2, temp in degC, mag in uT), in
        frame order; empty for the built-in formats.
    """

    seq: int
    rates: tuple[float, ...]
    device_t: float | None = None
    aux: tuple[float, ...] = ()


@dataclass(frozen=True)
class ParserStats:
    """A snapshot of a parser's counters since it was made.

    Attributes
    ----------
    frames : int
        Frames returned by ``feed``.
    parse_errors : int
        ASCII: lines that are not a frame. Binary: runs of bytes skipped to find the next sync word
        (a run that starts at a failed checksum is not counted again).
    checksum_errors : int
        Frames whose checksum (ASCII ``*hh``) or CRC-16 (binary) did not match.
    bytes_discarded : int
        Bytes consumed that were not part of a returned frame (junk, bad frames, blank lines).
    dropped : int
        Frames missing from gaps in the sequence counter (see :class:`SequenceCounter`).
    restarts : int
        Sequence counter restarts (a step backwards or a jump ahead of more than ``max_gap``).
    duplicates : int
        Frames that repeated the previous sequence number.
    """

    frames: int = 0
    parse_errors: int = 0
    checksum_errors: int = 0
    bytes_discarded: int = 0
    dropped: int = 0
    restarts: int = 0
    duplicates: int = 0

    def as_dict(self) -> dict[str, int]:
        """The counters as a plain dict (for JSON)."""
        return asdict(self)


class SequenceCounter:
    """Counts the frames missing from gaps in a device's wrapping sequence counter.

    The rule is :func:`vgyro_gui.io.gaps.counter_slots` (the loaders' too), with
    ``d = (seq - previous_seq) mod modulus``:

    - ``d == 1``: the next frame;
    - ``1 < d <= max_gap + 1``: ``d - 1`` frames are missing (counted in :attr:`dropped`);
    - ``d == 0``: a duplicate (counted in :attr:`duplicates`, nothing missing);
    - otherwise (the counter stepped backwards, or jumped ahead by more than ``max_gap`` frames): the
      device restarted. Nothing is counted as missing (a backwards step of 500 is a restart, not
      65035 drops); counting resumes from ``seq``.

    Parameters
    ----------
    modulus : int
        The counter wraps from ``modulus - 1`` to 0 (65536 for a uint16 counter).
    max_gap : int or None
        The longest run of missing frames taken as a gap rather than a restart. Default
        ``min(4096, modulus // 2)``: 41 s at 100 Hz.

    Attributes
    ----------
    frames, dropped, restarts, duplicates : int
        Counters since the first frame.
    index : int
        Unwrapped slot of the last frame, 0 for the first: a gap of k missing frames advances it by
        k + 1, a restart by 1, a duplicate by 0. ``index / rate_hz`` is the nominal time in s.
    last_seq : int or None
        The last sequence number seen.
    """

    __slots__ = ("modulus", "max_gap", "frames", "dropped", "restarts", "duplicates", "index", "last_seq")

    def __init__(self, modulus: int = 65536, max_gap: int | None = None) -> None:
        if modulus < 2:
            raise ValueError(f"sequence modulus must be at least 2, not {modulus}")
        self.modulus = modulus
        self.max_gap = min(4096, modulus // 2) if max_gap is None else max_gap
        if not 0 <= self.max_gap < modulus - 1:
            raise ValueError(f"max_gap must be in [0, {modulus - 2}], not {self.max_gap}")
        self.frames = 0
        self.dropped = 0
        self.restarts = 0
        self.duplicates = 0
        self.index = -1
        self.last_seq: int | None = None

    def update(self, seq: int) -> int:
        """Account for the frame with sequence number ``seq``; returns the frames missing before it."""
        self.frames += 1
        last = self.last_seq
        self.last_seq = seq
        if last is None:
            self.index = 0
            return 0
        slots = counter_slot((seq - last) % self.modulus, self.max_gap)
        if slots == 0:
            self.duplicates += 1
        elif slots < 0:
            self.restarts += 1
            self.index += 1
        else:
            self.index += slots
            self.dropped += slots - 1
        return max(0, slots - 1)

    def update_many(self, seqs: Iterable[int]) -> int:
        """:meth:`update` for each of ``seqs`` in turn; returns the total missing.

        A run that steps by exactly 1 throughout (the usual case) is counted at once.
        """
        seqs = list(seqs)
        if len(seqs) > 8 and self.last_seq is not None:
            steps = np.mod(np.diff(np.asarray([self.last_seq, *seqs], dtype=np.int64)), self.modulus)
            if bool(np.all(steps == 1)):
                self.frames += len(seqs)
                self.index += len(seqs)
                self.last_seq = seqs[-1]
                return 0
        return sum(self.update(seq) for seq in seqs)


class TickUnwrapper:
    """Unwraps a device clock that counts ticks modulo ``wrap``: each step is ``(ticks - last) mod wrap``.

    The first value is taken as is. A silence longer than one wrap period cannot be seen in the ticks
    (the host time can: see the reader); it shortens the unwrapped time by whole periods.

    Parameters
    ----------
    wrap : int or None
        The clock goes from ``wrap - 1`` to 0; None: it never wraps (values are used as they come).
    """

    __slots__ = ("wrap", "last", "total")

    def __init__(self, wrap: int | None) -> None:
        self.wrap = wrap
        self.last: int | None = None
        self.total = 0

    def unwrap_many(self, ticks: np.ndarray) -> np.ndarray:
        """:meth:`unwrap` of each of ``ticks`` (int64) in turn, at once."""
        if self.wrap is None or len(ticks) == 0:
            return ticks
        start = ticks[0] if self.last is None else self.last
        steps = np.diff(ticks, prepend=start) % self.wrap
        out = (ticks[0] if self.last is None else self.total) + np.cumsum(steps)
        self.last, self.total = int(ticks[-1]), int(out[-1])
        return out

    def unwrap(self, ticks: int) -> int:
        """The unwrapped tick count of the next value ``ticks``."""
        if self.wrap is None:
            return ticks
        if self.last is None:
            self.total = ticks
        else:
            self.total += (ticks - self.last) % self.wrap
        self.last = ticks
        return self.total


class Parser(ABC):
    """Base of the incremental parsers: feed bytes in any chunks, get the complete frames back.

    Subclasses implement :meth:`_parse`, which returns the frames completed by ``data`` and updates
    ``_parse_errors``, ``_checksum_errors`` and ``_bytes_discarded``; the base counts frames and runs
    the :class:`SequenceCounter` (:attr:`sequence`) over them.
    """

    def __init__(self, seq_modulus: int) -> None:
        self.sequence = SequenceCounter(seq_modulus)
        self._frames = 0
        self._parse_errors = 0
        self._checksum_errors = 0
        self._bytes_discarded = 0

    def feed(self, data: bytes) -> list[Frame]:
        """Parse ``data`` (the next bytes from the device); returns the frames it completed.

        Bytes of an incomplete frame at the end are kept for the next call. Never raises on bad
        input: junk is skipped and counted in :attr:`stats`.
        """
        frames = self._parse(bytes(data))
        self._frames += len(frames)
        self.sequence.update_many([frame.seq for frame in frames])
        return frames

    @property
    def stats(self) -> ParserStats:
        """The counters so far, as a frozen snapshot."""
        seq = self.sequence
        return ParserStats(
            frames=self._frames,
            parse_errors=self._parse_errors,
            checksum_errors=self._checksum_errors,
            bytes_discarded=self._bytes_discarded,
            dropped=seq.dropped,
            restarts=seq.restarts,
            duplicates=seq.duplicates,
        )

    @property
    @abstractmethod
    def pending(self) -> int:
        """Bytes held back as the start of an incomplete frame."""

    @abstractmethod
    def resync(self) -> None:
        """Bytes were lost before the next ones (:mod:`~vgyro_gui.acquisition.port_drain`'s full
        ring): the bytes held are no frame, and the next may start inside one; both are discarded
        (counted) up to the next frame that can be told whole, so none is spliced across the hole."""

    @abstractmethod
    def _parse(self, data: bytes) -> list[Frame]:
        """The frames completed by ``data``; counts errors and discarded bytes."""


class ResyncParser(Parser):
    """Base of the binary parsers: a byte buffer, and junk runs counted once each.

    Subclasses keep the start of an incomplete frame in ``_buf`` and call :meth:`_skip` for the bytes
    they skip while searching for the next frame; ``_in_junk`` is cleared at each good frame.
    """

    def __init__(self, seq_modulus: int) -> None:
        super().__init__(seq_modulus)
        self._buf = b""
        self._in_junk = False  # skipping since the last good frame (a junk run counts once)

    @property
    def pending(self) -> int:
        return len(self._buf)

    def resync(self) -> None:  # the search for the next sync word (and its CRC) finds the next frame
        self._bytes_discarded += len(self._buf)
        self._buf = b""

    def _skip(self, n: int) -> None:
        self._bytes_discarded += n
        if not self._in_junk:
            self._parse_errors += 1
            self._in_junk = True
