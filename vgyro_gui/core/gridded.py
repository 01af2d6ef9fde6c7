"""What an analysis runs on when a recording has gaps or spikes: the policy, and what to tell the user.

By default every sample is used: the recording goes on its regular sample grid with NaN for the missing
samples (``Recording.on_grid``), and the statistics skip or average over them (see
:mod:`vgyro_gui.core.allan.gapped`). ``segment="longest"`` keeps the older behaviour, the longest
gap-free segment. ``segment="static"`` keeps the static stretches only: the motion found by
:mod:`vgyro_gui.core.motion` becomes missing rows (the project's gaps), and each static stretch has its
own mean removed (a board turned between orientations rests at a slightly different rate in each: the
g-sensitivity, the Earth's rate), so the stretches join without steps. A recording with fewer than
:data:`MIN_PRESENT_FRACTION` of its span present is more gap than data and is refused. Spikes
(:mod:`vgyro_gui.core.spikes`) are always looked for and reported; with ``despike`` they become missing
cells of their gyro. Stuck and clipped samples (:mod:`vgyro_gui.core.stuck`) are looked for and reported
too, and kept, and so is motion (:mod:`vgyro_gui.core.motion`, ``data_quality.motion``). A recording's
spikes are found once (:func:`spikes_of`): its analysis, its fusion and its other deviations all ask for
them."""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from vgyro_gui.core.channel_kinds import data_unit
from vgyro_gui.core.motion import Motion, find_motion
from vgyro_gui.core.recording import Clock, Recording
from vgyro_gui.core.spikes import Spikes, find_spikes
from vgyro_gui.core.stuck import StuckSamples, find_stuck
from vgyro_gui.errors import DataError

#: fewest samples present over a recording's span, as a fraction, for it to be analysed
MIN_PRESENT_FRACTION = 0.5
SEGMENTS = ("all", "longest", "static")
#: what was found in each recording still in use (recordings are immutable), see :func:`_found`
_FOUND: weakref.WeakKeyDictionary[Recording, dict[object, object]] = weakref.WeakKeyDictionary()
#: one lock per recording and finding: a second thread asking for the same finding waits for the first,
#: and different findings of one recording are found at once (:func:`find_all`)
_PENDING: weakref.WeakKeyDictionary[Recording, dict[object, threading.Lock]] = weakref.WeakKeyDictionary()
_FOUND_LOCK = threading.Lock()  # guards the two dictionaries only, never held while finding
#: the work arrays a recording's searches done side by side may hold at once, bytes: the checks here and
#: the gyros of an analysis (core.analysis.parallel_gyros); beyond, one after the other. With the record
#: itself (an overnight 12 h x 3 at 1 kHz and its time column: 1.4 GB) it keeps an analysis within about
#: 2.5 GB
PARALLEL_WORK_BYTES = 1 << 30
#: work arrays of the spike and of the motion search, bytes a sample (a row of one gyro): measured with
#: tracemalloc on 12 h x 3 at 1 kHz, 0.82 and 0.79 GB (and 0.17 GB for the stuck samples)
CHECK_WORK_BYTES = 6.5


_Finding = TypeVar("_Finding")


def _found(recording: Recording, find: Callable[[np.ndarray], _Finding]) -> _Finding:
    """``find(recording.gyros)``, computed once per recording and ``find`` (an 8 h, 3-gyro record
    takes about half a second for the spikes; the analysis, the fusion and the other deviations each
    prepare the same recording, some of them on the GUI thread)."""
    return _found_once(recording, find, lambda: find(recording.gyros))


def _found_once(recording: Recording, key: object, compute: Callable[[], _Finding]) -> _Finding:
    """``compute()``, once per recording and ``key`` (see :func:`_found`)."""
    with _FOUND_LOCK:
        mine = _FOUND.setdefault(recording, {})
        if key in mine:
            return mine[key]  # type: ignore[return-value]  # stored by this very key
        pending = _PENDING.setdefault(recording, {}).setdefault(key, threading.Lock())
    with pending:
        with _FOUND_LOCK:
            if key in mine:  # found by the thread this one waited for
                return mine[key]  # type: ignore[return-value]
        finding = compute()
        with _FOUND_LOCK:
            mine[key] = finding
        return finding


