"""Result documents, written and read: one module for every file vgyro makes of its results.

- the analysis JSON of ``vgyro analyze --json`` (:func:`analysis_to_json`) and its reader, the noise
  terms of ``vgyro fuse --params`` (:func:`read_analysis_terms`);
- the fusion JSON of ``vgyro fuse --json``, the report and the sessions (:func:`fusion_to_json`);
- the coefficient exports of the Allan tab and ``vgyro analyze``: CSV, JSON (and the Kalibr
  ``imu.yaml`` of :mod:`.kalibr`), all from a :class:`CoefficientExport`, and how a coefficient
  reads (:func:`format_coefficient`);
- the Allan curve CSV (:func:`write_allan_curve_csv`).

The Kalibr ``imu.yaml`` is written by :mod:`.kalibr` (from a :class:`CoefficientExport`).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeGuard

from vgyro_gui.core.allan.deviation import AllanResult
from vgyro_gui.core.channel_kinds import ACCELEROMETER
from vgyro_gui.core.flags import (
    analysis_flags,
    coefficient_flags,
    flags_text,
    fusion_term_flags,
    output_flags,
    range_fit_flags,
)
from vgyro_gui.core.fusion.diagnosis import diagnosis
from vgyro_gui.core.noise.fit import FILTER_KEY, SINUSOID_KEY
from vgyro_gui.core.noise.quality import P_REJECT
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms, term
from vgyro_gui.core.number_text import bound_text, with_sigma
from vgyro_gui.errors import DataError
from vgyro_gui.io.channel_names import column_name_problem, repeated_name
from vgyro_gui.io.files import read_json
from vgyro_gui.io.outputs import check_output, write_output
from vgyro_gui.io.readers import MIN_PEAK_DEG_S, RATE_RANGE_HZ

CSV_COLUMNS = (
    "gyro",
    "term",
    "symbol",
    "value",
    "sigma",
    "upper_bound",
    "unit",
    "method",
    "tau_min_s",
    "tau_max_s",
    "flags",
)


@dataclass(frozen=True)
class CoefficientExport:
    """What the coefficient files hold.

    Attributes
    ----------
    gyros : ``((name, NoiseTerms), ...)``, the coefficients shown (customary units, 1-sigma).
    mode : "range" (slope fits) or "joint".
    ranges : gyro -> term -> ``(tau_min, tau_max)`` [s] of each slope fit (range mode).
    rate_hz, samples, source : the data analysed (source: the file, or ``None``).
    settings : the analysis settings (JSON-ready).
    notes : what the user was told about the analysis.
    joint_gyros : ``((name, NoiseTerms), ...)`` of the joint fit, where the Kalibr file takes a term
        the slope fits left without value (range mode).
    accels : ``((name, NoiseTerms), ...)``: joint fits of the accelerometer channels (rates in m/s^2
        analysed as the gyros are), for the Kalibr file.
    rostopic : the ROS topic the gyros came from (Kalibr's ``rostopic``), None for "/imu0".
    flags : gyro -> term -> the flags of its fit and gyro (``core.flags``: fit rejected, stuck or
        clipped samples, motion); each coefficient's own (bound, doubtful) are added by
        :func:`export_flags`.
    """

    gyros: tuple[tuple[str, NoiseTerms], ...]
    mode: str
    rate_hz: float
    samples: int
    source: str | None = None
    ranges: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)
    settings: dict[str, object] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    joint_gyros: tuple[tuple[str, NoiseTerms], ...] = ()
    accels: tuple[tuple[str, NoiseTerms], ...] = ()
    rostopic: str | None = None
    flags: dict[str, dict[str, tuple[str, ...]]] = field(default_factory=dict)


def export_flags(export: CoefficientExport, name: str, term_name: str) -> tuple[str, ...]:
    """The flags of gyro ``name``'s ``term_name`` in ``export`` (``core.flags``), in their order."""
    terms = dict(export.accels + export.gyros).get(name)
    return coefficient_flags(
        None if terms is None else terms[term_name], export.flags.get(name, {}).get(term_name, ())
    )


def coefficient_rows(export: CoefficientExport) -> list[dict[str, object]]:
    """One row per gyro and term with the :data:`CSV_COLUMNS` (``None`` where there is no value),
    then one per accelerometer (``export.accels``) and term, in its IEEE Std 1293 name and unit."""
    rows: list[dict[str, object]] = []
    for name, terms in export.gyros:
        for t in TERMS:
            tau = export.ranges.get(name, {}).get(t) if export.mode == "range" else None
            method = "slope fit" if export.mode == "range" else "joint fit"
            rows.append(_row(name, t, t, terms[t], method, tau, export_flags(export, name, t)))
    for name, terms in export.accels:
        for t in TERMS:
            c = ACCELEROMETER.coefficient(t, terms[t])
            rows.append(
                _row(name, ACCELEROMETER.term_name(t), t, c, "joint fit", None, export_flags(export, name, t))
            )
    return rows


def _row(
    channel: str, name: str, t: str, c: Coefficient, method: str, tau, flags: tuple[str, ...]
) -> dict[str, object]:
    """A CSV row: ``name`` the channel's name of term ``t`` (a gyro term), ``tau`` its fit's range,
    ``flags`` its export flags (``core.flags``)."""
    return {
        "gyro": channel,
        "term": name,
        "symbol": TERM_INFO[t].symbol,
        "value": c.value,
        "sigma": c.sigma,
        "upper_bound": c.upper_bound,
        "unit": c.unit,
        "method": method,
        "tau_min_s": None if tau is None else tau[0],
        "tau_max_s": None if tau is None else tau[1],
        "flags": flags_text(flags),
    }


def write_coefficients_csv(path: str | Path, export: CoefficientExport) -> None:
    """Coefficients as CSV (empty cells for no value); the source, settings and the analysis's notes
    (a rejected fit, spikes, stuck samples) as ``#`` comments."""

    def write(handle) -> None:
        handle.write(
            f"# vgyro Allan coefficients ({export.mode} fit), IEEE Std 952 customary units, 1-sigma\n"
        )
        if export.accels:
            handle.write("# accelerometer rows: IEEE Std 1293 names and units (m/s, m/s/h^0.5, mg, ...)\n")
        source = export.source or "live recording"
        handle.write(f"# source: {source}; {export.samples} samples at {export.rate_hz:g} Hz\n")
        for note in export.notes:  # a rejected fit, spikes, stuck samples: they travel with the numbers
            handle.write(f"# note: {' '.join(note.splitlines())}\n")
        writer = csv.DictWriter(handle, fieldnames=CSV_COLUMNS, lineterminator="\r\n")
        writer.writeheader()
        for row in coefficient_rows(export):
            writer.writerow({k: "" if v is None else v for k, v in row.items()})

    export_file_atomically(path, export.source, write)


def write_coefficients_json(path: str | Path, export: CoefficientExport) -> None:
    """Coefficients as JSON: ``{"mode", "source", "rate_hz", "samples", "settings", "notes", "gyros",
    "accelerometers"}`` (``accelerometers``: ``[{"name", "terms"}]`` in their IEEE Std 1293 names
    and units, from ``export.accels``)."""
    document = {
        "mode": export.mode,
        "source": export.source,
        "rate_hz": export.rate_hz,
        "samples": export.samples,
        "settings": export.settings,
        "notes": list(export.notes),
        "gyros": [
            {
                "name": name,
                "terms": terms.to_dict(),
                "flags": {t: list(export_flags(export, name, t)) for t in TERMS},
                "ranges_s": {t: list(r) for t, r in export.ranges.get(name, {}).items()}
                if export.mode == "range"
                else {},
            }
            for name, terms in export.gyros
        ],
        "accelerometers": [
            {"name": name, "terms": {k: c.to_dict() for k, c in ACCELEROMETER.coefficients(terms).items()}}
            for name, terms in export.accels
        ],
    }
    text = json.dumps(document, indent=2) + "\n"
    export_file_atomically(path, export.source, lambda handle: handle.write(text))


def format_coefficient(c: Coefficient | None) -> str:
    """``"0.3546 ± 0.0093"``, ``"0.0009964 ± 0.0000074"``, ``"≤ 156 (2σ bound)"``, or ``"—"`` (nothing
    fitted): digits following the 1-sigma (:mod:`vgyro_gui.core.number_text`)."""
    if c is None or (c.value is None and c.upper_bound is None):
        return "—"
    if c.value is None:
        assert c.upper_bound is not None  # the test above
        return bound_text(c.upper_bound)
    return with_sigma(c.value, c.sigma)


#: the Allan curve CSV: one row per gyro, deviation and tau
CURVE_COLUMNS = ("gyro", "deviation", "tau_s", "m", "value", "lo", "hi", "n", "alpha", "edf")


def write_allan_curve_csv(
    path: str | Path,
    curves: Sequence[tuple[str, Mapping[str, AllanResult]]],
    rate_hz: float,
    samples: int,
    source: str | None = None,
    accelerometers: Sequence[str] = (),
) -> None:
    """The Allan curves as CSV: ``curves`` is ``((gyro, {deviation: AllanResult}), ...)``.

    Columns :data:`CURVE_COLUMNS`: ``deviation`` adev, mdev, hdev or totdev; ``value``, ``lo``,
    ``hi`` (68.3 % bounds) in deg/s (m/s^2 for the channels named in ``accelerometers``, whose
    curves come after the gyros' in the same columns); ``n`` terms in the sum; ``alpha`` the noise
    type and ``edf`` the degrees of freedom behind the bounds (empty cells where there are none).
    """
    lines = [
        "# vgyro Allan curves: deviations of each gyro's rate, value/lo/hi in deg/s (68.3 % bounds)",
        "# adev: overlapping Allan, mdev: modified Allan, hdev: overlapping Hadamard, totdev: total",
        f"# source: {source or 'live recording'}; {samples} samples at {rate_hz:g} Hz",
    ]
    if accelerometers:
        lines.append(f"# accelerometers ({', '.join(accelerometers)}): value/lo/hi in m/s^2")
    lines.append(",".join(CURVE_COLUMNS))
    for name, by_kind in curves:
        for kind, r in by_kind.items():
            for k in range(len(r.tau)):
                cells = [f"{r.tau[k]:.10g}", str(int(r.m[k])), f"{r.adev[k]:.10g}"]
                for column in (r.lo, r.hi):
                    cells.append("" if column is None else f"{column[k]:.10g}")
                cells.append(str(int(r.n[k])))
                cells.append("" if r.alpha is None else str(int(r.alpha[k])))
                cells.append("" if r.edf is None else f"{r.edf[k]:.6g}")
                lines.append(",".join([_csv_cell(name), kind, *cells]))
    text = "\n".join(lines) + "\n"
    export_file_atomically(path, source, lambda handle: handle.write(text))


def _csv_cell(text: str) -> str:
    return f'"{text}"' if any(c in text for c in ',"\n') else text


def coefficient_export(
    result, source: str | None = None, accels=None, rostopic: str | None = None
) -> CoefficientExport:
    """The joint-fit coefficients of a ``RecordingAnalysis`` (``vgyro analyze``), with the joint fits
    of its accelerometer channels (``accels``, a ``RecordingAnalysis`` too) for the Kalibr file."""
    gyros = tuple((g.name, g.joint.terms) for g in result.gyros)
    return CoefficientExport(
        gyros=gyros,
        mode="joint",
        rate_hz=result.rate_hz,
        samples=result.samples,
        source=source,
        settings=result.settings.to_dict(),
        notes=tuple(result.notes),
        joint_gyros=gyros,
        accels=() if accels is None else tuple((g.name, g.joint.terms) for g in accels.gyros),
        rostopic=rostopic,
        flags=analysis_flags(result),
    )


def export_file_atomically(path: str | Path, source: str | None, write) -> None:
    """Write an export atomically, never over the recording it describes."""
    check_output(path, force=True, inputs=(source,), option="export file")
    write_output(path, write, what="export")


def _num(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _nums(values) -> list[float | None] | None:
    return None if values is None else numbers(values)


def numbers(values) -> list[float | None]:
    """``values`` as JSON numbers (non-finite ones as None)."""
    return [_num(v) for v in values]


def joint_fit_json(joint) -> dict[str, object]:
    """The ``joint_fit`` entry: taus used, the model's Allan deviation there [deg/s], goodness of fit
    (chi2, dof, p_value, rejected at ``p_value < p_reject``), the sigma scale, which points lie in the
    curve's 99.9 % band, the tau range the model describes, the bandwidth cut and terms left out."""
    lo, hi = joint.claimed_tau
    return {
        "tau_s": _nums(joint.tau),
        "chi2": _num(joint.chi2),
        "dof": joint.dof,
        "model_adev": _nums(joint.model_adev(joint.tau)),
        "p_value": _num(joint.p_value),
        "p_reject": P_REJECT,
        "rejected": joint.rejected,
        "sigma_scale": _num(joint.scale),
        "in_band": None if joint.in_band is None else [bool(v) for v in joint.in_band],
        "described_tau_s": [_num(lo), _num(hi)],
        "bandwidth_cut_tau_s": None if joint.cut is None else joint.cut.tau_s,
        "tau_range_set_s": None if joint.tau_range is None else list(joint.tau_range),
        "terms_left_out": list(joint.dropped),
    }


def sinusoid_json(joint) -> dict[str, object]:
    """``coefficients.sinusoid`` (only on a gyro with a tone): the strongest tone's amplitude
    ``Omega0`` [deg/s] with its 1-sigma, and its frequency (see :mod:`vgyro_gui.core.tones`)."""
    return {**joint.sinusoids[0].to_dict(), "frequency_hz": joint.tones[0].frequency_hz}


def tones_json(joint) -> list[dict[str, object]]:
    """Every tone of the model: its fitted amplitude and what the spectrum says of it."""
    return [{**tone.to_dict(), "amplitude": c.to_dict()} for tone, c in zip(joint.tones, joint.sinusoids)]


def analysis_to_json(result) -> dict[str, object]:
    """The ``--json`` document of a ``RecordingAnalysis``."""
    gyros = []
    flags = analysis_flags(result)
    for g in result.gyros:
        gyros.append(
            {
                "name": g.name,
                "allan": {
                    "tau_s": _nums(g.allan.tau),
                    "adev": _nums(g.allan.adev),
                    "lo": _nums(g.allan.lo),
                    "hi": _nums(g.allan.hi),
                    "n": [int(v) for v in g.allan.n],
                },
                "coefficients": {
                    **g.joint.terms.to_dict(),
                    FILTER_KEY: g.joint.output_filter.to_dict(),
                    **({SINUSOID_KEY: sinusoid_json(g.joint)} if g.joint.tones else {}),
                },
                "joint_fit": joint_fit_json(g.joint),
                "tones": tones_json(g.joint),
                **({} if getattr(g, "thermal", None) is None else {"temperature": g.thermal.to_dict()}),
                "segments": [s.to_dict() for s in g.segments],
                "range_fits": [{**f.to_dict(), "flags": list(range_fit_flags(f))} for f in g.range_fits],
                "flags": {name: list(f) for name, f in flags[g.name].items()},
            }
        )
    document = {
        "rate_hz": result.rate_hz,
        "samples": result.samples,
        "gyros": gyros,
        "correlation": [_nums(row) for row in result.correlation],
        "settings": result.settings.to_dict(),
        "notes": list(result.notes),
    }
    quality = getattr(result, "quality", None)
    if quality is not None:  # samples used, gaps, spikes (core.gridded.DataQuality)
        document["data_quality"] = quality.to_dict()
    return document


#: the largest coefficient accepted in customary units: any IEEE term alone this large gives an Allan
#: deviation above the 1e6 deg/s of physical sense within the first hour (Q, N, B, K and R alike)
MAX_COEFFICIENT = 1e12
#: the smallest N (deg/h^0.5) accepted: its white noise at the fastest sample rate (1e6 Hz) is
#: 1e-30 deg/s, the finest rate a recording may hold (see vgyro_gui.io.readers)
MIN_ANGLE_RANDOM_WALK = (
    TERM_INFO["angle_random_walk"].to_customary * MIN_PEAK_DEG_S / math.sqrt(RATE_RANGE_HZ[1])
)


def read_analysis_terms(path: Path, names: tuple[str, ...], by_order: bool = False) -> tuple[NoiseTerms, ...]:
    """The noise terms of each gyro from a saved ``vgyro analyze --json``, in the order of ``names``.

    Parameters
    ----------
    path : Path
        The document (read with :func:`vgyro_gui.io.files.read_json`: regular file, size and depth
        limits, BOM accepted).
    names : tuple of str
        The recording's gyro names. The document's gyros are matched to them by name.
    by_order : bool
        Pair the document's gyros with ``names`` by position instead (``--params-by-order``), for a
        recording whose columns were renamed.

    Raises
    ------
    DataError
        Naming the file and the missing or bad key: a gyro count or names that do not match the
        recording, a coefficient that is not a number (``true`` is not 1), negative, beyond
        :data:`MAX_COEFFICIENT`, or an N below :data:`MIN_ANGLE_RANDOM_WALK` (0 included).
    """
    gyros = read_analysis(path).gyros
    if len(gyros) != len(names):
        raise DataError(f"{path}: noise terms for {len(gyros)} gyros, but the recording has {len(names)}")
    if by_order:
        return tuple(terms for _, terms in gyros)
    found = dict(gyros)
    if set(found) != set(names):
        raise DataError(
            f"{path}: its gyros ({', '.join(found)}) are not the recording's ({', '.join(names)}); "
            "rename them, or pass --params-by-order to pair them by position"
        )
    return tuple(found[name] for name in names)


@dataclass(frozen=True)
class SavedAnalysis:
    """What :func:`read_analysis` takes from a ``vgyro analyze --json``: ``gyros`` ((name,
    NoiseTerms), ...), ``rate_hz`` [Hz] and ``samples`` (None when the file lacks them)."""

    gyros: tuple[tuple[str, NoiseTerms], ...]
    rate_hz: float | None
    samples: int | None


def read_analysis(path: Path) -> SavedAnalysis:
    """Each gyro's name and noise terms, the rate and the length of a saved ``vgyro analyze --json``
    or of the Allan tab's coefficient export (:func:`write_coefficients_json`: its ``terms`` are the
    same coefficients; in slope-fit mode a term left unticked has no value), read with
    :func:`vgyro_gui.io.files.read_json` (regular file, size and depth limits, BOM).

    Raises
    ------
    DataError
        Naming the file and the missing or bad key: a name that is not a string or repeats, a
        coefficient out of range (see :func:`read_analysis_terms`).
    """
    doc = read_json(path, "--params (vgyro analyze --json)")
    gyros = _key(doc, "gyros", path, "")
    if not isinstance(gyros, list) or not gyros:
        raise DataError(f"{path}: 'gyros' must be a non-empty list")
    out: list[tuple[str, NoiseTerms]] = []
    for i, gyro in enumerate(gyros):
        where = f"gyros[{i}]"
        name = _key(gyro, "name", path, where)
        if not isinstance(name, str):
            raise DataError(f"{path}: '{where}.name' must be a string, got {name!r}")
        if repeated_name([*dict(out), name]) is not None:
            raise DataError(f"{path}: '{where}.name' repeats the gyro name {name!r} (case is ignored)")
        if (problem := column_name_problem(name)) is not None:
            raise DataError(f"{path}: '{where}.name' {name!r}: {problem}")
        # the Allan tab's coefficient export (write_coefficients_json) says "terms", in the same shape
        exported = isinstance(gyro, dict) and "coefficients" not in gyro and "terms" in gyro
        coefficients = _key(gyro, "terms" if exported else "coefficients", path, where)
        terms = NoiseTerms(**{n: _coefficient(coefficients, n, path, where) for n in TERMS})
        out.append((name, terms))
    rate, samples = doc.get("rate_hz"), doc.get("samples")
    number = isinstance(rate, int | float) and not isinstance(rate, bool)
    rate = float(rate) if number and math.isfinite(rate) and rate > 0 else None
    samples = (
        int(samples) if isinstance(samples, int) and not isinstance(samples, bool) and samples > 0 else None
    )
    return SavedAnalysis(tuple(out), rate, samples)


def _coefficient(coefficients: object, name: str, path: Path, where: str) -> Coefficient:
    entry = _key(coefficients, name, path, f"{where}.coefficients")
    here = f"{where}.coefficients.{name}"
    values: dict[str, float | None] = {}
    for key in ("value", "sigma", "upper_bound"):
        v = _key(entry, key, path, here)
        if v is not None and not (_is_number(v) and math.isfinite(v) and 0 <= v <= MAX_COEFFICIENT):
            raise DataError(
                f"{path}: '{here}.{key}' must be a number from 0 to {MAX_COEFFICIENT:g} or null, got {v!r}"
            )
        values[key] = None if v is None else float(v)
    if name == "angle_random_walk":
        for key in ("value", "upper_bound"):
            found = values[key]
            if found is not None and found < MIN_ANGLE_RANDOM_WALK:
                raise DataError(
                    f"{path}: '{here}.{key}' is {found:g} {TERM_INFO[name].unit}, below the "
                    f"{MIN_ANGLE_RANDOM_WALK:.3g} a gyro's white noise can be (N = 0 would leave the "
                    "Kalman filter no measurement noise)"
                )
    unit = term(name).unit
    if isinstance(entry, dict) and entry.get("unit", unit) != unit:
        raise DataError(f"{path}: '{here}.unit' is {entry['unit']!r}, expected {unit!r}")
    return Coefficient(values["value"], values["sigma"], values["upper_bound"], unit)


def _is_number(v: object) -> TypeGuard[float]:
    """Whether ``v`` (read from JSON) is a number (an int or a float, not a bool)."""
    return isinstance(v, int | float) and not isinstance(v, bool)


def _key(doc: object, key: str, path: Path, where: str) -> object:
    if not isinstance(doc, dict) or key not in doc:
        full = f"{where}.{key}" if where else key
        raise DataError(
            f"{path}: missing key '{full}' (expected the output of 'vgyro analyze --json' or the Allan "
            "tab's coefficient export)"
        )
    return doc[key]


#: the units of the fusion document's terms, by symbol: {"N": "deg/h^0.5", "K": "deg/h^1.5", "Q": "deg"}
_FUSION_UNITS = {
    TERM_INFO[t].symbol: TERM_INFO[t].unit for t in ("angle_random_walk", "rate_random_walk", "quantization")
}


def fusion_to_json(result) -> dict[str, object]:
    """The ``--json`` document: the issue's keys, plus the parameters, warm-up, Allan deviations and
    the dynamic check; ``vg1``/``vg2`` carry their ``bandwidth_hz`` and ``omega_std``; ``bandwidth_hz``
    is the comparison's, ``comparison`` how its methods were built, ``outputs`` every output's figures
    (``std``, ``arw_deg_rh``, ``bi_deg_h``, ``dynamic_rms``, ``bandwidth_hz``, keyed "mean", "vg1",
    "vg2", "mean_lowpass", "weighted_mean_lowpass", "full_model", "vg1_smoothed", "vg2_smoothed"),
    ``gaps`` the missing rows and single missing values; ``outputs`` also carry ``independent_samples``
    and ``std_rel_error`` (how sure each 1-sigma is) and ``flags`` (``core.flags``: "doubtful"), the
    terms ``flags`` per symbol ("bound", "fit rejected"), and ``notes`` are the "Why:" line's sentences
    (:func:`vgyro_gui.core.fusion.diagnosis.diagnosis`, in deg/s)."""
    arma = result.arma
    return {
        "samples": result.samples,
        "rate_hz": result.rate_hz,
        "single": [{"name": n, "std": s} for n, s in zip(result.names, result.single_std)],
        "mean": {"std": result.mean_std},
        "vg1": {
            "std": result.vg1_std,
            "bandwidth_hz": result.vg1_bandwidth_hz,
            "omega_std": result.omega_std,
        },
        "vg2": {
            "std": result.vg2_std,
            "bandwidth_hz": result.vg2_bandwidth_hz,
            "omega_std": result.vg2_omega_std,
            "arma": {
                "ar": list(map(float, arma.ar)),
                "ma": list(map(float, arma.ma)),
                "sigma2": float(arma.sigma2),
                "order": list(arma.order),
                "method": arma.method,
                "stationary": bool(arma.stationary),
                "invertible": bool(arma.invertible),
                "message": arma.message,
            },
        },
        "ratio": result.ratio,
        "warmup": {"fraction": result.warmup_samples / result.samples, "samples": result.warmup_samples},
        "parameters": {
            "omega_std": result.omega_std,
            "omega_std_source": result.omega_std_source,
            "quantization_in_r": result.quantization_in_r,
            "terms": [
                {
                    "name": t.name,
                    "N": t.N_deg_rh,
                    "K": t.K_deg_h15,
                    "Q": t.Q_deg,
                    "sources": t.sources,
                    "fit_rejected": t.fit_rejected,
                    "flags": {k: list(f) for k, f in fusion_term_flags(t).items()},
                }
                for t in result.terms
            ],
            "units": {**_FUSION_UNITS, "omega_std": "deg/s"},
            "correlation": result.correlation.tolist(),
        },
        "allan": {key: {"tau_s": a.tau.tolist(), "adev": a.adev.tolist()} for key, a in result.allan.items()},
        "dynamic": None if result.dynamic is None else result.dynamic.to_dict(),
        "bandwidth_hz": result.bandwidth_hz,
        "comparison": None if result.comparison is None else result.comparison.to_dict(),
        "outputs": {
            key: {**m.to_dict(), "flags": list(output_flags(m))} for key, m in result.metrics.items()
        },
        "gaps": {"missing_rows": result.missing_rows, "missing_cells": result.missing_cells},
        "notes": diagnosis(result),
    }
