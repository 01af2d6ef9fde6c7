"""A recording's operator markers: the events marked while it was recorded (the Acquisition tab's
Mark button, ``acquisition.recorder``), read from its sidecar's ``markers`` list.

Each sidecar entry is ``{"label": str, "t": s, "host_t": s, "time": ISO}``; ``t`` is the recording's
time of the last frame written when the mark was made. The Allan tab draws them on its drift plot and
offers the stretches between them as the analysed range (:func:`marker_ranges`). No Qt here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from vgyro_gui.errors import DataError
from vgyro_gui.io.files import read_json
from vgyro_gui.io.loader import SIDECAR_MARKER, sidecar_candidates

#: the most markers read (a bench operator marks a few dozen events; more is not a sidecar of ours)
MAX_MARKERS = 10_000


@dataclass(frozen=True)
class Marker:
    """An operator's mark: its ``label`` and its time ``t_s`` [s of the recording's t]."""

    label: str
    t_s: float


def vgyro_sidecar(recording) -> tuple[dict | None, Path | None, str | None]:
    """``(document, path, note)``: the vgyro sidecar of ``recording``'s file (None for a live
    recording or a file without one; ``note`` says why one that exists was not read)."""
    path = getattr(recording, "path", None)
    for candidate in () if path is None else sidecar_candidates(Path(path)):
        if not candidate.is_file():
            continue
        try:
            document = read_json(candidate, "sidecar")
        except DataError as exc:
            return None, candidate, f"sidecar not read: {exc}"
        if isinstance(document, dict) and SIDECAR_MARKER in document:
            return document, candidate, None
    return None, None, None


def markers_of(recording) -> tuple[tuple[Marker, ...], str | None]:
    """``(markers in time order, note)`` of ``recording`` (a file's, from its vgyro sidecar; none for
    a live recording or a file without one). Entries that are not ``{label, t}`` with a finite ``t``
    are left out, and ``note`` says how many (None when every entry reads)."""
    document, path, note = vgyro_sidecar(recording)
    if document is None or path is None:
        return (), note
    return _parsed(document.get("markers"), path)


def _parsed(entries: object, source: Path) -> tuple[tuple[Marker, ...], str | None]:
    if not isinstance(entries, list):
        return (), None if entries is None else f"{source}: markers: not a list, left out"
    found = []
    for entry in entries[:MAX_MARKERS]:
        t = entry.get("t") if isinstance(entry, dict) else None
        if isinstance(t, (int, float)) and not isinstance(t, bool) and math.isfinite(t):
            found.append(Marker(str(entry.get("label", "")), float(t)))
    bad = min(len(entries), MAX_MARKERS) - len(found) + max(0, len(entries) - MAX_MARKERS)
    note = f"{source}: {bad} of {len(entries)} markers unreadable, left out" if bad else None
    return tuple(sorted(found, key=lambda m: m.t_s)), note


def marker_ranges(markers: tuple[Marker, ...], t0: float, t1: float) -> tuple[tuple[str, float, float], ...]:
    """The stretches between consecutive markers inside the record ``t0``..``t1`` [s], each
    ``(label, t_start, t_stop)``: start to the first marker, marker to marker, the last to the end
    (empty stretches left out)."""
    inside = [m for m in markers if t0 < m.t_s < t1]
    edges = [
        ("start", t0),
        *((m.label or f"marker {i + 1}", m.t_s) for i, m in enumerate(inside)),
        ("end", t1),
    ]
    return tuple((f"{a} → {b}", ta, tb) for (a, ta), (b, tb) in zip(edges, edges[1:]) if tb > ta)
