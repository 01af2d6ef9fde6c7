"""Why a fusion's ratio VG1/VG2 is what it is, read off the run (the Fusion tab's "Why:" line and
``vgyro fuse``'s text output).

Two effects decide it: how much memory the ARMA model of VG1's output has beyond a random walk
(the sum of its AR coefficients, Σm; above 0.98 the ARMA states add little that VG1's omega state did
not already have), and whether the filters lag under motion (turntable RMS more than 3x the best
single gyro's: a small omega step buys static 1-sigma with lag). A third says how far to trust the
two 1-sigma at all: a record short for the VGs' bandwidth leaves few independent samples behind each
(:mod:`.metrics`), and the note names the length that would make them good to 10 %. A fourth says
when the warm-up left out of the 1-sigma is shorter than :data:`WARMUP_TIME_CONSTANTS` time constants
``1 / (2 pi f_c)`` of an output of bandwidth f_c: its start (a filter's transient, e^-3 = 5 % of it
left after three) is then in its 1-sigma.
"""

from __future__ import annotations

import math

from vgyro_gui.core.display_units import rate_scale
from vgyro_gui.core.fusion.metrics import DOUBTFUL_STD_ERROR, samples_for
from vgyro_gui.core.fusion.options import FusionResult

#: Σm above which VG1's output counts as nearly a random walk
RANDOM_WALK_MEMORY = 0.98
#: VG1/VG2 above which VG2 counts as having gained from a coloured residual
GAIN_RATIO = 1.05
#: turntable RMS over the best gyro's beyond which the filters count as lagging
LAG_FACTOR = 3.0
#: time constants of an output a warm-up should cover (its start's transient down to e^-3 = 5 %)
WARMUP_TIME_CONSTANTS = 3.0


def diagnosis(result: FusionResult, units: str = "deg/s") -> list[str]:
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
    rejected = [t.name for t in result.terms if t.fit_rejected]
    if rejected:
        notes.append(
            f"the noise model of {', '.join(rejected)} was rejected (its joint fit does not describe its "
            "Allan deviation): VG1 and VG2 are built on terms that may be wrong; give terms you trust "
            "(--params, or the Fusion tab's terms)"
        )
    short = short_record_note(result)
    if short:
        notes.append(short)
    warm = warmup_note(result)
    if warm:
        notes.append(warm)
    return notes


def warmup_note(result: FusionResult) -> str:
    """Which outputs' time constants the warm-up does not cover :data:`WARMUP_TIME_CONSTANTS` times
    ("" when it covers all)."""
    warmup_s = result.warmup_samples / result.rate_hz
    short = {
        key: 1.0 / (2.0 * math.pi * m.bandwidth_hz)
        for key, m in result.metrics.items()
        if m.bandwidth_hz and warmup_s < WARMUP_TIME_CONSTANTS / (2.0 * math.pi * m.bandwidth_hz)
    }
    if not short:
        return ""
    named = ", ".join(f"{key} ({tc:.3g} s)" for key, tc in short.items())
    return (
        f"the warm-up ({warmup_s:.3g} s) is shorter than {WARMUP_TIME_CONSTANTS:g} time constants of "
        f"{named}: their start is in their 1σ (a longer record or --warmup, or a wider bandwidth)"
    )


def short_record_note(result: FusionResult) -> str:
    """Why VG1's and VG2's 1-sigma are doubtful, when one of them is (:data:`DOUBTFUL_STD_ERROR`): the
    independent samples behind each, and about how long a record (after the warm-up) would make both
    good to that error; "" when both are sure enough."""
    labels = (("VG1", "vg1"), ("VG2", "vg2"))
    vgs = [(label, result.metrics[key]) for label, key in labels if key in result.metrics]
    if not any(m.doubtful for _, m in vgs):
        return ""
    behind = ", ".join(f"{name}'s on {m.independent_samples:.0f} (±{m.std_rel_error:.0%})" for name, m in vgs)
    if len(vgs) == 2:
        behind += "; VG2's ARMA model, fitted to the same record, adds to its spread"
    note = f"the record is short for the VGs' bandwidth: their 1σ rest on few independent samples, {behind}"
    bandwidths = [m.bandwidth_hz for _, m in vgs if m.bandwidth_hz]
    if bandwidths:  # N_eff = 2 pi f_c T
        seconds = samples_for(DOUBTFUL_STD_ERROR) / (2 * math.pi * min(bandwidths))
        note += f"; ±{DOUBTFUL_STD_ERROR:.0%} takes about {_duration(seconds)} after the warm-up"
        note += ", or a wider bandwidth"
    return note


def _duration(seconds: float) -> str:
    """``seconds`` as "40 s", "7.6 min" or "2.1 h"."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.1f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


def why_text(result: FusionResult, units: str = "deg/s") -> str:
    """``"Why: ..."`` from :func:`diagnosis` (rates in ``units``), or "" when nothing stands out."""
    notes = diagnosis(result, units)
    return ("Why: " + "; ".join(notes) + ".") if notes else ""
