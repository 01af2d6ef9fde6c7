"""The lag warning of the Fusion tab's tables: a filtered output whose turntable RMS is more than the
core's ``LAG_FACTOR`` times the best single gyro's follows no real motion (the rule of the "Why:"
line, :mod:`vgyro_gui.core.fusion.diagnosis`)."""

from __future__ import annotations

from vgyro_gui.core.display_units import rate_scale
from vgyro_gui.core.fusion.diagnosis import LAG_FACTOR
from vgyro_gui.core.fusion.pipeline import FusionResult

#: background of a turntable RMS the fusion made worse than a single gyro (amber, as the Allan warnings)
LAG_BACKGROUND = "#fff1c2"


def lag_warning(r: FusionResult, rms: float | None, units: str = "deg/s") -> str | None:
    """Why a filtered output's turntable RMS [deg/s] is flagged: more than the core's ``LAG_FACTOR``
    times the best single gyro's (the filter smooths by lagging behind the motion), or ``None``; the
    rates said in ``units``."""
    d = r.dynamic
    if d is None or rms is None or not min(d.single_rms) > 0 or not rms > LAG_FACTOR * min(d.single_rms):
        return None
    best, scale = min(d.single_rms), rate_scale(units)
    return (
        f"⚠ {rms * scale:.3g} {units} under motion, {rms / best:.0f}× the best single gyro's"
        f" {best * scale:.3g}: the filter\n"
        "lags behind the turntable (its small ω step buys a low static 1σ with lag).\n"
        "Raise the bandwidth (or the ω step σ') to follow motion, at the cost of static 1σ."
    )
