"""The comparison set of the Allan tab: more recordings analysed beside the workspace's one.

The workspace keeps one recording (:class:`~.model.Workspace`, the Fusion tab's and the fit panel's);
:class:`Comparison` holds the others the Allan tab overlays on it, each a :class:`Member` with its
own file, its own :class:`~.allan_state.AllanSettings` (the tab's settings when it joined, at its own
sample rate over its whole record) and, once analysed, its own analysis (and so its own notes). The
primary recording is never a member: the set is "the open recording and these".

What a comparison shows of an analysis is the tab's fit mode (:func:`shown_terms`): the joint fit's
terms, or in range mode each term's slope fit over its seeded range (the range the fit panel starts
from, :func:`~vgyro_gui.core.noise.seeding.seeded_ranges`), with :func:`shown_ranges` the ranges.

The session keeps the set as its ``comparison`` list (:meth:`Comparison.to_session`,
:mod:`vgyro_gui.io.session`). Events: ``changed(members)`` when a member joins or leaves,
``analysed(member)`` when a member's analysis (or its failure) arrives. No Qt here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms
from vgyro_gui.errors import DataError
from vgyro_gui.io.rosbag import rostopics_of
from vgyro_gui.workspace.allan_state import AllanSettings
from vgyro_gui.workspace.events import Event

#: the most recordings a comparison holds beside the open one: the palette has 16 distinct colours
#: (``core.palette``), so each recording keeps a colour of its own
MAX_MEMBERS = 15


@dataclass
class Member:
    """One recording of the comparison.

    Attributes
    ----------
    path : the file, as opened (the key of the member in the set).
    recording : the ``core.recording.Recording`` read from it.
    settings : the :class:`AllanSettings` it is analysed with (rate_hz its own, Hz).
    analysis : its ``RecordingAnalysis`` once analysed, else None.
    problem : why its analysis failed (one line), else None.
    """

    path: str
    recording: Any
    settings: AllanSettings
    analysis: Any = None
    problem: str | None = None

    @property
    def label(self) -> str:
        """The file's name."""
        return Path(self.path).name


def settings_for(recording, template: AllanSettings) -> AllanSettings:
    """``template`` (the tab's settings) for another ``recording``: its own rate, its whole record."""
    return replace(template, rate_hz=float(recording.rate_hz), sample_range=None)


class Comparison:
    """The recordings compared with the workspace's one (see the module docstring)."""

    def __init__(self) -> None:
        self.members: list[Member] = []
        #: a session's ``comparison`` list, held until the window reads its files
        self.restored: list[dict[str, Any]] | None = None
        self.changed = Event("changed")
        self.analysed = Event("analysed")

    def member(self, path: str) -> Member | None:
        """The member read from ``path`` (compared resolved), or None."""
        key = _key(path)
        return next((m for m in self.members if _key(m.path) == key), None)

    def add(self, path: str, recording, settings: AllanSettings) -> Member:
        """Add ``recording`` read from ``path`` with ``settings``; a DataError when it is in the set
        already or the set is full (:data:`MAX_MEMBERS`)."""
        if self.member(path) is not None:
            raise DataError(f"{path}: already in the comparison")
        if len(self.members) >= MAX_MEMBERS:
            raise DataError(
                f"{path}: a comparison holds {MAX_MEMBERS} recordings beside the open one "
                "(one colour each); remove one first"
            )
        member = Member(str(path), recording, settings)
        self.members.append(member)
        self.changed.emit(tuple(self.members))
        return member

    def remove(self, path: str) -> None:
        """Take the member read from ``path`` out of the set (nothing when absent)."""
        member = self.member(path)
        if member is not None:
            self.members.remove(member)
            self.changed.emit(tuple(self.members))

    def clear(self) -> None:
        """Empty the set."""
        if self.members:
            self.members = []
            self.changed.emit(())

    def set_analysis(self, member: Member, analysis, problem: str | None = None) -> None:
        """``member``'s analysis arrived (or failed with ``problem``); ignored for a member removed since."""
        if member not in self.members:
            return
        member.analysis, member.problem = analysis, problem
        self.analysed.emit(member)

    def to_session(self) -> list[dict[str, Any]]:
        """The session's ``comparison`` list: each member's file, how it was read (units and data type,
        or a bag's topics) and its settings."""

        return [
            {"path": str(Path(m.path).resolve()), **read_as(m.recording), "allan": m.settings.to_session()}
            for m in self.members
        ]


def read_as(recording) -> dict[str, Any]:
    """How ``recording`` was read, as a session keeps it (the open recording's and each member's): a
    ROS bag's topics, else the file's units and data type."""
    topics = rostopics_of(recording)
    return (
        {"topics": list(topics)} if topics else {"units": recording.units, "data_type": recording.data_type}
    )


def _key(path: str) -> str:
    return str(Path(path).resolve())


def _nothing(term: str) -> Coefficient:
    return Coefficient(None, None, None, TERM_INFO[term].unit)


def shown_terms(analysis, mode: str) -> tuple[tuple[str, NoiseTerms], ...]:
    """``((gyro, NoiseTerms), ...)`` of ``analysis`` as the Allan tab first shows it in ``mode``:
    "joint" the joint fit's terms; "range" each term's slope fit over its seeded range (a term with
    no suggested range: nothing, as an unticked box)."""
    from vgyro_gui.core.noise.seeding import seeded_ranges

    if mode == "joint":
        return tuple((g.name, g.joint.terms) for g in analysis.gyros)
    out = []
    for g in analysis.gyros:
        _, fits = seeded_ranges(g)
        out.append(
            (g.name, NoiseTerms(**{t: fits[t].coefficient if t in fits else _nothing(t) for t in TERMS}))
        )
    return tuple(out)


def shown_ranges(analysis, mode: str) -> dict[str, dict[str, tuple[float, float]]]:
    """gyro -> term -> ``(tau_min, tau_max)`` [s] of the slope fits :func:`shown_terms` shows in
    ``mode`` ({} in joint mode)."""
    from vgyro_gui.core.noise.seeding import seeded_ranges

    if mode == "joint":
        return {}
    out = {}
    for g in analysis.gyros:
        ranges, fits = seeded_ranges(g)
        out[g.name] = {t: (ranges[t].tau_min, ranges[t].tau_max) for t in TERMS if t in fits}
    return out
