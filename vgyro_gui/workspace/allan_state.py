"""The Allan tab's state in the workspace: the fit mode whose terms are published, and the tab's
settings in session form (the session's ``allan`` object, see :mod:`vgyro_gui.io.session`).

The analysis itself, its request and the terms published are the :class:`~.model.Workspace`'s (the
Fusion tab reads them too). No Qt here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

#: the fit modes whose terms the tab publishes: slope fits over ranges, or the joint fit
FIT_MODES = ("range", "joint")


@dataclass
class AllanState:
    """What the Allan tab shares.

    Attributes
    ----------
    fit_mode : a key of :data:`FIT_MODES`: the terms published are the slope fits' or the joint fit's.
    terms_publisher : True once a view (the Allan tab) publishes the terms it shows after each
        analysis; until then the workspace publishes the analysis' seeded terms itself.
    settings : the tab's controls, fit ranges and deviation in session form (None before the first
        analysis is asked for).
    restored : a session's ``allan`` object, held until the recording it names opens.
    """

    fit_mode: str = "range"
    terms_publisher: bool = False
    settings: dict[str, Any] | None = None
    restored: dict[str, Any] | None = None

    def take_restored(self) -> dict[str, Any] | None:
        """The session's settings to apply to the recording opening (once), or None."""
        restored, self.restored = self.restored, None
        if restored is not None:
            self.fit_mode = restored.get("mode", self.fit_mode)
        return restored
