"""The :class:`Workspace`: the one place the tabs read what is open and computed, and write what
the user chose.

State and its events (each emitted with the new value, after it is stored):

- ``recording`` (an ``io.loader.Recording`` or None): ``recording_changed``. Setting a new one
  forgets the analysis, the terms computed from the old one and the fusion result.
- ``request`` (:class:`~.selection.AnalysisRequest`: range, rate, grid, detrend) and ``analysis``
  (``core.analysis.RecordingAnalysis`` of that request): ``analysis_changed``. :meth:`analysis_for`
  returns the stored analysis when recording and request are the same, so each is analysed once.
- ``noise_terms`` (:class:`~.terms.TermSet` or None: the analysis' terms as the Allan tab shows them
  in ``fit_mode``, "range" or "joint", then whatever the tab publishes): ``noise_terms_changed``.
- ``fusion_result`` (``core.fusion.pipeline.FusionResult`` or None): ``fusion_changed``.
- ``live`` (:class:`LiveState`): ``live_changed``; ``live_recording`` (the growing recording of the
  stream, re-read every few seconds): ``live_recording_changed``.
- ``allan_state`` / ``fusion_state``: the tabs' settings in session form (JSON-ready dicts, see
  :mod:`vgyro_gui.io.session`), kept here as the tabs change them so that a session is written from
  the workspace (:mod:`.session`); ``fusion_problem`` says why the Fusion settings cannot be read
  (an unreadable edited number); ``restored_allan`` / ``restored_fusion`` hold a session's until
  the tabs apply them to the recording it opens.

Counters ``analyses`` and ``fusions`` count what was computed (the tests check one analysis per
recording and settings).
"""

from __future__ import annotations

from dataclasses import dataclass

from vgyro_gui.workspace.events import Event
from vgyro_gui.workspace.selection import AnalysisRequest
from vgyro_gui.workspace.terms import RecordingRef, TermSet, term_set_from


@dataclass(frozen=True)
class LiveState:
    """The live stream as the Acquisition tab last reported it.

    ``source``: "simulated array", a port path, or "" when none; ``state``: the reader's state
    ("connecting", "connected", "reconnecting", "stopped"); ``recording_path``: the file being
    recorded, or None.
    """

    source: str = ""
    state: str = "stopped"
    recording_path: str | None = None

    @property
    def streaming(self) -> bool:
        return self.state in ("connected", "reconnecting")


class Workspace:
    """What the three tabs share (see the module docstring). Not thread-safe: change it from one
    thread (the GUI thread in the application)."""

    def __init__(self) -> None:
        self.recording = None
        self.request = AnalysisRequest()
        self.analysis = None
        self._analysis_key: tuple | None = None
        self.noise_terms: TermSet | None = None
        self.fit_mode = "range"
        #: True once a view (the Allan tab) publishes the noise terms it shows after each analysis
        self.terms_publisher = False
        self.fusion_result = None
        self.live = LiveState()
        self.live_recording = None
        self.allan_state: dict | None = None
        self.fusion_state: dict | None = None
        self.fusion_problem: str | None = None
        self.restored_allan: dict | None = None
        self.restored_fusion: dict | None = None
        self.analyses = 0
        self.fusions = 0
        self.recording_changed = Event("recording_changed")
        self.analysis_changed = Event("analysis_changed")
        self.noise_terms_changed = Event("noise_terms_changed")
        self.fusion_changed = Event("fusion_changed")
        self.live_changed = Event("live_changed")
        self.live_recording_changed = Event("live_recording_changed")

    # ------------------------------------------------------------ recording
    def set_recording(self, recording) -> None:
        """Open ``recording``: what was computed from the previous one is forgotten."""
        self.recording = recording
        self.analysis, self._analysis_key = None, None
        if self.noise_terms is not None and not self.noise_terms.belongs_to(recording):
            self.noise_terms = None
        self.fusion_result = None
        self.recording_changed.emit(recording)

    def recording_ref(self) -> RecordingRef | None:
        return None if self.recording is None else RecordingRef.of(self.recording)

    # ------------------------------------------------------------- analysis
    def analysis_for(self, recording, request: AnalysisRequest):
        """The stored analysis if it is of ``recording`` with ``request``, else None."""
        if self.analysis is not None and self._analysis_key == self._key(recording, request):
            return self.analysis
        return None

    def set_analysis(self, recording, request: AnalysisRequest, analysis) -> None:
        """Store the analysis of ``recording`` with ``request`` (a finished job's result).

        Unless a view publishes the terms it shows (:attr:`terms_publisher`, the Allan tab), the
        analysis' terms as that tab would first show them (:attr:`fit_mode`, seeded ranges) are
        published before ``analysis_changed``, so a Fusion tab alone still gets terms.
        """
        self.request = request
        self.analysis = analysis
        self._analysis_key = self._key(recording, request)
        self.analyses += 1
        if not self.terms_publisher:
            self.set_noise_terms(
                term_set_from(analysis, self.fit_mode, None, recording, request.describe(recording.rate_hz))
            )
        self.analysis_changed.emit(analysis)

    @staticmethod
    def _key(recording, request: AnalysisRequest) -> tuple:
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
    def set_fusion_result(self, result) -> None:
        self.fusion_result = result
        if result is not None:
            self.fusions += 1
        self.fusion_changed.emit(result)

    # ----------------------------------------------------------------- live
    def set_live(self, live: LiveState) -> None:
        if live != self.live:
            self.live = live
            self.live_changed.emit(live)

    def set_live_recording(self, recording) -> None:
        self.live_recording = recording
        self.live_recording_changed.emit(recording)

    # ---------------------------------------------------------- tab states
    def set_allan_state(self, state: dict) -> None:
        self.allan_state = state

    def set_fusion_state(self, state: dict | None, problem: str | None = None) -> None:
        """The Fusion tab's settings in session form, or ``problem``: why they cannot be read now."""
        self.fusion_state, self.fusion_problem = state, problem
