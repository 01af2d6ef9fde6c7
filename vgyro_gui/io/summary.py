"""The batch summary CSV of ``vgyro analyze A B C ... --summary summary.csv``.

One row per recording and gyro, then one per accelerometer axis when they were analysed
(:data:`SUMMARY_COLUMNS`), from a :class:`~vgyro_gui.core.characterisation.Characterised`:

- the recording: ``file``, ``gyro`` (the channel's name: a gyro's or an accelerometer axis'),
  ``sensor`` ("gyro" or "accelerometer"), the record (``rate_hz``, ``t_first_s``,
  ``t_last_s``, ``span_s``, ``samples_used``, ``span_samples``, ``segment``, ``gaps``,
  ``missing_samples``, ``longest_gap_s``, ``spikes`` of this gyro and ``spikes_record`` of all,
  ``spikes_removed``, ``stuck_samples``, ``clipped_samples``, ``motion_stretches``, ``motion_s``,
  ``motion_left_out``);
- the joint fit's coefficients, per term ``Q N B K R`` and the output filter's ``Tc``: the value, its
  1-sigma, the 2-sigma upper bound of a term not identified and the unit (IEEE Std 952 customary
  units: Q deg, N deg/h^0.5, B deg/h, K deg/h^1.5, R deg/h^2; Tc s; an accelerometer's in IEEE Std
  1293 units under the same symbols: Q m/s, N (velocity random walk) m/s/h^0.5, B mg, K m/s/h^1.5,
  R m/s/h^2, each row's ``_unit`` columns say which), exactly the numbers of ``vgyro analyze --json``
  (its ``gyros`` and ``accelerometers``; written with ``repr``, so they read back bit for bit);
- the fit: ``fit_tau_min_s``, ``fit_tau_max_s``, ``chi2``, ``dof``, ``p_value``, ``sigma_scale``, and
  the flags ``fit_rejected``, ``outside_band``, ``stuck_clipped``, ``doubtful`` (any of those three),
  ``bounds`` and ``left_out`` (term symbols, space separated);
- ``error``: a file that could not be analysed has one row with ``file`` and ``error`` only.

An accelerometer row's record columns (samples used, gaps, spikes, stuck samples) are of the
accelerometers' own analysis: its axes have their own gaps and faults.

Empty cells stand for no value; booleans are ``True``/``False``.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from datetime import datetime
from pathlib import Path

from vgyro_gui import __version__
from vgyro_gui.core.channel_kinds import ACCELEROMETER, GYRO, ChannelKind
from vgyro_gui.core.characterisation import Characterised
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS
from vgyro_gui.io.outputs import check_output, write_output

#: the coefficient columns' prefixes: the term symbols, then the output filter's time constant
COEFFICIENT_SYMBOLS = (*(TERM_INFO[t].symbol for t in TERMS), "Tc")
_RECORD_COLUMNS = (
    "rate_hz",
    "t_first_s",
    "t_last_s",
    "span_s",
    "samples_used",
    "span_samples",
    "segment",
    "gaps",
    "missing_samples",
    "longest_gap_s",
)
SUMMARY_COLUMNS = (
    "file",
    "gyro",
    "sensor",
    *_RECORD_COLUMNS,
    "spikes",
    "spikes_record",
    "spikes_removed",
    "stuck_samples",
    "clipped_samples",
    "motion_stretches",
    "motion_s",
    "motion_left_out",
    *(f"{s}{part}" for s in COEFFICIENT_SYMBOLS for part in ("", "_sigma", "_bound", "_unit")),
    "fit_tau_min_s",
    "fit_tau_max_s",
    "chi2",
    "dof",
    "p_value",
    "sigma_scale",
    "fit_rejected",
    "outside_band",
    "stuck_clipped",
    "doubtful",
    "bounds",
    "left_out",
    "error",
)


def summary_rows(item: Characterised) -> list[dict[str, object]]:
    """One row per gyro of ``item``, then one per accelerometer axis of ``item.accelerometers``, with
    the :data:`SUMMARY_COLUMNS` (``None``: no value)."""
    rows = _channel_rows(item, GYRO)
    if item.accelerometers is not None:
        rows += _channel_rows(item.accelerometers, ACCELEROMETER)
    return rows


def _channel_rows(item: Characterised, kind: ChannelKind) -> list[dict[str, object]]:
    """The rows of ``item``'s channels, analysed as ``kind`` (its coefficients in its units)."""
    facts = item.facts
    rows = []
    for gyro, flags in zip(item.analysis.gyros, item.flags):
        joint = gyro.joint
        row: dict[str, object] = {"file": item.source, "gyro": gyro.name, "sensor": kind.name}
        row.update({name: getattr(facts, name) for name in _RECORD_COLUMNS})
        row.update(
            spikes=flags.spikes,
            spikes_record=facts.spikes,
            spikes_removed=facts.spikes_removed,
            stuck_samples=flags.stuck_samples,
            clipped_samples=flags.clipped_samples,
            motion_stretches=facts.motion_stretches,
            motion_s=facts.motion_s,
            motion_left_out=facts.motion_left_out,
        )
        coefficients = [kind.coefficient(t, joint.terms[t]) for t in TERMS] + [joint.output_filter]
        for symbol, c in zip(COEFFICIENT_SYMBOLS, coefficients):
            row.update({symbol: c.value, f"{symbol}_sigma": c.sigma, f"{symbol}_bound": c.upper_bound})
            row[f"{symbol}_unit"] = c.unit
        row.update(
            fit_tau_min_s=float(joint.tau[0]),
            fit_tau_max_s=float(joint.tau[-1]),
            chi2=float(joint.chi2),
            dof=joint.dof,
            p_value=float(joint.p_value),
            sigma_scale=float(joint.scale),
            fit_rejected=flags.rejected,
            outside_band=flags.outside_band,
            stuck_clipped=flags.stuck_clipped,
            doubtful=flags.doubtful,
            bounds=" ".join(flags.bounds),
            left_out=" ".join(flags.left_out),
            error=None,
        )
        rows.append(row)
    return rows


def error_row(source: str, message: str) -> dict[str, object]:
    """The row of a file that could not be analysed: its name and the error, nothing else."""
    return {"file": source, "error": message}


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def write_summary_csv(
    path: str | Path, rows: Iterable[dict[str, object]], sources: Sequence[str], created: datetime
) -> None:
    """Write ``rows`` (from :func:`summary_rows` and :func:`error_row`) as CSV, atomically, never over
    one of the recordings ``sources``; ``created`` (the run's time) and the version in a ``#`` line."""
    rows = list(rows)

    def write(handle) -> None:
        handle.write(
            "# vgyro analyze summary: one row per recording and gyro (then accelerometer axis); joint-fit "
            "coefficients in IEEE Std 952 customary units (accelerometers: IEEE Std 1293's, m/s/h^0.5, "
            "mg, ...), 1-sigma; _bound: 2-sigma upper bound of a term not identified\n"
        )
        handle.write(f"# vgyro {__version__}, {created.isoformat(timespec='seconds')}\n")
        writer = csv.DictWriter(handle, fieldnames=SUMMARY_COLUMNS, lineterminator="\r\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k)) for k in SUMMARY_COLUMNS})

    check_output(path, force=True, inputs=tuple(sources), option="--summary")
    write_output(path, write, what="summary")
