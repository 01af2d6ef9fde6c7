"""Shared set-up of the Fusion tab tests: the bundled sample recording and a tab that has fused it."""

from __future__ import annotations

from dataclasses import replace

from vgyro_gui import assets
from vgyro_gui.core.noise.terms import Coefficient, NoiseTerms
from vgyro_gui.core.recording import Recording
from vgyro_gui.gui.fusion.tab import FusionTab
from vgyro_gui.io.loader import load_recording
from vgyro_gui.workspace.terms import RecordingRef, TermSet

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


def quick_tab(qtbot) -> tuple[FusionTab, Recording]:
    """A shown FusionTab that has run on the sample's first 1,500 samples (a quick run), with the
    sample's own noise levels (its comments) published as the Allan tab would: no estimation."""
    tab = FusionTab()
    qtbot.addWidget(tab)
    tab.resize(1280, 760)
    tab.show()
    full = sample_recording()
    rec = replace(full, t=full.t[:1500], gyros=full.gyros[:1500], host_t=None, seq=None)
    values = {"quantization": (0.001, "deg"), "angle_random_walk": (0.315, "deg/h^0.5"),
              "bias_instability": (7.8, "deg/h"), "rate_random_walk": (100.0, "deg/h^1.5"),
              "rate_ramp": (None, "deg/h^2")}  # fmt: skip
    terms = NoiseTerms(
        **{k: Coefficient(v, None if v is None else 0.0, None, u) for k, (v, u) in values.items()}
    )
    tab.workspace.set_noise_terms(TermSet(rec.names, (terms,) * 3, "file", RecordingRef.of(rec)))
    with qtbot.waitSignal(tab.fusion_finished, timeout=RUN_TIMEOUT_MS):
        tab.set_recording(rec)
    return tab, rec


def drawn_points(curve) -> int:
    """The points a live curve shows (0 before its first redraw: the timer draws after the filters ran)."""
    x, _ = curve.getOriginalDataset()
    return 0 if x is None else len(x)


def outputs_of(tab: FusionTab):
    """The tab's last run again in core with its outputs kept (the tab keeps none: it draws from the levels
    its worker built), on the same samples, terms and correlation."""
    from vgyro_gui.core.fusion.pipeline import fuse

    r = tab.last_run
    options = replace(tab.state.settings.options(), keep_further=False)
    return fuse(tab._input.data[: r.samples], r.rate_hz, r.names, options, r.terms, correlation=r.correlation)