def find_all(recording: Recording) -> None:
    """Find a recording's spikes, motion and stuck samples side by side, into the once-per-recording
    cache (threads: their array work releases the GIL; 0.5, 0.3 and 0.2 s for 8 h x 3 gyros at
    100 Hz, about 0.5 s side by side on two cores against 1 s one after the other); one after the other
    when the spike and motion searches' work arrays together exceed :data:`PARALLEL_WORK_BYTES` (past
    2.7e7 rows of 3 gyros, 7.5 h at 1 kHz: at 12 h side by side they added 1.6 GB to the record's 1.0
    GB, one after the other 0.8). A failure is raised when the finding is asked for again
    (:func:`prepare` asks for each)."""
    keys = (find_spikes, _find_motion_at(float(recording.rate_hz)), find_stuck)
    with _FOUND_LOCK:
        if all(key in _FOUND.get(recording, {}) for key in keys):
            return  # found before (every prepare of the recording asks): no threads
    threads = 2 if 2 * CHECK_WORK_BYTES * recording.gyros.size <= PARALLEL_WORK_BYTES else 1
    with ThreadPoolExecutor(threads, thread_name_prefix="recording-checks") as pool:
        for future in [pool.submit(of, recording) for of in (spikes_of, motion_of, stuck_of)]:
            future.exception()  # waits; the cache keeps what succeeded


def spikes_of(recording: Recording) -> Spikes:
    """:func:`~vgyro_gui.core.spikes.find_spikes` of ``recording.gyros``, once per recording."""
    return _found(recording, find_spikes)


def motion_of(recording: Recording) -> Motion:
    """:func:`~vgyro_gui.core.motion.find_motion` of ``recording.gyros``, once per recording."""
    return _found(recording, _find_motion_at(float(recording.rate_hz)))


_MOTION_FINDERS: dict[float, object] = {}


def _find_motion_at(rate_hz: float):
    """One ``find(gyros)`` per sample rate (the cache's key), :func:`find_motion` at ``rate_hz``."""

    def find(gyros: np.ndarray) -> Motion:
        return find_motion(gyros, rate_hz)

    return _MOTION_FINDERS.setdefault(rate_hz, find)


def stuck_of(recording: Recording) -> StuckSamples:
    """:func:`~vgyro_gui.core.stuck.find_stuck` of ``recording.gyros``, once per recording."""
    return _found(recording, find_stuck)


def stuck_at_rest_of(recording: Recording) -> StuckSamples:
    """:func:`~vgyro_gui.core.stuck.find_stuck` of ``recording.gyros`` outside its motion
    (:func:`motion_of`), once per recording: what ``segment="static"`` analyses."""
    return _found_once(
        recording, stuck_at_rest_of, lambda: find_stuck(recording.gyros, ~motion_of(recording).moving())
    )


