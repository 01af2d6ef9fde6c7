"""Shared set-up of the Fusion tab tests: the bundled sample recording and a tab that has fused it."""

from __future__ import annotations

from vgyro_gui import assets
from vgyro_gui.gui.fusion.tab import FusionTab
from vgyro_gui.io.loader import Recording, load_recording

#: a run on the whole sample (18,000 samples x 3 gyros) takes a few seconds on a loaded machine
RUN_TIMEOUT_MS = 60_000


def sample_recording() -> Recording:
    return load_recording(assets.resource_path(assets.SAMPLE_RECORDING))


def fused_tab(qtbot, preset: str | None = None) -> FusionTab:
    """A shown FusionTab that has run on the sample recording (optionally with a sample preset)."""
    tab = FusionTab()
    qtbot.addWidget(tab)
    tab.resize(1280, 760)
    tab.show()
    if preset is not None:
        tab.params.samples_preset.setCurrentText(preset)
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.set_recording(sample_recording())
    return tab
