"""The characterisation report's figure: Allan deviations on log-log axes, drawn as inline SVG.

No plotting library: the report must be written wherever vgyro runs (matplotlib is not one of its
dependencies), and an SVG prints sharp at any size. :func:`allan_svg` draws each :class:`PlotCurve` as
a polyline over its 68.3 % band (a translucent polygon between ``lo`` and ``hi``), on decades with a
grid (minor lines at 2..9), in the display unit the caller scaled the values to. The legend is the
report's (HTML, so it wraps); :func:`line_swatch` draws its sample lines.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: SVG dash patterns, one per gyro in a comparison (solid first)
DASHES = ("", "6 3", "2 2", "8 3 2 3", "1 3", "10 4")
#: the figure's size in SVG units (it scales to the page's width)
WIDTH, HEIGHT = 720.0, 430.0
_LEFT, _RIGHT, _TOP, _BOTTOM = 70.0, 16.0, 14.0, 46.0
#: opacity of a curve's band
BAND_OPACITY = 0.14


@dataclass(frozen=True)
class PlotCurve:
    """One curve: ``tau`` [s], ``value`` and its bounds ``lo``, ``hi`` (display unit; None: no band),
    drawn in ``colour`` (``"#RRGGBB"``) with the SVG dash pattern ``dash`` ("" solid)."""

    label: str
    tau: np.ndarray
    value: np.ndarray
    lo: np.ndarray | None
    hi: np.ndarray | None
    colour: str
    dash: str = ""


def _decades(values: Sequence[np.ndarray]) -> tuple[int, int]:
    """The decades (powers of ten) that hold every finite positive value."""
    finite = [v[np.isfinite(v) & (v > 0)] for v in values]
    joined = np.concatenate([v for v in finite if v.size] or [np.array([1.0])])
    lo, hi = math.floor(math.log10(joined.min())), math.ceil(math.log10(joined.max()))
    return lo, max(hi, lo + 1)


def _power(k: int) -> str:
    """Tick label of 10^k: 0.01, 0.1, 1, 10, ..., 10000, else 1e-5 as "1e-5"."""
    return f"{10.0**k:g}" if -2 <= k <= 4 else f"1e{k}"


def allan_svg(curves: Sequence[PlotCurve], y_label: str, ident: str, x_label: str = "τ (s)") -> str:
    """An ``<svg>`` element of ``curves`` on log-log axes; ``y_label`` names the deviation and unit;
    ``ident`` makes the figure's clip path's id unique in the page."""
    x0, x1 = _decades([c.tau for c in curves])
    y0, y1 = _decades([a for c in curves for a in (c.value, c.lo, c.hi) if a is not None])
    w, h = WIDTH - _LEFT - _RIGHT, HEIGHT - _TOP - _BOTTOM

    def px(tau: np.ndarray) -> np.ndarray:
        return _LEFT + (np.log10(tau) - x0) / (x1 - x0) * w

    def py(value: np.ndarray) -> np.ndarray:
        return _TOP + (y1 - np.log10(value)) / (y1 - y0) * h

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {WIDTH:g} {HEIGHT:g}" class="plot" '
        f'role="img" aria-label="{html.escape(y_label)} against tau">',
        f'<rect x="{_LEFT}" y="{_TOP}" width="{w}" height="{h}" fill="none" stroke="#888"/>',
    ]
    parts += _grid(x0, x1, lambda v: float(px(np.array(v))), True, w, h)
    parts += _grid(y0, y1, lambda v: float(py(np.array(v))), False, w, h)
    parts.append(f'<clipPath id="{ident}"><rect x="{_LEFT}" y="{_TOP}" width="{w}" height="{h}"/></clipPath>')
    parts.append(f'<g clip-path="url(#{ident})">')
    for c in curves:
        if c.lo is not None and c.hi is not None:
            ok = np.isfinite(c.lo) & np.isfinite(c.hi) & (c.lo > 0) & (c.hi > 0)
            if ok.any():
                xs = px(c.tau[ok])
                points = [*zip(xs, py(c.hi[ok])), *zip(xs[::-1], py(c.lo[ok])[::-1])]
                parts.append(
                    f'<polygon points="{_points(points)}" fill="{c.colour}" '
                    f'fill-opacity="{BAND_OPACITY}" stroke="none"/>'
                )
    for c in curves:
        ok = np.isfinite(c.value) & (c.value > 0)
        dash = f' stroke-dasharray="{c.dash}"' if c.dash else ""
        parts.append(
            f'<polyline points="{_points(zip(px(c.tau[ok]), py(c.value[ok])))}" fill="none" '
            f'stroke="{c.colour}" stroke-width="1.6"{dash}><title>{html.escape(c.label)}</title></polyline>'
        )
    parts.append("</g>")
    parts.append(
        f'<text x="{_LEFT + w / 2}" y="{HEIGHT - 8}" text-anchor="middle" class="axis">'
        f"{html.escape(x_label)}</text>"
    )
    parts.append(
        f'<text transform="translate(16 {_TOP + h / 2}) rotate(-90)" text-anchor="middle" class="axis">'
        f"{html.escape(y_label)}</text>"
    )
    parts.append("</svg>")
    return "\n".join(parts)


def _points(pairs) -> str:
    return " ".join(f"{x:.1f},{y:.1f}" for x, y in pairs)


def _grid(k0: int, k1: int, at, vertical: bool, w: float, h: float) -> list[str]:
    """The grid lines and tick labels of one axis, decades ``k0..k1`` (``at(value)``: position)."""
    out = []
    for k in range(k0, k1 + 1):
        for step in range(1, 10) if k < k1 else (1,):
            p = at(step * 10.0**k)
            major = step == 1
            style = 'stroke="#bbb"' if major else 'stroke="#e4e4e4"'
            if vertical:
                out.append(f'<line x1="{p:.1f}" y1="{_TOP}" x2="{p:.1f}" y2="{_TOP + h}" {style}/>')
                if major:
                    out.append(
                        f'<text x="{p:.1f}" y="{_TOP + h + 16}" text-anchor="middle">{_power(k)}</text>'
                    )
            else:
                out.append(f'<line x1="{_LEFT}" y1="{p:.1f}" x2="{_LEFT + w}" y2="{p:.1f}" {style}/>')
                if major:
                    out.append(f'<text x="{_LEFT - 6}" y="{p + 4:.1f}" text-anchor="end">{_power(k)}</text>')
    return out


def line_swatch(colour: str, dash: str = "") -> str:
    """A short sample line for the legend, as an inline ``<svg>``."""
    pattern = f' stroke-dasharray="{dash}"' if dash else ""
    return (
        '<svg class="swatch" width="34" height="10" viewBox="0 0 34 10" aria-hidden="true">'
        f'<line x1="1" y1="5" x2="33" y2="5" stroke="{colour}" stroke-width="2"{pattern}/></svg>'
    )
