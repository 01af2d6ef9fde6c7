"""The text of ``vgyro fuse``: the 1-sigma table, the ARMA model, the "Why:" line, and every output's
levels at the comparison's bandwidth (:func:`result_to_text`; ``vgyro fuse --array`` prints one per
board axis)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from vgyro_gui.core.display_units import coefficient_unit, rate_scale
from vgyro_gui.core.noise.terms import TERM_INFO
from vgyro_gui.core.number_text import ratio_text, scientific, with_sigma

if TYPE_CHECKING:
    from vgyro_gui.core.fusion.pipeline import FusionResult


def result_to_text(result: FusionResult, units: str = "deg/s") -> str:
    """A readable summary: the 1-sigma table, the ARMA model and the dynamic check; rates in the
    display unit ``units`` (``sigma2``, the ARMA model's innovation variance, in units^2)."""
    scale = rate_scale(units)
    dyn = result.dynamic
    rms = {} if dyn is None else {**dict(zip(dyn.names, dyn.single_rms)), "mean": dyn.mean_rms}
    if dyn is not None:
        rms.update(vg1=dyn.vg1_rms, vg2=dyn.vg2_rms)
    rows = [*zip(result.names, result.single_std), ("mean", result.mean_std)]
    rows += [("vg1", result.vg1_std), ("vg2", result.vg2_std)]
    lines = [
        f"{result.samples} samples at {result.rate_hz:g} Hz, 1-sigma after the first "
        f"{result.warmup_samples} (warm-up); omega step {result.omega_std * scale:.3g} {units} "
        f"({result.omega_std_source})",
        f"{'output':<12}{'1-sigma ' + units:>16}{'dynamic RMS ' + units:>20}",
    ]
    for name, std in rows:
        dynamic = rms.get(name, float("nan")) * scale
        lines.append(f"{name:<12}{_std_text(result, name, std * scale):>16}{dynamic:>20.4e}")
    a = result.arma
    lines.append(ratio_line(result))
    lines.append(
        f"ARMA model of VG1: ar={[round(float(v), 5) for v in a.ar]} "
        f"ma={[round(float(v), 5) for v in a.ma]} sigma2={a.sigma2 * scale**2:.5g} ({units})^2 ({a.message})"
    )
    from vgyro_gui.core.fusion.diagnosis import why_text

    why = why_text(result, units)
    if why:
        lines.append(why)
    for t in result.terms:
        fallbacks = [k for k, s in t.sources.items() if s != "fit"]
        if fallbacks:
            lines.append(f"{t.name}: " + ", ".join(f"{k} {t.sources[k]}" for k in fallbacks))
    lines += comparison_lines(result, units)
    return "\n".join(lines) + "\n"


def _std_text(result: FusionResult, key: str, std: float) -> str:
    """A 1-sigma with the digits its own relative error gives (``OutputMetrics.std_rel_error``: the
    outputs; a single gyro's, from its many independent samples, keeps four decimals)."""
    m = result.metrics.get(key)
    return scientific(std, None if m is None else std * m.std_rel_error)


def ratio_line(result: FusionResult) -> str:
    """``"ratio VG1/VG2: 1.012 ± 0.035 (VG2's 1σ 1.2 % lower)"``: digits as sure as the two 1-sigma
    are (their relative errors, ``OutputMetrics.std_rel_error``, added in quadrature: an upper
    estimate, the two share the record's noise)."""
    errors = [result.metrics[k].std_rel_error for k in ("vg1", "vg2") if k in result.metrics]
    sigma = result.ratio * math.hypot(*errors) if len(errors) == 2 else None
    value = with_sigma(result.ratio, sigma) if sigma else f"{result.ratio:.4f}"
    return f"ratio VG1/VG2: {value} (VG2's 1σ {ratio_text(result.ratio, sigma)})"


def comparison_lines(result: FusionResult, units: str = "deg/s") -> list[str]:
    """Bandwidths, and every output's 1-sigma, ARW and bias-instability levels, dynamic RMS, in the
    display unit ``units`` (the levels in the IEEE units, or in SI with rad/s)."""
    scale = rate_scale(units)
    arw_unit, arw_scale = coefficient_unit("angle_random_walk", units, TERM_INFO["angle_random_walk"].unit)
    bi_unit, bi_scale = coefficient_unit("bias_instability", units, "deg/h")
    lines = [
        f"bandwidth (-3 dB, a rate common to all gyros): VG1 {result.vg1_bandwidth_hz:.4g} Hz, "
        f"VG2 {result.vg2_bandwidth_hz:.4g} Hz (omega step {result.vg2_omega_std * scale:.3g} {units}); "
        f"comparison at {result.bandwidth_hz:.4g} Hz",
        f"{'output':<24}{'1-sigma ' + units:>14}{'ARW ' + arw_unit:>15}{'BI level ' + bi_unit:>16}"
        f"{'dynamic RMS':>13}{'bandwidth Hz':>14}",
    ]

    def num(value: float | None, spec: str, factor: float = 1.0) -> str:
        return "-" if value is None else format(value * factor, spec)

    for key, m in result.metrics.items():
        lines.append(
            f"{key:<24}{_std_text(result, key, m.std * scale):>14}{num(m.arw_deg_rh, '.4g', arw_scale):>15}"
            f"{num(m.bi_deg_h, '.4g', bi_scale):>16}{num(m.dynamic_rms, '.4g', scale):>13}"
            f"{num(m.bandwidth_hz, '.4g'):>14}"
        )
    for key, m in result.metrics.items():
        if m.note:
            lines.append(f"{key}: {m.note}")
    if result.missing_rows or result.missing_cells:
        lines.append(
            f"gaps: {result.missing_rows} rows without any gyro (outputs NaN there), "
            f"{result.missing_cells} single missing values (the VGs update with the other gyros)"
        )
    return lines
