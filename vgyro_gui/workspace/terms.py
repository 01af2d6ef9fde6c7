"""Noise terms as one typed value: the coefficients, where they came from, and the recording they
belong to.

The Allan tab publishes a :class:`TermSet` (joint fit, range fits), the Fusion tab's edits make one
(``"edited"``) and ``vgyro fuse --params`` reads one from a file (``"file"``). The Fusion tab uses a
set only for the recording it belongs to; a set from another recording is shown as such, never
silently used.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms
from vgyro_gui.errors import DataError

#: where a set of terms came from, and how the Fusion tab says it
SOURCES = {
    "joint fit": "the Allan tab's joint fit",
    "range fits": "the Allan tab's slope fits",
    "edited": "your edits",
    "file": "a saved analysis",
}


@dataclass(frozen=True)
class RecordingRef:
    """Which recording something was computed from: its file (or ``None`` for a live one), its gyro
    names, sample count, first and last t [s]."""

    path: str | None
    names: tuple[str, ...]
    samples: int
    t_first: float
    t_last: float

    @classmethod
    def of(cls, recording) -> RecordingRef:
        t = recording.t
        first, last = (float(t[0]), float(t[-1])) if len(t) else (0.0, 0.0)
        path = None if recording.path is None else str(recording.path)
        return cls(path, tuple(recording.names), int(recording.samples), first, last)

    def label(self) -> str:
        name = "live recording" if self.path is None else Path(self.path).name
        return f"{name} ({self.samples:,} samples)"


@dataclass(frozen=True)
class TermSet:
    """One :class:`NoiseTerms` per gyro with their provenance.

    Attributes
    ----------
    names : gyro names, in the order of ``terms``.
    terms : the coefficients (customary units, 1-sigma; see :mod:`vgyro_gui.core.noise.terms`).
    source : a key of :data:`SOURCES`.
    recording : the recording they were computed from (``None`` for a file's or edited values with
        no recording).
    detail : what was analysed, e.g. "whole recording" or "12 s to 300 s, detrend order 3".
    """

    names: tuple[str, ...]
    terms: tuple[NoiseTerms, ...]
    source: str
    recording: RecordingRef | None = None
    detail: str = ""

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"unknown source of noise terms {self.source!r}")
        if len(self.names) != len(self.terms):
            raise ValueError(f"{len(self.names)} names for {len(self.terms)} sets of terms")

    def belongs_to(self, recording) -> bool:
        """Whether these terms were computed from ``recording`` (same file, gyros and samples)."""
        return self.recording is not None and self.recording == RecordingRef.of(recording)

    def for_names(self, names) -> tuple[NoiseTerms, ...]:
        """The terms in the order of ``names`` (all or some of :attr:`names`: the gyros picked to
        fuse); ``DataError`` when a gyro name is not among them (or repeats)."""
        names = tuple(names)
        if not set(names) <= set(self.names) or len(set(names)) != len(names):
            raise DataError(
                f"noise terms for gyros {', '.join(self.names)}, but the recording has {', '.join(names)}"
            )
        by_name = dict(zip(self.names, self.terms))
        return tuple(by_name[n] for n in names)

    def describe(self) -> str:
        """Where the terms came from, for the Fusion tab's source line."""
        text = f"From {SOURCES[self.source]}"
        if self.detail:
            text += f" ({self.detail})"
        return text


#: the terms a fusion builds its models from: a slope-fit set lacking one takes the joint fit's
FUSION_TERMS = ("quantization", "angle_random_walk", "rate_random_walk")


def term_set_from(analysis, mode: str, shown=None, recording=None, request_detail: str = "") -> TermSet:
    """The :class:`TermSet` of a ``RecordingAnalysis`` as the Allan tab shows it.

    Parameters
    ----------
    analysis : RecordingAnalysis
    mode : "joint" (the joint fit's terms) or "range" (slope fits).
    shown : mapping gyro name -> NoiseTerms, optional
        The slope fits shown (the fit panel's table); by default each term's seeded range and the
        analysis' own fit over it (:func:`~vgyro_gui.core.noise.seeding.seeded_ranges`).
    recording : the open recording the analysis is of (for :attr:`TermSet.recording`).
    request_detail : what was analysed (e.g. :meth:`AnalysisRequest.describe`).

    In "range" mode a term of :data:`FUSION_TERMS` with neither a value nor a bound (not ticked, or
    no suggestion) is taken from the joint fit, and ``detail`` says which.
    """
    from vgyro_gui.core.noise.seeding import seeded_ranges

    names = tuple(g.name for g in analysis.gyros)
    ref = None if recording is None else RecordingRef.of(recording)
    if mode == "joint":
        return TermSet(names, tuple(g.joint.terms for g in analysis.gyros), "joint fit", ref, request_detail)
    out: list[NoiseTerms] = []
    borrowed: dict[str, list[str]] = {}
    for g in analysis.gyros:
        if shown is not None:
            terms = shown[g.name]
        else:
            _, fits = seeded_ranges(g)
            terms = NoiseTerms(**{t: fits[t].coefficient if t in fits else _nothing(t) for t in TERMS})
        fill = {}
        for t in FUSION_TERMS:
            c = terms[t]
            if c.value is None and c.upper_bound is None:
                fill[t] = g.joint.terms[t]
                borrowed.setdefault(TERM_INFO[t].symbol, []).append(g.name)
        out.append(replace(terms, **fill) if fill else terms)
    detail = request_detail
    if borrowed:
        which = [
            f"{symbol} of {'every gyro' if len(gyros) == len(names) else ', '.join(gyros)}"
            for symbol, gyros in borrowed.items()
        ]
        joint = f"{'; '.join(which)} from the joint fit (no slope fit)"
        detail = f"{detail}; {joint}" if detail else joint
    return TermSet(names, tuple(out), "range fits", ref, detail)


def _nothing(term: str) -> Coefficient:
    return Coefficient(None, None, None, TERM_INFO[term].unit)