@dataclass(frozen=True)
class DataQuality:
    """Gaps and spikes of the data an analysis used.

    Attributes
    ----------
    segment : "all", "longest" or "static"
    samples_used : int
        Samples (rows) analysed.
    span_samples : int
        Slots on the sample grid they span (used + missing).
    gaps, missing, longest_gap : int
        Number of gaps in the part used, samples missing in them, and in the longest one.
    rate_hz : float
        Sample rate [Hz] (for the longest gap in s).
    spikes : Spikes or None
        The spikes found (rows of the part used).
    despiked : bool
        Whether the spikes were removed as gaps.
    clock : Clock or None
        What the time column said (mean rate, jitter), when there was one.
    spike_t, spike_values : ndarray or None
        Time [s] and recorded rate [deg/s] of each spike (for marks on a plot).
    stuck : StuckSamples or None
        Stuck runs, rails and constant gyros (:mod:`vgyro_gui.core.stuck`), kept as recorded.
    motion : Motion or None
        The motion stretches (rows of the part used, :mod:`vgyro_gui.core.motion`); with segment
        "static" they are missing rows.
    motion_t : ndarray or None
        Time [s] of each row of the part used (for the motion stretches' times).
    motion_names : tuple of str
        The gyros' names (for the motion stretches' peaks).
    """

    segment: str
    samples_used: int
    span_samples: int
    gaps: int
    missing: int
    longest_gap: int
    rate_hz: float
    spikes: Spikes | None = None
    despiked: bool = False
    clock: Clock | None = None
    spike_t: np.ndarray | None = None
    spike_values: np.ndarray | None = None
    stuck: StuckSamples | None = None
    motion: Motion | None = None
    motion_t: np.ndarray | None = None
    motion_names: tuple[str, ...] = ()

    @property
    def motion_list(self) -> list[dict[str, object]]:
        """The motion stretches as ``[{t_start_s, t_end_s, peak_deg_s, peak_gyro}]`` (empty if none)."""
        if self.motion is None or self.motion_t is None:
            return []
        return self.motion.to_list(self.motion_t, self.motion_names)

    @property
    def spike_count(self) -> int:
        return 0 if self.spikes is None else self.spikes.count

    def summary(self) -> str:
        """'347,000 samples used of a 360,000-sample span; 104 gaps, longest 100 samples (1 s)'."""
        text = f"{self.samples_used:,} samples used"
        if self.gaps:
            text += (
                f" of a {self.span_samples:,}-sample span; {self.gaps:,} gap{'s' if self.gaps > 1 else ''}"
                f" ({self.missing:,} samples missing), longest {self.longest_gap:,} samples "
                f"({self.longest_gap / self.rate_hz:.4g} s)"
            )
        else:
            text += "; no gaps"
        if self.clock is not None:
            text += f"; {self.clock.summary()}"
        if self.spike_count:
            text += f"; {self.spike_count} spike{'s' if self.spike_count > 1 else ''}"
            text += " removed" if self.despiked else " kept"
        if self.motion is not None and self.motion.count:
            text += f"; {self.motion.count} motion stretch{'es' if self.motion.count > 1 else ''}"
            text += " left out" if self.segment == "static" else " kept"
        return text

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form (key ``data_quality`` of the analysis JSON)."""
        spikes = self.spikes
        return {
            "segment": self.segment,
            "samples_used": self.samples_used,
            "span_samples": self.span_samples,
            "gaps": self.gaps,
            "missing_samples": self.missing,
            "longest_gap_samples": self.longest_gap,
            "longest_gap_s": self.longest_gap / self.rate_hz,
            "clock_rate_hz": None if self.clock is None else self.clock.rate_hz,
            "clock_jitter_s": None if self.clock is None else self.clock.jitter_s,
            "spikes": self.spike_count,
            "spikes_removed": self.despiked,
            "spike_rows": [] if spikes is None else spikes.rows.tolist(),
            "spike_gyros": [] if spikes is None else spikes.gyros.tolist(),
            "spike_deviations": [] if spikes is None else spikes.deviations.tolist(),
            "spike_t_s": [] if self.spike_t is None else self.spike_t.tolist(),
            "stuck_runs": [vars(run) for run in self.stuck.runs] if self.stuck is not None else [],
            "rails": [vars(rail) for rail in self.stuck.rails] if self.stuck is not None else [],
            "constant_gyros": list(self.stuck.constant) if self.stuck is not None else [],
            "motion": self.motion_list,
        }


@dataclass(frozen=True)
class Prepared:
    """A recording made ready for an analysis: ``data`` (M, n) deg/s on the grid ``t`` (M,) s,
    NaN where missing (or despiked); the ``recording`` used (the longest segment, or the whole);
    ``quality``; ``notes`` for the user; ``moving`` (M,) True on the grid rows in motion."""

    t: np.ndarray
    data: np.ndarray
    recording: Recording
    quality: DataQuality
    notes: tuple[str, ...]
    moving: np.ndarray | None = None


def static_only(data: np.ndarray, positions: np.ndarray, motion: Motion) -> np.ndarray:
    """A copy of grid ``data`` (M, n) with the rows of ``motion`` (recording rows, at grid rows
    ``positions``) missing and each static stretch's own mean (per gyro, over its present samples)
    removed."""
    out = np.array(data, dtype=np.float64)
    out[positions[motion.moving()]] = np.nan
    for a, b in motion.static_stretches():
        stretch = out[int(positions[a]) : int(positions[b - 1]) + 1]  # a view
        present = np.isfinite(stretch)
        stretch -= np.where(present, stretch, 0.0).sum(axis=0) / np.maximum(present.sum(axis=0), 1)
    return out


def prepare(recording: Recording, segment: str = "all", despike: bool = False) -> Prepared:
    """Apply the gap and spike policy to a ``Recording`` (see the module docstring).

    Raises
    ------
    DataError
        Naming the file: an unknown ``segment``, or less than half the span present.
    """
    where = f"{recording.path}: " if recording.path is not None else ""
    if segment not in SEGMENTS:
        raise DataError(f"unknown segment policy {segment!r}: use one of {', '.join(SEGMENTS)}")
    notes: list[str] = []
    if segment == "longest" and recording.gaps:
        whole = recording.samples
        recording = recording.longest_segment()
        notes.append(
            f"--segment longest: analysing the longest gap-free segment, {recording.samples:,} of "
            f"{whole:,} samples (t = {recording.t[0]:g} to {recording.t[-1]:g} s)"
        )
    t, data, present = recording.on_grid()
    span = int(present.size)
    if recording.samples < MIN_PRESENT_FRACTION * span:
        raise DataError(
            f"{where}more gap than data: {recording.samples:,} samples present over a span of "
            f"{span:,} ({recording.samples / span:.0%}; at least {MIN_PRESENT_FRACTION:.0%} needed)"
        )
    find_all(recording)
    motion = motion_of(recording)
    spikes, stuck = spikes_of(recording), stuck_of(recording)
    if segment == "static":  # what lies in the motion is left out with it
        at_rest = spikes.only(~motion.moving())
        notes += _left_out_with_motion(spikes.count - at_rest.count, len(stuck.gyros))
        spikes, stuck = at_rest, stuck_at_rest_of(recording)
    if spikes.count:
        notes.append(spikes.note(recording.t, recording.names, removed=despike, unit=data_unit(recording)))
        if despike:
            data = np.array(data, dtype=np.float64)  # on_grid may return the recording's own array
            data[np.flatnonzero(present)[spikes.rows], spikes.gyros] = np.nan
    if stuck.count:
        notes.append(stuck.note(recording.t, recording.names, data_unit(recording)))
    used = recording.samples
    if motion.count:
        notes.append(motion.note(recording.t, recording.names, static_only=segment == "static"))
    if segment == "static":
        data = static_only(data, np.flatnonzero(present), motion)
        used -= motion.moving_rows
        rests = len(motion.static_stretches())
        notes.append(
            f"--segment static: analysing the {rests} static stretch{'es' if rests != 1 else ''}, "
            f"{used:,} of {recording.samples:,} samples, "
            + ("each with its own mean removed, joined as gaps" if rests > 1 else "its mean removed")
        )
    quality = DataQuality(
        segment=segment,
        samples_used=used,
        span_samples=span,
        gaps=len(recording.gaps),
        missing=recording.missing,
        longest_gap=max((gap.missing for gap in recording.gaps), default=0),
        rate_hz=float(recording.rate_hz),
        spikes=spikes,
        despiked=despike and spikes.count > 0,
        clock=recording.clock,
        spike_t=recording.t[spikes.rows],
        spike_values=recording.gyros[spikes.rows, spikes.gyros],
        stuck=stuck,
        motion=motion,
        motion_t=recording.t,
        motion_names=tuple(recording.names),
    )
    if recording.gaps:
        notes.append(f"gaps: {quality.summary()}; the statistics skip the missing samples")
    if motion.count == 0:
        moving = np.zeros(span, dtype=bool)
    elif recording.gaps:
        moving = np.zeros(span, dtype=bool)
        moving[np.flatnonzero(present)[motion.moving()]] = True
    else:  # every grid row is a recording row (no index array of the record's length)
        moving = motion.moving()
    return Prepared(t, data, recording, quality, tuple(notes), moving)


def _left_out_with_motion(spikes: int, stuck_gyros: int) -> list[str]:
    """The note (none or one) of the spikes and of the gyros with stuck or clipped samples found over the
    whole recording, counted before ``segment="static"`` left its motion out."""
    if not spikes and not stuck_gyros:
        return []
    found = [f"{spikes:,} spike{'s' if spikes != 1 else ''}"] if spikes else []
    if stuck_gyros:
        found.append(f"stuck or clipped samples of {stuck_gyros} gyro{'s' if stuck_gyros != 1 else ''}")
    return [
        f"--segment static: {' and '.join(found)} found over the whole recording, where not at rest, "
        "are left out with the motion (below: what the static stretches hold)"
    ]
