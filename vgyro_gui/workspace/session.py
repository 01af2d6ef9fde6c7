"""Sessions from and into the workspace (the document is :mod:`vgyro_gui.io.session`'s).

:func:`session_document` writes what the workspace holds: the recording (path, units and data type as
read, or a ROS bag's topics), the per-tab states (the Allan tab's settings in session form,
:class:`~.fusion_state.FusionState`'s settings, terms and correlation), and the results as a record of
what was seen (the analysis' size, the noise terms with their source, the last fusion's metrics),
and the Allan tab's comparison set (:mod:`.comparison`: each member's file and settings).
:func:`restore` puts a session's states in the workspace; the tabs apply them when its recording opens.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.errors import DataError
from vgyro_gui.io.results import format_coefficient, fusion_to_json
from vgyro_gui.workspace.comparison import read_as

if TYPE_CHECKING:
    from vgyro_gui.workspace.model import Workspace


def session_document(workspace: Workspace) -> dict[str, Any]:
    """The session document of ``workspace`` (``io.session.save_session`` validates and writes it).

    Raises
    ------
    DataError
        Nothing to save: no recording file open, or not analysed yet.
    """
    ws = workspace
    recording = ws.recording
    if recording is None or recording.path is None:
        raise DataError("nothing to save yet: open a recording file first (a session names its file)")
    allan = ws.allan.to_session()
    if allan is None:
        raise DataError("nothing to save yet: wait until the recording is analysed")
    terms = ws.noise_terms if ws.noise_terms is not None and ws.noise_terms.belongs_to(recording) else None
    results = {
        "allan": None
        if ws.analysis is None or terms is None
        else {
            "samples": ws.analysis.samples,
            "rate_hz": ws.analysis.rate_hz,
            "fit_mode": ws.allan.fit_mode,
            "terms_source": terms.source,
            "terms_detail": terms.detail,
            "coefficients": {
                name: {t: {**g[t].to_dict(), "text": format_coefficient(g[t])} for t in TERMS}
                for name, g in zip(terms.names, terms.terms)
            },
        },
        "fusion": None
        if ws.fusion_result is None
        else {k: v for k, v in fusion_to_json(ws.fusion_result).items() if k != "allan"},
    }
    return {
        "recording": {"path": str(recording.path), **read_as(recording)},
        "allan": allan,
        "fusion": ws.fusion.to_session(),
        "results": results,
        "comparison": ws.comparison.to_session(),
    }


def restore(workspace: Workspace, state: Mapping[str, Any]) -> None:
    """Put a loaded session's tab states in ``workspace``: the Fusion settings at once, the Allan
    settings and the edited terms and correlation when its recording opens, the comparison's members
    (:attr:`~.comparison.Comparison.restored`) for the window to read (the set is emptied now)."""
    workspace.allan.restored = state["allan"]
    workspace.comparison.clear()
    workspace.comparison.restored = list(state.get("comparison", []))
    workspace.fusion.restore(state["fusion"])
