"""The Allan tab's analysis of a recording's accelerometer axes, in a worker of its own.

The workspace's analysis (:class:`~vgyro_gui.gui.analysis_service.AnalysisService`) is the gyros':
the Fusion tab takes its noise terms from it, so the accelerometers' never replaces it. This runner
analyses the ``acc*`` channels (m/s^2) with the tab's request
(:func:`vgyro_gui.core.analysis.analyze_channels`: the gyros' gap, spike and fit policy) and keeps
the last result with what it was of: the same request again starts nothing (:meth:`analysis_for`),
and the Kalibr export reads the stored analysis. The newest request wins; a result for a recording
closed since (another ``generation`` of the workspace) is dropped.
"""

from __future__ import annotations

from PySide6.QtCore import QObject, Signal

from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.workspace.selection import AnalysisRequest, select_range


def channel_job(recording, request: AnalysisRequest, names: tuple[str, ...]):
    """The worker job: ``analyze_channels`` of the accelerometers ``names`` over the requested range
    at the requested rate."""

    def run(progress):
        from vgyro_gui.core.analysis import analyze_channels

        part = select_range(recording, request.t_start, request.t_stop, request.rate_hz)
        return analyze_channels(part, names, request.settings(), progress)

    return run


class ChannelAnalysis(QObject):
    """Runs and keeps the accelerometers' analysis (see the module docstring).

    Signals
    -------
    progress(float), running_changed(bool), cancelled(), failed(str) : of the running job.
    finished(RecordingAnalysis) : a new analysis, stored (:attr:`analysis`).
    """

    progress = Signal(float)
    running_changed = Signal(bool)
    failed = Signal(str)
    cancelled = Signal()
    finished = Signal(object)

    def __init__(self, workspace, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.workspace = workspace
        self.analysis = None
        self._key: tuple | None = None
        self._job: tuple | None = None
        self._runner = TaskRunner(self)
        self._runner.progress.connect(self.progress)
        self._runner.running_changed.connect(self.running_changed)
        self._runner.failed.connect(self.failed)
        self._runner.cancelled.connect(self.cancelled)
        self._runner.finished.connect(self._done)

    @property
    def running(self) -> bool:
        return self._runner.running

    def analysis_for(self, recording, request: AnalysisRequest, names) -> object | None:
        """The stored analysis if it is of ``recording``'s ``names`` with ``request``, else None."""
        key = (id(recording), request, tuple(names))
        return self.analysis if self.analysis is not None and self._key == key else None

    def request(self, recording, request: AnalysisRequest, names) -> bool:
        """Analyse ``recording``'s accelerometers ``names`` unless that analysis is stored (then it is
        handed out again with ``finished``) or running; True when a job was started."""
        key = (id(recording), request, tuple(names))
        if self.analysis_for(recording, request, names) is not None:
            self.finished.emit(self.analysis)
            return False
        if self.running and self._job is not None and self._job[0] == key:
            return False
        self._job = (key, self.workspace.generation)
        self._runner.submit(channel_job(recording, request, tuple(names)))
        return True

    def forget(self) -> None:
        """A new recording: nothing of the previous one's is kept (a running job's result is dropped
        when it arrives: it is of an older generation)."""
        self.analysis, self._key = None, None

    def cancel(self) -> None:
        self._runner.cancel()

    def shutdown(self) -> None:
        self._runner.shutdown()

    def _done(self, analysis) -> None:
        key, generation = self._job
        if not self.workspace.is_current(generation):
            return
        self.analysis, self._key = analysis, key
        self.finished.emit(analysis)
