"""The live time base: each frame's slot and time, from its counter (or clock) reconciled with host time.

A frame's place comes from the device: its sequence counter (slot ``index``, ``t = index / rate``) or
its own clock (``device_t``). The host clock (when each read returned) checks it, one-sidedly: a frame
is never received before it was sent, so ``host_t - t`` (the frame's lateness) is at least the link's
least latency, ``base`` (its minimum over the last :data:`BASE_WINDOW_S`). The rule, per frame:

- **the counter agrees** (the next slot, or a few lost, with ``host_t - t >= base -``
  :data:`LATENCY_TOLERANCE_S`): the counter places it;
- **the counter runs ahead of host time** (a glitch, a junk line that parses, a jump for good, a
  restart that wraps to a small step forward): host time places it, in the next slot when the host saw
  no more than :data:`LATENCY_TOLERANCE_S` pass. It is held for one frame: when the next frame continues
  the counter from the frame before it, it was an intruder (dropped, counted in :attr:`intruders`), or
  a frame with a damaged counter (kept in its slot); otherwise the counter goes on from it;
- **the counter steps back** (a restart): the step congruent with the counter that host time shows
  (frames lost beyond a wrap), else host time;
- **late by more than** :data:`SILENCE_S` **while the counter says consecutive**: a stall or a silence.
  The frames are held (up to :data:`HOLD_S` of host time): if they catch up (come back within
  :data:`LATENCY_TOLERANCE_S` of ``base``) they were buffered, no gap; if not, the device was silent and
  the frames after it are placed by host time (a "silence" gap);
- **the device clock** is used while it steps forward and does not run ahead of host time; a step that
  does neither (a coarse clock's repeated value, a glitch, a restart) places the frame by its counter
  slot after the frame before (counted in :attr:`device_time_rejected`), so no frame is ever dropped for
  its time stamp.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from vgyro_gui.acquisition.protocol_common import Frame, SequenceCounter
from vgyro_gui.acquisition.ring_buffer import ReconnectGap
from vgyro_gui.io.gaps import counter_slot

#: the spread of the link's latency tolerated (late reads on a busy machine), s
LATENCY_TOLERANCE_S = 0.3
#: a frame this much later than its counter step shows, s, is a stall or a silence (see HOLD_S)
SILENCE_S = 1.0
#: how long the frames after a stall may take to catch up before the stall is a silence, s
HOLD_S = 2.0
#: the least latency is the minimum over this much host time, s (follows a drift of the clocks)
BASE_WINDOW_S = 2.0


@dataclass(frozen=True)
class Placed:
    """A frame with its place: unwrapped slot ``index``, time ``t`` [s since the first frame],
    ``host_t`` (its read's monotonic time, s) and the gap before it, if any."""

    frame: Frame
    index: int
    t: float
    host_t: float
    gap: ReconnectGap | None = None


class _SlidingMin:
    """The minimum of values over the last ``window`` s (a monotonic deque)."""

    def __init__(self, window: float) -> None:
        self.window = window
        self._items: deque[tuple[float, float]] = deque()

    def add(self, when: float, value: float) -> None:
        while self._items and self._items[-1][1] >= value:
            self._items.pop()
        self._items.append((when, value))
        while self._items[0][0] < when - self.window:
            self._items.popleft()

    @property
    def value(self) -> float | None:
        return self._items[0][1] if self._items else None


class TimeBase:
    """Places the frames of one reader (see the module's rule).

    Parameters
    ----------
    modulus : int
        The sequence counter wraps at this value.
    rate_hz : float
        Nominal frame rate, Hz.
    """

    def __init__(self, modulus: int, rate_hz: float) -> None:
        self.rate_hz = float(rate_hz)
        self.counter = SequenceCounter(modulus)
        self.gaps: list[ReconnectGap] = []
        #: frames placed by host time because the counter ran ahead of it, frames dropped as intruders,
        #: device time stamps not used
        self.glitches = self.intruders = self.device_time_rejected = 0
        self._placed = 0
        self._offset = 0  # unwrapped index = counter.index + offset
        self._first_index = 0
        self._last: tuple[float, int, float] | None = None  # host_t, index, t of the last frame
        self._base = _SlidingMin(BASE_WINDOW_S)  # least lateness of the counter slots
        self._device_base = _SlidingMin(BASE_WINDOW_S)  # least lateness of the device times
        self._device_offset: float | None = None  # device t = raw + offset
        self._suspect: tuple[Frame, float] | None = None
        self._resumed: tuple[Frame, float] | None = None  # the first frame after an interruption
        # frames held after a stall: stretches, each begun by a frame late by over SILENCE_S
        self._segments: list[list[Placed]] = []
        self._held_lateness = 0.0  # the least lateness of the last stretch, s
        self._hold: tuple[float, tuple[float, int]] | None = None  # base, (host_t, index) before
        self._resume = False

    @property
    def dropped(self) -> int:
        """Slots between the first and the last frame placed that no frame filled."""
        return 0 if self._last is None else self._last[1] - self._first_index + 1 - self._placed

    # -- input ------------------------------------------------------------------------------------------

    def feed(self, frames: list[Frame], host_t: float) -> list[Placed]:
        """Place ``frames`` read at ``host_t``; returns the frames now placed (some may be held)."""
        out: list[Placed] = []
        for frame in frames:
            out += self._take(frame, host_t)
        return out + self.release(host_t)

    def outage(self) -> list[Placed]:
        """The port vanished: the next frame is placed across the interruption (returns a frame still
        held from before, placed)."""
        out: list[Placed] = []
        if self._resumed is not None:  # one frame between two interruptions
            out = self._emit(self._bridge(*self._resumed))
            self._resumed = None
        self._resume = self._last is not None
        return out

    def release(self, now: float, final: bool = False) -> list[Placed]:
        """Frames held past :data:`HOLD_S` (all of them when ``final``), placed."""
        out: list[Placed] = []
        if self._hold is not None:
            out += self._resolve_silence(now, final)
        if final and self._resumed is not None:
            out += self._emit(self._bridge(*self._resumed))
            self._resumed = None
        if final and self._suspect is not None:
            frame, host_t = self._suspect
            self._suspect = None
            out += self._emit(self._place(frame, host_t))
        return out

    # -- the rule ---------------------------------------------------------------------------------------

    def _take(self, frame: Frame, host_t: float) -> list[Placed]:
        out: list[Placed] = []
        if self._suspect is not None:
            out += self._settle_suspect(frame, host_t)
        if self._last is None:
            self._offset = self._first_index = frame.seq
            self.counter.update(frame.seq)
            return out + self._emit(self._commit(frame, host_t, self.counter.index + self._offset, None))
        if self._resume:
            if self._resumed is None:  # held until the next frame says it is one (see _after_outage)
                self._resumed = (frame, host_t)
                return out
            confirmed = self._after_outage(frame, host_t)
            if confirmed is None:
                return out
            out += confirmed
        assert self.counter.last_seq is not None
        d = (frame.seq - self.counter.last_seq) % self.counter.modulus
        slots = counter_slot(d, self.counter.max_gap)
        last_host, last_index, _ = self._last
        elapsed = (host_t - last_host) * self.rate_hz  # slots of host time since the last read
        if slots == 0:  # a duplicate: the recorder could not place it after the frame it repeats
            self.counter.update(frame.seq)
            return out
        if (slots < 0 or self._ahead(last_index + slots, host_t)) and elapsed <= self._tolerance_slots:
            self._suspect = (frame, host_t)
            return out
        if slots < 0:
            return out + self._emit(self._place(frame, host_t))
        self.counter.update(frame.seq)
        index = self.counter.index + self._offset
        if self._ahead(index, host_t):
            return out + self._emit(self._regap(frame, host_t, elapsed))
        late = (host_t - last_host) - slots / self.rate_hz > SILENCE_S
        if late and frame.device_t is None:
            if self._hold is None:
                base = self._base.value  # before this frame: the least latency before the stall
                self._hold = (
                    host_t - index / self.rate_hz if base is None else base,
                    (last_host, last_index),
                )
            self._segments.append([])
        return out + self._emit(self._commit(frame, host_t, index, None))

    @property
    def _tolerance_slots(self) -> float:
        return LATENCY_TOLERANCE_S * self.rate_hz

    def _ahead(self, index: int, host_t: float) -> bool:
        """Whether slot ``index`` at ``host_t`` would be received before it was sent: earlier than the
        least latency allows (while frames are held after a stall, than the held frames' least lateness:
        a counter jump may not pass for their catching up)."""
        base = self._base.value
        if self._segments:
            base = self._held_lateness
        return base is not None and host_t - index / self.rate_hz < base - LATENCY_TOLERANCE_S

    def _after_outage(self, frame: Frame, host_t: float) -> list[Placed] | None:
        """The first frame after an interruption is placed (bridged) once ``frame``, the next one,
        continues its counter (one or two on); else it was the tail of a line the interruption cut
        (it parsed as a frame): it is dropped (counted in :attr:`intruders`), ``frame`` is the first,
        and None is returned."""
        assert self._resumed is not None
        first, first_host = self._resumed
        d = (frame.seq - first.seq) % self.counter.modulus
        if not 1 <= d <= 2:  # the next frame, or the one after (a frame lost between)
            self.intruders += 1
            self._resumed = (frame, host_t)
            return None
        self._resumed = None
        return self._emit(self._bridge(first, first_host))

    def _settle_suspect(self, frame: Frame, host_t: float) -> list[Placed]:
        """The frame after a suspect one tells what the suspect was (see the module's rule)."""
        assert self._suspect is not None
        suspect, suspect_host = self._suspect
        self._suspect = None
        assert self._last is not None and self.counter.last_seq is not None
        d = (frame.seq - self.counter.last_seq) % self.counter.modulus
        slots = counter_slot(d, self.counter.max_gap)
        if slots >= 1 and not self._ahead(self._last[1] + slots, host_t):
            if slots == 1:
                self.intruders += 1
                return []
            # a frame with a damaged counter: its slot is the next one
            self.glitches += 1
            self.counter.update((self.counter.last_seq + 1) % self.counter.modulus)
            return self._emit(self._commit(suspect, suspect_host, self.counter.index + self._offset, None))
        return self._emit(self._place(suspect, suspect_host))

    def _place(self, frame: Frame, host_t: float) -> Placed:
        """Place a frame the counter cannot (a restart or a jump): the step congruent with the counter
        that host time shows, else the host time elapsed (the next slot when it shows none)."""
        assert self._last is not None and self.counter.last_seq is not None
        last_host, last_index, _ = self._last
        elapsed = (host_t - last_host) * self.rate_hz
        modulus = self.counter.modulus
        d = (frame.seq - self.counter.last_seq) % modulus
        congruent = d + modulus * round((elapsed - d) / modulus)
        self.counter.update(frame.seq)
        if (
            elapsed > self._tolerance_slots
            and congruent >= 1
            and abs(congruent - elapsed) <= self._tolerance_slots
        ):
            return self._step(frame, host_t, congruent, "lost")
        if elapsed <= self._tolerance_slots:
            self.glitches += 1
            return self._step(frame, host_t, 1, None)
        return self._step(frame, host_t, max(1, round(elapsed)), "restart")

    def _regap(self, frame: Frame, host_t: float, elapsed: float) -> Placed:
        """A counter jump ahead of host time after a pause (``elapsed`` slots of host time): the frame
        goes by host time (a "restart" gap)."""
        self.glitches += 1
        return self._step(frame, host_t, max(1, round(elapsed)), "restart")

    def _step(self, frame: Frame, host_t: float, step: int, reason: str | None) -> Placed:
        """Place ``frame`` ``step`` slots after the last one (the counter already updated)."""
        assert self._last is not None
        last_host, last_index, _ = self._last
        index = last_index + step
        self._offset = index - self.counter.index
        gap = None
        if step > 1 and reason is not None:
            gap = ReconnectGap(last_host, host_t, last_index, index, reason)
            self.gaps.append(gap)
        return self._commit(frame, host_t, index, gap)

    def _bridge(self, frame: Frame, host_t: float) -> Placed:
        """The first frame after an interruption: the counter step congruent with host time, else it."""
        assert self._last is not None and self.counter.last_seq is not None
        self._resume = False
        last_host, last_index, _ = self._last
        modulus = self.counter.modulus
        d = (frame.seq - self.counter.last_seq) % modulus
        self.counter.update(frame.seq)
        elapsed = (host_t - last_host) * self.rate_hz
        step = d + modulus * round((elapsed - d) / modulus)
        if step < 1 or abs(step - elapsed) > self._tolerance_slots:
            step = max(1, round(elapsed))
        index = last_index + step
        self._offset = index - self.counter.index
        gap = ReconnectGap(last_host, host_t, last_index, index)
        self.gaps.append(gap)
        self._device_offset = None  # a new parser, perhaps a restarted device: its clock starts again
        return self._commit(frame, host_t, index, gap)

    def _commit(self, frame: Frame, host_t: float, index: int, gap: ReconnectGap | None) -> Placed:
        """Give ``frame`` its time (device clock or slot) and make it the last frame."""
        t = (index - self._first_index) / self.rate_hz
        if frame.device_t is not None:
            t = self._device_time(frame.device_t, index, host_t)
        self._last = (host_t, index, t)
        self._placed += 1
        if self._hold is None:
            self._base.add(host_t, host_t - index / self.rate_hz)
        return Placed(frame, index, t, host_t, gap)

    def _device_time(self, raw: float, index: int, host_t: float) -> float:
        """The device's time for the frame when it steps forward without running ahead of host time;
        else the counter's slot after the last frame (and the device clock re-anchored there)."""
        if self._last is None:
            self._device_offset = -raw
            self._device_base.add(host_t, host_t)
            return 0.0
        _, last_index, last_t = self._last
        if self._device_offset is not None:
            t = raw + self._device_offset
            base = self._device_base.value
            ahead = base is not None and host_t - t < base - LATENCY_TOLERANCE_S
            if t > last_t and not ahead:
                self._device_base.add(host_t, host_t - t)
                return t
            self.device_time_rejected += 1
        t = last_t + max(1, index - last_index) / self.rate_hz
        self._device_offset = t - raw
        return t

    # -- stalls and silences ---------------------------------------------------------------------------

    def _emit(self, placed: Placed) -> list[Placed]:
        """Pass ``placed`` on, or hold it while a stall is being told from a silence."""
        if self._hold is None:
            return [placed]
        lateness = self._lateness(placed)
        segment = self._segments[-1]
        self._held_lateness = min(self._held_lateness, lateness) if segment else lateness
        segment.append(placed)
        if lateness <= self._hold[0] + LATENCY_TOLERANCE_S:
            return self._release_all()  # caught up: the frames were buffered, nothing was lost
        return self.release(placed.host_t)

    def _lateness(self, placed: Placed) -> float:
        return placed.host_t - placed.index / self.rate_hz

    def _resolve_silence(self, now: float, final: bool) -> list[Placed]:
        """Each held stretch after a silence that did not catch up within :data:`HOLD_S` (all, when
        ``final``) is placed by host time: later by its least lateness beyond the base."""
        assert self._hold is not None
        out: list[Placed] = []
        while self._segments and (final or now - self._segments[0][0].host_t >= HOLD_S):
            base, (last_host, last_index) = self._hold
            segment = self._segments.pop(0)
            shift = max(0, round((min(map(self._lateness, segment)) - base) * self.rate_hz))
            if shift:
                self._offset += shift
                gap = ReconnectGap(
                    last_host, segment[0].host_t, last_index, segment[0].index + shift, "silence"
                )
                self.gaps.append(gap)
                segment, *rest = [self._shifted(s, shift) for s in [segment, *self._segments]]
                segment[0] = Placed(segment[0].frame, segment[0].index, segment[0].t, segment[0].host_t, gap)
                self._segments = rest
            out += segment
            for p in segment:
                self._base.add(p.host_t, self._lateness(p))
            self._hold = (base, (segment[-1].host_t, segment[-1].index))
            held = [p for s in self._segments for p in s]
            if held:
                last = held[-1]
                self._last = (last.host_t, last.index, last.t)
                self._held_lateness = min(map(self._lateness, self._segments[-1]))
                if min(map(self._lateness, held)) <= base + LATENCY_TOLERANCE_S:
                    return out + self._release_all()
            else:
                last = segment[-1]
                self._last = (last.host_t, last.index, last.t)
        if not self._segments:
            self._hold = None
        return out

    def _shifted(self, segment: list[Placed], shift: int) -> list[Placed]:
        step = shift / self.rate_hz
        return [Placed(p.frame, p.index + shift, p.t + step, p.host_t, p.gap) for p in segment]

    def _release_all(self) -> list[Placed]:
        """Every held frame as it is (they caught up)."""
        held = [p for s in self._segments for p in s]
        self._segments, self._hold = [], None
        for p in held:
            self._base.add(p.host_t, self._lateness(p))
        return held
