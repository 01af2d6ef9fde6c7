"""The :class:`Workspace`: the one place the tabs read what is open and computed, and write what
the user chose.

One recording at a time: :meth:`Workspace.set_recording` is the one place where opening a
recording (a file, a bag, the live one) forgets everything that belonged to the previous one (its
analysis, its noise terms, the fusion's terms, correlation and result) and counts a new
:attr:`Workspace.generation`; a job started for an older generation drops its result
(:meth:`Workspace.is_current`).

State and its events (each emitted with the new value, after it is stored):

- ``recording`` (a ``core.recording.Recording`` or None): ``recording_changed``.
- ``request`` (:class:`~.selection.AnalysisRequest`: range, rate, grid, detrend) and ``analysis``
  (``core.analysis.RecordingAnalysis`` of that request): ``analysis_changed``. :meth:`analysis_for`
  returns the stored analysis when recording and request are the same, so each is analysed once.
- ``noise_terms`` (:class:`~.terms.TermSet` or None: the analysis' terms as the Allan tab shows them
  in ``allan.fit_mode``, then whatever the tab publishes): ``noise_terms_changed``.
- ``fusion_result`` (``core.fusion.pipeline.FusionResult`` or None): ``fusion_changed``.
- ``allan.settings.temp_compensate`` and ``fusion.settings.temp_compensate`` are one setting: a
  change of either is written into the other (the fusion's terms come from the Allan analysis).
- per-tab states: ``allan`` (:class:`~.allan_state.AllanState`), ``fusion``
  (:class:`~.fusion_state.FusionState`, evented), ``live`` (:class:`~.live_state.LiveState`:
  the source, its rate, its frames and growing recording, evented); ``comparison``
  (:class:`~.comparison.Comparison`: the other recordings the Allan tab overlays, each with its own
  settings and analysis; opening a recording keeps them).

Counters ``analyses`` and ``fusions`` count what was computed (the tests check one analysis per
recording and settings).
"""

from __future__ import annotations

from typing import Any

from vgyro_gui.workspace.allan_state import AllanState
from vgyro_gui.workspace.comparison import Comparison
from vgyro_gui.workspace.events import Event
from vgyro_gui.workspace.fusion_state import FusionState
from vgyro_gui.workspace.live_state import LiveState
from vgyro_gui.workspace.selection import AnalysisRequest
from vgyro_gui.workspace.terms import RecordingRef, TermSet, term_set_from


class Workspace:
    """What the three tabs share (see the module docstring). Not thread-safe: change it from one
    thread (the GUI thread in the application)."""

    def __init__(self) -> None:
        self.recording: Any = None
        #: counts the recordings opened: a job's result is used only while it is the current one
        self.generation = 0
        self.request = AnalysisRequest()
        self.analysis: Any = None
        self._analysis_key: tuple[object, ...] | None = None
        self.noise_terms: TermSet | None = None
        self.fusion_result: Any = None
        self.allan = AllanState()
        self.fusion = FusionState()
        self.live = LiveState()
        # one temperature compensation for both tabs: the fusion's noise terms are the Allan tab's, so
        # compensated samples are fused with the terms of the compensated analysis, never the raw one's
        self.allan.settings_changed.connect(lambda s: self.fusion.set(temp_compensate=s.temp_compensate))
        self.fusion.settings_changed.connect(lambda s: self.allan.set(temp_compensate=s.temp_compensate))
        #: the recordings the Allan tab compares with this one (:mod:`.comparison`)
        self.comparison = Comparison()
        self.analyses = 0
        self.fusions = 0
        self.recording_changed = Event("recording_changed")
        self.analysis_changed = Event("analysis_changed")
        self.noise_terms_changed = Event("noise_terms_changed")
        self.fusion_changed = Event("fusion_changed")

    # ------------------------------------------------------------ recording
    def set_recording(self, recording: Any) -> None:
        """Open ``recording``: everything computed from or chosen for the previous one is forgotten
        here (analysis, terms, the Allan tab's range, ranges and board, the fusion's terms and
        correlation, its result) before
        ``recording_changed``; a running job's result for the previous one is dropped
        (:meth:`is_current`)."""
        self.recording = recording
        self.generation += 1
        self.analysis, self._analysis_key = None, None
        if self.noise_terms is not None and not self.noise_terms.belongs_to(recording):
            self.set_noise_terms(None)
        self.allan.clear_recording(recording)
        self.fusion.clear_recording()
        if self.fusion_result is not None:
            self.set_fusion_result(None)
        self.recording_changed.emit(recording)

    def is_current(self, generation: int) -> bool:
        """Whether a job started at ``generation`` is still of the open recording."""
        return generation == self.generation

    # ------------------------------------------------------------- analysis
    def analysis_for(self, recording: Any, request: AnalysisRequest) -> Any:
        """The stored analysis if it is of ``recording`` with ``request``, else None."""
        if self.analysis is not None and self._analysis_key == self._key(recording, request):
            return self.analysis
        return None

    def set_analysis(self, recording: Any, request: AnalysisRequest, analysis: Any) -> None:
        """Store the analysis of ``recording`` with ``request`` (a finished job's result).

        Unless a view publishes the terms it shows (``allan.terms_publisher``, the Allan tab), the
        analysis' terms as that tab would first show them (``allan.fit_mode``, seeded ranges) are
        published before ``analysis_changed``, so a Fusion tab alone still gets terms.
        """
        self.request = request
        self.analysis = analysis
        self._analysis_key = self._key(recording, request)
        self.analyses += 1
        if not self.allan.terms_publisher:
            detail = request.describe(recording.rate_hz)
            self.set_noise_terms(term_set_from(analysis, self.allan.fit_mode, None, recording, detail))
        self.analysis_changed.emit(analysis)

    @staticmethod
    def _key(recording: Any, request: AnalysisRequest) -> tuple[object, ...]:
        return (id(recording), RecordingRef.of(recording), request)

    # ---------------------------------------------------------- noise terms
    def set_noise_terms(self, terms: TermSet | None) -> None:
        """The noise terms the Allan tab now shows (None: no analysis to take them from)."""
        if terms == self.noise_terms:
            return
        self.noise_terms = terms
        self.noise_terms_changed.emit(terms)

    def terms_for_fusion(self) -> TermSet | None:
        """:attr:`noise_terms` when they belong to the open recording, else None."""
        terms = self.noise_terms
        if terms is None or self.recording is None or not terms.belongs_to(self.recording):
            return None
        return terms

    # --------------------------------------------------------------- fusion
    def set_fusion_result(self, result: Any) -> None:
        self.fusion_result = result
        if result is not None:
            self.fusions += 1
        self.fusion_changed.emit(result)
