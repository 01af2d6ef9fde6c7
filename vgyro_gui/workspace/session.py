"""Sessions from and into the workspace (the document is :mod:`vgyro_gui.io.session`'s).

:func:`session_document` writes what the workspace holds: the recording (path, units and data type as
read, or a ROS bag's topics), the Allan tab's and the Fusion tab's settings in session form (kept in the
workspace as the tabs change them), and the results as a record of what was seen (the analysis' size,
the noise terms with their source, the last fusion's metrics). :func:`restore` puts a session's settings
in the workspace for the tabs to apply when its recording opens.
"""

from __future__ import annotations

from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.errors import DataError
from vgyro_gui.io.results import format_coefficient, fusion_to_json
from vgyro_gui.io.rosbag import rostopics_of


def session_document(workspace) -> dict:
    """The session document of ``workspace`` (``io.session.save_session`` validates and writes it).

    Raises
    ------
    DataError
        Nothing to save (no recording file open), or Fusion parameters that cannot be read.
    """
    ws = workspace
    recording = ws.recording
    if recording is None or recording.path is None:
        raise DataError("nothing to save yet: open a recording file first (a session names its file)")
    if ws.fusion_problem is not None:
        raise DataError(f"cannot save the session: Fusion parameters: {ws.fusion_problem}")
    if ws.allan_state is None or ws.fusion_state is None:
        raise DataError("nothing to save yet: wait until the recording is analysed")
    terms = ws.noise_terms if ws.noise_terms is not None and ws.noise_terms.belongs_to(recording) else None
    results = {
        "allan": None
        if ws.analysis is None or terms is None
        else {
            "samples": ws.analysis.samples,
            "rate_hz": ws.analysis.rate_hz,
            "fit_mode": ws.fit_mode,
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
    topics = rostopics_of(recording)
    read_as = (
        {"topics": list(topics)} if topics else {"units": recording.units, "data_type": recording.data_type}
    )
    return {
        "recording": {"path": str(recording.path), **read_as},
        "allan": ws.allan_state,
        "fusion": ws.fusion_state,
        "results": results,
    }


def restore(workspace, state: dict) -> None:
    """Hold a loaded session's tab settings in ``workspace`` until its recording opens."""
    workspace.restored_allan = state["allan"]
    workspace.restored_fusion = state["fusion"]
