"""Draws a fusion's partial outputs at a bounded share of the GUI thread.

The filters hand over their outputs after every block: about 45 blocks a filter on an 8 h record, each
drawing ~60 ms there (the previews, seven curves), 5.4 s of the GUI thread while the filters ran (measured,
``tests/benchmarks/bench_open_to_results.py`` under cProfile), holding the GIL their workers need on a
2-core machine. :class:`PartialPacer` draws the newest partial at once when it may, and otherwise keeps it
until the draw before has been followed by ``1 / PREVIEW_SHARE - 1`` times its own duration of rest: the
previews then take at most :data:`PREVIEW_SHARE` of the GUI thread while a draw takes up to 0.125 s
(:data:`MAX_REST_S` caps the rest, so that the first draw of a run, which builds the plots, does not hide a
short run's partials). A partial that a newer one replaces is not lost: each holds the outputs so far, and the
previews read only what they have not read yet (:mod:`~vgyro_gui.gui.fusion.preview`).
"""

from __future__ import annotations

import time
from collections.abc import Callable

from PySide6.QtCore import QObject, QTimer

#: largest share of the GUI thread's time the partial previews may take while the filters run
PREVIEW_SHARE = 0.2
#: longest rest after a draw, s (the first draw of a run builds the plots: its rest would hide the rest of a
#: short run's partials)
MAX_REST_S = 0.5


class PartialPacer(QObject):
    """Calls ``draw(partial)`` for the partials :meth:`offer` gets, at most :data:`PREVIEW_SHARE` of the time.

    ``still_wanted()`` is asked before a kept partial is drawn (False once its run has ended or another
    started: the kept one is dropped)."""

    def __init__(self, draw: Callable[[object], None], still_wanted: Callable[[], bool], parent=None) -> None:
        super().__init__(parent)
        self._draw, self._still_wanted = draw, still_wanted
        self._kept: object | None = None
        self._rest = QTimer(self)
        self._rest.setSingleShot(True)
        self._rest.timeout.connect(self._draw_kept)

    def offer(self, partial: object) -> None:
        """Draw ``partial`` now, or keep it (replacing any kept one) for when the rest is over."""
        self._kept = partial
        if not self._rest.isActive():
            self._draw_kept()

    def drop(self) -> None:
        """Forget the kept partial (its run ended or was replaced)."""
        self._kept = None
        self._rest.stop()

    def _draw_kept(self) -> None:
        partial, self._kept = self._kept, None
        if partial is None or not self._still_wanted():
            return
        start = time.perf_counter()
        self._draw(partial)
        spent = time.perf_counter() - start
        rest = min(MAX_REST_S, spent * (1 / PREVIEW_SHARE - 1))
        self._rest.start(max(0, round(1000 * rest)))
