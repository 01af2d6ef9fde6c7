"""Shared set-up of the Allan tab tests: the sample recording and a shown tab that is shut down."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache

from vgyro_gui import assets
from vgyro_gui.core.recording import Recording
from vgyro_gui.gui.allan.tab import AllanTab
from vgyro_gui.io.loader import load_recording

#: an analysis of the sample (18,000 samples x 3 gyros) takes about a second on a loaded machine
ANALYSIS_TIMEOUT_MS = 30_000


@lru_cache(maxsize=1)
def sample_recording() -> Recording:
    return load_recording(assets.resource_path(assets.SAMPLE_RECORDING))


@contextmanager
def shown_tab(qtbot) -> Iterator[AllanTab]:
    """A shown AllanTab at the screenshot size; its workers are stopped at the end."""
    tab = AllanTab()
    qtbot.addWidget(tab)
    tab.resize(1280, 760)
    tab.show()
    try:
        yield tab
    finally:
        tab.shutdown()


def analyse(qtbot, tab: AllanTab, recording: Recording) -> None:
    """Give ``tab`` the recording and wait until its analysis and first fits are drawn."""
    with qtbot.waitSignal(tab.analysis_ready, timeout=ANALYSIS_TIMEOUT_MS):
        tab.set_recording(recording)
    wait_fits(qtbot, tab)


def wait_fits(qtbot, tab: AllanTab) -> None:
    qtbot.waitUntil(lambda: not tab.fit_panel.fitter.running, timeout=ANALYSIS_TIMEOUT_MS)
