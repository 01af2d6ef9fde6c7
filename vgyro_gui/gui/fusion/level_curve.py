"""A plot curve drawn from :class:`~vgyro_gui.gui.fusion.peak_levels.PeakLevels`: the bins in view at the
plot's pixel width, drawn again when the view moves or the plot is resized.

The GUI thread then reads a few thousand values a redraw whatever the record's length (the levels were
built in the fusion's worker). While the view follows the data (x auto-range on, as after a run) the
whole record is drawn, so that the auto-range sees all of it; once the user zooms or pans, the bins in
view. A curve can have several sources (:meth:`LevelCurve.set_levels`): the first whose span holds the
whole view is drawn, the last (the whole record) otherwise: the ARMA page keeps the samples of its
window as they are.
"""

from __future__ import annotations

from collections.abc import Callable

import pyqtgraph as pg

from vgyro_gui.gui.fusion.peak_levels import PeakLevels

#: the width assumed for a plot not laid out yet (a page never shown), pixels
DEFAULT_PIXELS = 1600
#: narrower than this, a plot is taken as not laid out yet, pixels
LEAST_PIXELS = 50


class LevelCurve:
    """Draws ``item`` (a curve already in its plot) through ``draw(item, t, y)`` from the levels given."""

    def __init__(self, item: pg.PlotDataItem, draw: Callable[[pg.PlotDataItem, object, object], None]):
        self.item, self._draw = item, draw
        self._sources: tuple[PeakLevels, ...] = ()
        self._drawn: tuple | None = None  # (source, x0, x1, pixels) last drawn
        item.setDownsampling(auto=False)  # at most about two points a pixel already
        item.setClipToView(False)
        view = item.getViewBox()
        view.sigXRangeChanged.connect(self.update)
        view.sigResized.connect(self.update)

    @property
    def sources(self) -> tuple[PeakLevels, ...]:
        return self._sources

    def set_levels(self, *sources: PeakLevels) -> None:
        """Draw from ``sources`` (see the module docstring); none: stop following the view (the caller
        draws the item itself)."""
        self._sources, self._drawn = sources, None
        self.update()

    def refresh(self) -> None:
        """Draw again (the levels have grown: a preview)."""
        self._drawn = None
        self.update()

    def update(self, *_signal_args) -> None:
        """Draw the bins in view, unless they are the ones drawn."""
        if not self._sources:
            return
        view = self.item.getViewBox()
        width = int(view.width())
        pixels = width if width >= LEAST_PIXELS else DEFAULT_PIXELS
        whole = self._sources[-1]
        if view.autoRangeEnabled()[0]:
            x0, x1 = whole.t0, whole.end_s
        else:
            x0, x1 = view.viewRange()[0]
        source = next((s for s in self._sources if s.t0 <= x0 and x1 <= s.end_s), whole)
        key = (id(source), x0, x1, pixels)
        if key == self._drawn:
            return
        self._drawn = key
        self._draw(self.item, *source.view(x0, x1, pixels))
