"""What a characterisation says of one analysed recording: the record's facts and each gyro's flags.

The batch summary (:mod:`vgyro_gui.io.summary`) and the characterisation report
(:mod:`vgyro_gui.io.report_html`) both read a :class:`Characterised`, built by :func:`characterise`
from a :class:`~vgyro_gui.core.recording.Recording` and its
:class:`~vgyro_gui.core.analysis.RecordingAnalysis` (the CLI's or the Allan tab's), so the two say the
same thing with the same words:

- the record (:class:`RecordFacts`): its first and last time, the span analysed, samples used, gaps,
  spikes, stuck or clipped samples and motion, from the analysis's ``quality``;
- per gyro (:class:`GyroFlags`): the joint fit rejected (p below ``P_REJECT``), the model leaving the
  curve's 99.9 % band, stuck or clipped samples, the terms given only as a 2-sigma bound and those left
  out; ``doubtful`` is any of the first three, as the Allan tab's ⚠ (``gui.allan.fit_panel``);
- the recording's accelerometers, when they were analysed (``characterise(..., accels=...)``): their
  own :class:`Characterised` (``Characterised.accelerometers``), of the recording with the accelerometer
  axes as its channels (``core.channel_kinds.channel_recording``): their facts (gaps, spikes, stuck
  samples of the axes) and flags, read the same way.

Nothing is computed anew: every number is the analysis's own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.analysis import RecordingAnalysis
from vgyro_gui.core.channel_kinds import ACCELEROMETER, channel_recording
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.core.recording import Recording


@dataclass(frozen=True)
class GyroFlags:
    """Why one gyro's coefficients may need a second look.

    Attributes
    ----------
    rejected : the joint fit is rejected (its p-value under ``core.noise.quality.P_REJECT``).
    outside_band : the model leaves the curve's 99.9 % band at some fitted tau.
    stuck_clipped : the gyro has stuck runs, a rail (clipped output) or one value only.
    bounds : symbols of the terms given only as a 2-sigma upper bound (not identified).
    left_out : symbols of the terms the fit left out because alone they rise above the curve.
    spikes, stuck_samples, clipped_samples : counts of this gyro's spikes, stuck samples (in runs)
        and samples at a rail.
    """

    rejected: bool
    outside_band: bool
    stuck_clipped: bool
    bounds: tuple[str, ...]
    left_out: tuple[str, ...]
    spikes: int
    stuck_samples: int
    clipped_samples: int

    @property
    def doubtful(self) -> bool:
        """Whether the gyro's terms are doubtful (the Allan tab's ⚠): a rejected fit, a model out of
        the band, or stuck/clipped samples."""
        return self.rejected or self.outside_band or self.stuck_clipped

    def words(self) -> tuple[str, ...]:
        """The flags that are set, as short phrases ("fit rejected", "out of the 99.9 % band",
        "stuck/clipped samples", "bound: B, R", "left out: K")."""
        out = []
        if self.rejected:
            out.append("fit rejected")
        if self.outside_band:
            out.append("out of the 99.9 % band")
        if self.stuck_clipped:
            out.append("stuck/clipped samples")
        if self.bounds:
            out.append("bound: " + ", ".join(self.bounds))
        if self.left_out:
            out.append("left out: " + ", ".join(self.left_out))
        return tuple(out)


@dataclass(frozen=True)
class RecordFacts:
    """The record an analysis ran on.

    Attributes
    ----------
    t_first_s, t_last_s : time of the recording's first and last sample [s].
    span_s : the sample grid the analysis spans [s] (``span_samples / rate_hz``).
    rate_hz : sample rate [Hz].
    samples_used, span_samples : samples analysed, and the grid slots they span (used + missing).
    segment : the gap policy ("all", "longest", "static").
    gaps, missing_samples, longest_gap_s : gaps in the part used, samples missing in them, and the
        longest one [s].
    spikes, spikes_removed : spikes found (all gyros), and whether they were removed as gaps.
    motion_stretches, motion_s : motion stretches found, and their total length [s].
    motion_left_out : whether the motion was left out (segment "static").
    units, data_type : what the file held.
    """

    t_first_s: float
    t_last_s: float
    span_s: float
    rate_hz: float
    samples_used: int
    span_samples: int
    segment: str
    gaps: int
    missing_samples: int
    longest_gap_s: float
    spikes: int
    spikes_removed: bool
    motion_stretches: int
    motion_s: float
    motion_left_out: bool
    units: str
    data_type: str


@dataclass(frozen=True)
class Characterised:
    """One recording characterised: ``source`` (the file as named, or a label), its ``recording``, its
    ``analysis``, the record's ``facts`` and each gyro's ``flags`` (in the analysis's gyro order);
    ``accelerometers``: the same of its accelerometer axes' analysis, or None (not analysed)."""

    source: str
    recording: Recording
    analysis: RecordingAnalysis
    facts: RecordFacts
    flags: tuple[GyroFlags, ...]
    accelerometers: Characterised | None = None


def characterise(
    source: str,
    recording: Recording,
    analysis: RecordingAnalysis,
    accels: RecordingAnalysis | None = None,
) -> Characterised:
    """The facts and flags of ``analysis``, the analysis of ``recording`` (read from ``source``), and
    of ``accels``, the analysis of its accelerometer axes
    (:func:`~vgyro_gui.core.analysis.analyze_channels`), when given.

    ``analysis.quality`` must be set (as :func:`~vgyro_gui.core.analysis.analyze_recording` sets it).
    """
    quality = analysis.quality
    if quality is None:
        raise ValueError("characterise needs the analysis of a Recording (analyze_recording)")
    motion = quality.motion
    motion_s = 0.0
    if motion is not None and motion.count and quality.motion_t is not None:
        t = quality.motion_t
        motion_s = float(np.sum(t[motion.stops - 1] - t[motion.starts]))
    facts = RecordFacts(
        t_first_s=float(recording.t[0]),
        t_last_s=float(recording.t[-1]),
        span_s=quality.span_samples / quality.rate_hz,
        rate_hz=float(analysis.rate_hz),
        samples_used=int(analysis.samples),
        span_samples=int(quality.span_samples),
        segment=quality.segment,
        gaps=int(quality.gaps),
        missing_samples=int(quality.missing),
        longest_gap_s=quality.longest_gap / quality.rate_hz,
        spikes=quality.spike_count,
        spikes_removed=quality.despiked,
        motion_stretches=0 if motion is None else motion.count,
        motion_s=motion_s,
        motion_left_out=quality.segment == "static" and motion is not None and motion.count > 0,
        units=recording.units,
        data_type=recording.data_type,
    )
    flags = tuple(_flags(analysis, i) for i in range(len(analysis.gyros)))
    accelerometers = None
    if accels is not None:
        axes = channel_recording(recording, [g.name for g in accels.gyros], ACCELEROMETER)
        accelerometers = characterise(source, axes, accels)
    return Characterised(source, recording, analysis, facts, flags, accelerometers)


def _flags(analysis: RecordingAnalysis, index: int) -> GyroFlags:
    joint = analysis.gyros[index].joint
    quality = analysis.quality
    spikes = quality.spikes if quality is not None else None
    stuck = quality.stuck if quality is not None else None
    bounds = tuple(
        TERM_INFO[t].symbol
        for t in TERMS
        if joint.terms[t].value is None and joint.terms[t].upper_bound is not None
    )
    return GyroFlags(
        rejected=joint.rejected,
        outside_band=joint.in_band is not None and not bool(np.all(joint.in_band)),
        stuck_clipped=stuck is not None and index in stuck.gyros,
        bounds=bounds,
        left_out=tuple(TERM_INFO[t].symbol for t in joint.dropped),
        spikes=0 if spikes is None else int(np.count_nonzero(spikes.gyros == index)),
        stuck_samples=0 if stuck is None else sum(r.length for r in stuck.runs if r.gyro == index),
        clipped_samples=0 if stuck is None else sum(r.samples for r in stuck.rails if r.gyro == index),
    )
