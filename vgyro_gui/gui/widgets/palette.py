"""The one colour palette of the app: each gyro and each fused output has the same colour in every tab.

Gyros take :data:`vgyro_gui.core.palette.GYRO_COLOURS` in column order (the HTML report does too): the
Okabe-Ito colours first (safe for the common colour-vision deficiencies), then Paul Tol's muted
scheme, 16 in all. Beyond 16 gyros the colours
cycle: gyro ``i`` and gyro ``i + 16`` share a colour and are told apart by their names (legends,
check boxes, the channel picker). Ask :func:`gyro_colour` rather than indexing.

The fused outputs (VG1, VG2, the plain mean, the turntable's true rate) have colours of their own in
:data:`OUTPUT_COLOURS`: VG1 indigo and VG2 rose from Tol's muted scheme (a dark blue against a light
red: apart for every common colour-vision type), neither among the first eight gyro colours, so a
virtual gyroscope is not taken for a gyro of a usual array. VG1 and VG2 often coincide (a ratio near
1), so they also differ in their pens (:func:`output_pen`, :func:`output_z`): VG2 broad and
translucent underneath, VG1 narrow and opaque on top; where they overlap, both show.
"""

from __future__ import annotations

import pyqtgraph as pg
from PySide6.QtGui import QColor, QPen

from vgyro_gui.core.palette import gyro_colour

#: the fused outputs' colours, keyed as in FusionResult (``"vg1"``, ``"vg2"``, ``"mean"``, ``"truth"``)
OUTPUT_COLOURS = {"vg1": "#332288", "vg2": "#CC6677", "mean": "#6B6B6B", "truth": "#111111"}
#: VG2's pen: this many times the width asked for, and this opacity (0-255); VG1's: this fraction
#: of the width, opaque (VG1's line runs inside VG2's broad one, which shows on both sides)
_VG2_WIDTH, _VG2_ALPHA, _VG1_WIDTH = 2.5, 200, 0.7
#: stacking of the outputs' curves (others 0)
_OUTPUT_Z = {"vg1": 3.0, "vg2": 2.0}


def gyro_colours(n: int) -> list[str]:
    """The colours of gyros 0..n-1."""
    return [gyro_colour(i) for i in range(n)]


def output_colour(key: str) -> str:
    """The colour of a fused output: ``"vg1"``, ``"vg2"``, ``"mean"`` or ``"truth"``."""
    return OUTPUT_COLOURS[key]


def output_pen(key: str, width: float = 1.6) -> QPen:
    """The pen of a fused output for a line of ``width`` px: VG2 broad (x2.5) and translucent, VG1
    narrow (x0.7), the others ``width``; VG1 and the others opaque."""
    if key != "vg2":
        return pg.mkPen(OUTPUT_COLOURS[key], width=width * (_VG1_WIDTH if key == "vg1" else 1.0))
    colour = QColor(OUTPUT_COLOURS[key])
    colour.setAlpha(_VG2_ALPHA)
    return pg.mkPen(colour, width=width * _VG2_WIDTH)


def output_z(key: str) -> float:
    """The z value of a fused output's curve: VG1 above VG2 above everything else (0)."""
    return _OUTPUT_Z.get(key, 0.0)
