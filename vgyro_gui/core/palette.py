"""The gyros' colours, Qt-free: the GUI (:mod:`vgyro_gui.gui.widgets.palette`) and the HTML report
(:mod:`vgyro_gui.io.report_plot`) draw each gyro in the same colour.

The Okabe-Ito colours first (safe for the common colour-vision deficiencies), then Paul Tol's muted
scheme, 16 in all, cycled beyond.
"""

from __future__ import annotations

#: one colour per gyro, cycled (Okabe-Ito first, then Tol's muted scheme)
GYRO_COLOURS = (
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442",
    "#332288", "#882255", "#117733", "#999933", "#AA4499", "#44AA99", "#88CCEE", "#DDCC77",
)  # fmt: skip


def gyro_colour(i: int) -> str:
    """The colour of gyro ``i`` (0-based column index), ``"#RRGGBB"``; cycles after 16 gyros."""
    return GYRO_COLOURS[i % len(GYRO_COLOURS)]
