"""The live plots' time axis (the bottom one): ticks and labels laid out once for a strip of time
three views wide, then only moved while the view scrolls.

pyqtgraph's :class:`~pyqtgraph.AxisItem` makes its whole picture again at every change of range:
tick levels, ~60 ticks as ``Point`` pairs, the label strings, a text measurement per label
(``generateDrawSpecs``), then a ``QPicture`` recorded and played. A live plot scrolls at every
redraw, so that was a third of the GUI thread's work at 24 gyros (round 11's profile: 2.3 ms of
a 12.8 ms redraw at 1600 px). Scrolling changes nothing of that but where the ticks fall on
screen: :class:`TimeAxis` keeps, for as long as the view's span and the axis's geometry stay the
same and the view stays inside the strip (:class:`TickStrip`: one view's width either side), the
tick values of each level, their pens and the labels' strings and sizes; a paint maps those
values to pixels and draws them. A minute of scrolling a 60 s view costs one strip.

The result is pyqtgraph's own: the same spacing (``tickSpacing``), strings (``tickStrings``), pens,
tick lengths, text offsets, the same rule for which levels get labels (``textFillLimits``, decided
once per strip on the view the strip was made for, where pyqtgraph decides again at every scroll
and can make a level's labels blink as one tick enters or leaves), and labels that do not fit
wholly inside the axis are left out, as pyqtgraph does. A log axis and ticks set by hand
(``setTicks``) are painted by pyqtgraph itself; ``stopAxisAtTick`` is not honoured (the live plots
use neither), and the axis is a bottom one. A change of
style, font, pen or size clears pyqtgraph's ``picture``, and so the strip: made again at the next
paint. The stacked plots above the bottom one take their time grid from :meth:`TimeAxis.grid_levels`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QLineF, QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QPainter, QPen, QPicture

#: the strip's margin either side of the view it is made for, in view widths: it serves a scroll
#: of that much before it is made again (once a minute for a 60 s view), at three views' labels
STRIP_MARGIN_VIEWS = 1.0
#: the view's span may differ from the strip's by this fraction and still be the same (following,
#: the span is ``x1 - (x1 - window)``, exact to a few units of the last place)
SPAN_TOLERANCE = 1e-9
_TEXT_FLAGS = Qt.AlignmentFlag.AlignHCenter | Qt.AlignmentFlag.AlignTop | Qt.TextFlag.TextDontClip
_MEASURE_FLAGS = Qt.AlignmentFlag.AlignCenter


@dataclass
class TickStrip:
    """What :class:`TimeAxis` draws for views of ``span`` seconds inside ``[lo, hi]`` s on an axis of
    ``geometry`` (its rect and its ticks' rect, px).

    ``ticks``: per level, its pen, tick length (px) and values (s); ``labels``: values (s), widths
    and heights (px) and strings of the labelled ticks; ``font``: the one they were measured in."""

    span: float
    lo: float
    hi: float
    geometry: tuple
    ticks: list[tuple[QPen, float, np.ndarray]]
    labels: tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]
    font: QFont

    def serves(self, x0: float, x1: float, geometry: tuple) -> bool:
        """Whether the view ``[x0, x1]`` s, on an axis of ``geometry``, is drawn from this strip."""
        same_span = abs((x1 - x0) - self.span) <= SPAN_TOLERANCE * self.span
        return same_span and geometry == self.geometry and self.lo <= x0 and x1 <= self.hi


class TimeAxis(pg.AxisItem):
    """A bottom axis whose ticks and labels are laid out once per :class:`TickStrip` (see the module)."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("bottom", **kwargs)
        self.strip: TickStrip | None = None
        self.strips_made = 0  # how many times the layout was made (a scroll within a strip makes none)
        self._sizes: dict[tuple[str, str], tuple[float, float]] = {}  # (font, string): width, height px

    def setRange(self, mn: float, mx: float) -> None:  # noqa: N802 (pyqtgraph's name)
        """The range shown, s: a scroll repaints from the strip (pyqtgraph would lay it all out again);
        with the automatic SI prefix (which can change with the range) as pyqtgraph does."""
        if self.autoSIPrefix:
            super().setRange(mn, mx)
            return
        if not math.isfinite(mn) or not math.isfinite(mx):
            raise ValueError(f"Not setting range to [{mn}, {mx}]")
        self.range = [mn, mx]
        self.update()

    # -- layout ------------------------------------------------------------------------------------

    def _geometry(self) -> tuple[QRectF, QRectF] | None:
        """The axis's rect and its ticks' (the linked view's, when the grid is drawn across it), in
        the axis's coordinates; None while it has no size."""
        bounds = self.mapRectFromParent(self.geometry())
        view = self.linkedView()
        ticks = (
            bounds if view is None or self.grid is False else view.mapRectToItem(self, view.boundingRect())
        )
        return (bounds, ticks) if bounds.width() > 0 else None

    def current_strip(self) -> TickStrip | None:
        """The strip the present view is drawn from, made now if it needs to be (None: no size, or an
        empty range)."""
        geometry = self._geometry()
        x0, x1 = sorted(float(v) for v in self.range)
        if geometry is None or not x1 > x0:
            return None
        key = tuple(r.getRect() for r in geometry)
        if self.picture is None or self.strip is None or not self.strip.serves(x0, x1, key):
            self.strip = self._make_strip(x0, x1, geometry[0].width(), key)
            self.strips_made += 1
            self.picture = QPicture()  # not None: valid until pyqtgraph clears it (style, size, font)
        return self.strip

    def _make_strip(self, x0: float, x1: float, length_px: float, geometry: tuple) -> TickStrip:
        span = x1 - x0
        lo, hi = x0 - STRIP_MARGIN_VIEWS * span, x1 + STRIP_MARGIN_VIEWS * span
        levels = self.tickSpacing(x0 * self.scale, x1 * self.scale, length_px)
        spacings = [spacing / self.scale for spacing, _ in levels]
        values = [v / self.scale for v in level_values(levels, lo * self.scale, hi * self.scale)]
        in_view = [int(np.count_nonzero((v >= x0) & (v <= x1))) for v in values]
        pens = tick_pens(self, in_view, length_px)
        ticks = [
            (pen, self.style["tickLength"] / (i * 0.5 + 1.0), v)
            for i, (pen, v) in enumerate(zip(pens, values))
        ]
        font = self.style["tickFont"] or _default_font()
        labels = self._labels(spacings, values, span, length_px, font)
        return TickStrip(span, lo, hi, geometry, ticks, labels, font)

    def _labels(
        self, spacings: list[float], values: list[np.ndarray], span: float, length_px: float, font: QFont
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
        """The labelled ticks of the strip: level 0 always, each finer one while the labels leave
        room by pyqtgraph's ``textFillLimits`` wherever the view scrolls to: the most labels a view
        of ``span`` s can hold down to that level, each as wide as the widest, over ``length_px``
        (pyqtgraph counts the labels of each view anew, and a level's labels blinked on and off as
        one entered or left). The axis's height follows their text."""
        chosen_v, chosen_w, chosen_h, chosen_s = [], [], [], []
        widest = tallest = 0.0
        most_shown = 0  # the most labels of the levels taken a view can show
        if not self.style["showValues"]:
            return np.array([]), np.array([]), np.array([]), []
        for i in range(min(len(values), self.style["maxTextLevel"] + 1)):
            strings = self.tickStrings(list(values[i]), self.autoSIPrefixScale * self.scale, spacings[i])
            if not strings:
                continue
            sizes = np.array([self._text_size(s, font) for s in strings]).reshape(-1, 2)
            widest = max(widest, float(sizes[:, 0].max()))
            most = math.floor(span / spacings[i]) + 1  # ticks of this level and the coarser ones in a view
            if i > 0:
                fill = most * widest / length_px
                if any(most_shown >= n and fill >= limit for n, limit in self.style["textFillLimits"]):
                    break
            tallest = max(tallest, float(sizes[:, 1].max()))
            most_shown = most
            chosen_v.append(values[i])
            chosen_w.append(sizes[:, 0])
            chosen_h.append(sizes[:, 1])
            chosen_s.extend(strings)
        self._updateMaxTextSize(tallest)
        if not chosen_v:
            return np.array([]), np.array([]), np.array([]), []
        return np.concatenate(chosen_v), np.concatenate(chosen_w), np.concatenate(chosen_h), chosen_s

    @property
    def label_levels(self) -> int:
        """How many tick levels (coarsest first) the present strip labels."""
        strip = self.current_strip()
        if strip is None or not strip.labels[3]:
            return 0
        values = strip.labels[0]
        return sum(1 for _, _, level in strip.ticks if np.isin(level, values).any())

    def _text_size(self, text: str, font: QFont) -> tuple[float, float]:
        """``text``'s width and height in ``font``, px, measured as pyqtgraph does (its height * 0.8),
        once per string and font."""
        key = (font.key(), text)
        size = self._sizes.get(key)
        if size is None:
            picture = QPicture()
            painter = QPainter(picture)
            painter.setFont(font)
            rect = painter.boundingRect(QRectF(0, 0, 100, 100), _MEASURE_FLAGS, text)
            painter.end()
            size = self._sizes[key] = (rect.width(), rect.height() * 0.8)
        return size

    # -- drawing -----------------------------------------------------------------------------------

    def grid_levels(self) -> list[tuple[QPen, list[float]]]:
        """Per tick level, its pen and the tick times (s) in the view: the grid lines of the plots
        stacked above, which have no time axis of their own."""
        strip = self.current_strip()
        if strip is None:
            return []
        x0, x1 = sorted(self.range)
        return [(pen, v[(v >= x0) & (v <= x1)].tolist()) for pen, _, v in strip.ticks]

    def label_specs(self) -> list[tuple[QRectF, str]]:
        """The labels drawn in the present view: their rect (the axis's coordinates, px) and text."""
        strip = self.current_strip()
        if strip is None:
            return []
        values, widths, heights, strings = strip.labels
        rects = self._label_rects(values, widths, heights)
        fits = self._fitting(values, widths, heights)
        return [(rect, text) for rect, text, fit in zip(rects, strings, fits) if fit]

    def _label_rects(self, values: np.ndarray, widths: np.ndarray, heights: np.ndarray) -> list[QRectF]:
        """The rects of labels of ``widths`` x ``heights`` px centred under the times ``values`` (s)."""
        bounds, _ = self._geometry()
        top = bounds.top() + max(0, self.style["tickLength"]) + self.style["tickTextOffset"][1]
        xs = self._pixels(values, bounds).tolist()
        return [QRectF(x - w / 2.0, top, w, h) for x, w, h in zip(xs, widths.tolist(), heights.tolist())]

    def _fitting(self, values: np.ndarray, widths: np.ndarray, heights: np.ndarray) -> list[bool]:
        """Whether each label lies wholly inside the axis as the view stands (pyqtgraph drops the
        others: a label cut at the edge misreads)."""
        box = self.boundingRect()
        return [(box & rect) == rect for rect in self._label_rects(values, widths, heights)]

    def _pixels(self, values: np.ndarray, bounds: QRectF) -> np.ndarray:
        """Where the times ``values`` (s) fall on the axis, px from its left (pyqtgraph's mapping)."""
        r0, r1 = self.range
        scale = bounds.width() / (r1 - r0) if r1 != r0 else 1.0
        return np.asarray(values, dtype=float) * scale - r0 * scale

    def paint(self, p: QPainter, *args: object) -> None:
        """The axis line, the ticks (across the view: the grid) and the labels, from the strip."""
        if self.logMode or self._tickLevels is not None:  # pyqtgraph's own, made again at each change
            self.picture = None
            super().paint(p, *args)
            return
        strip = self.current_strip()
        if strip is None:
            return
        bounds, tick_rect = self._geometry()
        p.save()
        p.setRenderHint(QPainter.RenderHint.Antialiasing, False)
        p.setRenderHint(QPainter.RenderHint.TextAntialiasing, True)
        p.setPen(self.pen())
        p.drawLine(bounds.topLeft() + QPointF(-1.0, 1.0), bounds.topRight() + QPointF(1.0, 1.0))
        start, stop = tick_rect.top(), bounds.top()
        for pen, length, values in strip.ticks:
            xs = self._pixels(values, bounds)
            xs = xs[(xs >= 0.0) & (xs <= bounds.width())]
            end = stop + (length if self.grid is False else 0.0)
            p.setPen(pen)
            p.drawLines([QLineF(x, start, x, end) for x in xs.tolist()])
        p.setFont(strip.font)
        p.setPen(self.textPen())
        p.setClipRect(self.boundingRect().toAlignedRect())
        for rect, text in self.label_specs():
            p.drawText(rect, _TEXT_FLAGS, text)
        p.restore()


def level_values(levels: list[tuple[float, float]], lo: float, hi: float) -> list[np.ndarray]:
    """The ticks in ``[lo, hi]`` of each level (``tickSpacing``'s (spacing, offset), coarsest first),
    each without the values of the coarser ones (within a hundredth of its spacing), as pyqtgraph's
    ``tickValues``."""
    ticks, seen = [], np.array([])
    for spacing, offset in levels:
        first, last = math.ceil((lo - offset) / spacing), math.floor((hi - offset) / spacing)
        values = np.arange(first, last + 1) * spacing + offset  # whole multiples: the same at every strip
        close = np.isclose(seen, values[:, np.newaxis], rtol=0, atol=spacing * 0.01).any(axis=-1)
        values = values[~close]
        seen = np.concatenate([seen, values])
        ticks.append(values)
    return ticks


def tick_pens(axis: pg.AxisItem, counts: list[int], length_px: float) -> list[QPen]:
    """The pens of ``axis``'s tick levels with ``counts`` ticks each in view, over ``length_px``
    pixels: its tick pen, fainter for the finer levels, and when it draws a grid for denser ticks too
    (pyqtgraph's ``generateDrawSpecs``; ``tickAlpha`` when its style sets one)."""
    pens = []
    for i, count in enumerate(counts):
        alpha = axis.style["tickAlpha"]
        if alpha is None:
            alpha = 255 / (i + 1)
            if axis.grid is not False:
                alpha *= axis.grid / 255.0 * min(1.0, max(0.0, 0.05 * length_px / (count + 1)))
        elif isinstance(alpha, float):
            alpha = min(255, max(0, round(alpha * 255)))
        pen = QPen(axis.tickPen())
        colour = QColor(pen.color())
        colour.setAlpha(int(alpha))
        pen.setColor(colour)
        pens.append(pen)
    return pens


def _default_font() -> QFont:
    """The font pyqtgraph's axis text gets without a tick font: a fresh painter's."""
    picture = QPicture()
    painter = QPainter(picture)
    font = QFont(painter.font())
    painter.end()
    return font
