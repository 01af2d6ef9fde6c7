"""The one Allan analysis of the workspace's recording, run in a worker for whichever tab asks first.

The Allan tab asks with its controls' request; the Fusion tab asks only when no analysis of the open
recording is stored or running (it needs the noise terms), with the workspace's current request. A
request equal to the stored analysis' or to the running one starts nothing, so opening a recording
analyses it once. The result goes to :meth:`Workspace.set_analysis`, whose events the tabs follow;
the result of a job started for a recording closed since (an older workspace generation) is dropped.
A live analysis (the Acquisition tab's stream) runs in the service's
:class:`~vgyro_gui.core.analysis_process.AnalysisProcess`, a file's in the window's process.
"""

from __future__ import annotations

from PySide6.QtCore import QObject, Signal

from vgyro_gui.core.analysis import analyze_recording, available_cores
from vgyro_gui.core.analysis_process import AnalysisProcess
from vgyro_gui.core.gridded import find_all
from vgyro_gui.core.progress import report
from vgyro_gui.gui.allan.drift_preview import gyro_drift
from vgyro_gui.gui.workers import TaskRunner
from vgyro_gui.workspace.model import Workspace
from vgyro_gui.workspace.selection import AnalysisRequest, select_range


def read_recording(path, progress=None, **how):
    """``io.sources.open_recording(path, progress=progress, **how)`` for a loading worker, with the
    recording's spikes, motion and stuck samples found there too (side by side,
    :func:`~vgyro_gui.core.gridded.find_all`): the Fusion tab's input and the analysis both ask for them
    first, and the Fusion tab asks on the GUI thread (about 1 s for 8 h x 3 gyros one after the other:
    spikes 0.5, motion 0.3, stuck 0.2); so are the Allan tab's drift means (1 s of the GUI thread for
    12 h x 3 at 1 kHz)."""
    from vgyro_gui.io.sources import open_recording

    recording = open_recording(path, progress=progress, **how)
    report(progress, 1.0)  # a Cancel during the checks after the last byte stops here
    find_all(recording)
    gyro_drift(recording)
    return recording


def live_analysis_cores() -> int:
    """The cores a live analysis may use: all but one (at least one), which is left to the stream's
    own work (the port's reader, the recorder, the live fusion, the plots' redraw). On 2 cores a live
    analysis of 24 gyros at 1 kHz ran its gyros on both for half of the time (:mod:`.analysis_pacer`),
    and the redraw then waited for a core."""
    return max(1, available_cores() - 1)


def analysis_job(recording, request: AnalysisRequest, live_process: AnalysisProcess | None = None):
    """The worker job: ``analyze_recording`` of the requested range at the requested rate; a live
    one in ``live_process`` (:mod:`vgyro_gui.core.analysis_process`) on :func:`live_analysis_cores`
    (the same numbers)."""

    def run(progress):
        part = select_range(recording, request.t_start, request.t_stop, request.rate_hz)
        if live_process is not None:
            return live_process.analyse(part, request.settings(), progress, live_analysis_cores())
        return analyze_recording(part, request.settings(), progress)

    return run


class AnalysisService(QObject):
    """Runs the workspace's analyses (see the module docstring).

    Signals
    -------
    progress(float), running_changed(bool), cancelled() : of the running analysis.
    failed(str, bool) : the message, and whether the request was a live one (its failures are quiet).
    """

    progress = Signal(float)
    running_changed = Signal(bool)
    failed = Signal(str, bool)
    cancelled = Signal()

    def __init__(self, workspace: Workspace, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.workspace = workspace
        #: the running job: (recording, request, live, the workspace's generation when it started)
        self._job: tuple[object, AnalysisRequest, bool, int] | None = None
        self._runner = TaskRunner(self)
        self._live_process = AnalysisProcess()  # the live analyses' (started by the first)
        self._runner.progress.connect(self.progress)
        self._runner.running_changed.connect(self.running_changed)
        self._runner.finished.connect(self._done)
        self._runner.failed.connect(lambda message: self.failed.emit(message, self.job_is_live()))
        self._runner.cancelled.connect(self.cancelled)

    @property
    def running(self) -> bool:
        return self._runner.running

    def running_for(self, recording) -> bool:
        """Whether an analysis of ``recording`` is running."""
        return self.running and self._job is not None and self._job[0] is recording

    def request(self, recording, request: AnalysisRequest, live: bool = False) -> bool:
        """Analyse ``recording`` with ``request`` unless that analysis is stored or running; True when
        a job was started. A stored one is handed to the workspace again (its views redraw)."""
        stored = self.workspace.analysis_for(recording, request)
        if stored is not None:
            self.workspace.analysis_changed.emit(stored)
            return False
        job = self._job
        if self.running and job is not None and job[0] is recording and job[1] == request:
            return False
        self.workspace.request = request
        self._job = (recording, request, live, self.workspace.generation)
        self._runner.submit(analysis_job(recording, request, self._live_process if live else None))
        return True

    @property
    def live_process_pid(self) -> int | None:
        """The process id of the live analyses' process while it runs (None before the first)."""
        return self._live_process.pid

    def cancel(self) -> None:
        self._runner.cancel()

    def shutdown(self) -> None:
        self._runner.shutdown()
        self._live_process.shutdown()

    def job_is_live(self) -> bool:
        """Whether the last job started (running or not) was a live one."""
        return bool(self._job and self._job[2])

    def _done(self, analysis) -> None:
        recording, request, live, generation = self._job
        if not live and not self.workspace.is_current(generation):
            return  # of a recording closed since: dropped (the live one follows the stream instead)
        self.workspace.set_analysis(recording, request, analysis)
