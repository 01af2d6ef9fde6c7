"""Why a fusion's ratio VG1/VG2 is what it is, read off the run (the Fusion tab's "Why:" line and
``vgyro fuse``'s text output).

Two effects decide it: how much memory the ARMA model of VG1's output has beyond a random walk
(the sum of its AR coefficients, Σm; above 0.98 the ARMA states add little that VG1's omega state did
not already have), and whether the filters lag under motion (turntable RMS more than 3x the best
single gyro's: a small omega step buys static 1-sigma with lag).
"""

from __future__ import annotations

from vgyro_gui.core.display_units import rate_scale

#: Σm above which VG1's output counts as nearly a random walk
RANDOM_WALK_MEMORY = 0.98
#: VG1/VG2 above which VG2 counts as having gained from a coloured residual
GAIN_RATIO = 1.05
#: turntable RMS over the best gyro's beyond which the filters count as lagging
LAG_FACTOR = 3.0


def diagnosis(result, units: str = "deg/s") -> list[str]:
    """The reasons, as plain sentences (empty when nothing stands out), for a ``FusionResult``; rates
    in the display unit ``units``."""
    a, scale = result.arma, rate_scale(units)
    notes = []
    memory = float(sum(a.ar))
    if memory > RANDOM_WALK_MEMORY:
        notes.append(
            f"VG1's output is nearly a random walk (Σm = {memory:.3f}): the ARMA states add little memory"
            " that the conventional filter's ω state did not already have"
        )
    elif result.ratio > GAIN_RATIO:
        notes.append(f"VG1's residual is coloured (Σm = {memory:.3f}) and VG2 models it")
    d = result.dynamic
    if d is not None and min(d.single_rms) > 0 and d.vg1_rms > LAG_FACTOR * min(d.single_rms):
        notes.append(
            f"on the turntable both lag: RMS {d.vg1_rms * scale:.3g} {units} against"
            f" {min(d.single_rms) * scale:.3g}"
            " for the best gyro (a larger σ' follows motion, at the cost of static 1σ)"
        )
    return notes


def why_text(result, units: str = "deg/s") -> str:
    """``"Why: ..."`` from :func:`diagnosis` (rates in ``units``), or "" when nothing stands out."""
    notes = diagnosis(result, units)
    return ("Why: " + "; ".join(notes) + ".") if notes else ""
