"""``vgyro fuse``: the two virtual gyroscopes of a static recording, their 1-sigma and the dynamic check.

``vgyro fuse FILE [--samples N] [--arma P,Q] [--method ls|mle] [--omega-std X] [--detrend ORDER]
[--noise-detrend ORDER] [--r-without-quantization] [--warmup FRACTION] [--params ANALYSIS.json]
[--output FUSED.csv] [--json]``
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from vgyro_gui.core.fusion_pipeline import MIN_SAMPLES, FusionOptions, FusionResult, fuse
from vgyro_gui.core.noise_terms import TERMS, Coefficient, NoiseTerms, term
from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    p = sub.add_parser(
        name,
        help="fuse a static recording into the paper's two virtual gyroscopes",
        description="Conventional (VG1) and ARMA-improved (VG2) virtual gyroscopes of a static "
        "recording: 1-sigma of each gyro, the plain mean, VG1 and VG2 after a warm-up, the ratio "
        "VG1/VG2, and a dynamic check (RMS error on a simulated turntable profile). Rates in deg/s.",
    )
    p.add_argument("file", help="recording (CSV/TSV/.npz), at least 2 gyro columns")
    p.add_argument("--samples", type=int, metavar="N", help="use the first N samples (default: all)")
    p.add_argument("--arma", type=_arma_order, default=(2, 1), metavar="P,Q", help="ARMA order (2,1)")
    p.add_argument("--method", choices=("ls", "mle"), default="ls", help="ARMA fit (default ls)")
    p.add_argument(
        "--omega-std",
        type=float,
        metavar="X",
        help="per-step std of omega's random walk, deg/s (default: K_min sqrt(T) of the gyros)",
    )
    p.add_argument(
        "--detrend",
        type=_order,
        default=3,
        metavar="ORDER",
        help="polynomial removed from the data fused, 0-5 or none (3)",
    )
    p.add_argument(
        "--noise-detrend",
        type=_order,
        default=None,
        metavar="ORDER",
        help="polynomial removed before the noise-term fit (none)",
    )
    p.add_argument(
        "--r-without-quantization",
        action="store_true",
        help="leave the quantization variance 2 Q^2 / T^2 out of R (default: in, where Q is identified)",
    )
    p.add_argument(
        "--warmup",
        type=float,
        default=0.1,
        metavar="FRACTION",
        help="leading fraction left out of the metrics (0.1)",
    )
    p.add_argument(
        "--params", type=Path, metavar="ANALYSIS.json", help="noise terms from a saved 'vgyro analyze --json'"
    )
    p.add_argument("--output", type=Path, metavar="FUSED.csv", help="write t, the gyros, VG1, VG2")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    rec = load_recording(args.file, min_samples=MIN_SAMPLES)
    if rec.gaps:
        rec = rec.longest_segment()
    for warning in rec.warnings:
        sys.stderr.write(f"warning: {args.file}: {warning}\n")
    if rec.n_gyros < 2:
        raise DataError(f"{args.file}: fusion needs at least 2 gyro columns, the file has {rec.n_gyros}")
    data, t = rec.gyros, rec.t
    if args.samples is not None:
        if not MIN_SAMPLES <= args.samples <= rec.samples:
            raise DataError(
                f"{args.file}: --samples {args.samples}: must be {MIN_SAMPLES} to {rec.samples}"
                " (the samples in the file)"
            )
        data, t = data[: args.samples], t[: args.samples]
    terms = load_params(args.params, rec.names) if args.params is not None else None
    options = FusionOptions(
        detrend_order=args.detrend,
        noise_detrend_order=args.noise_detrend,
        arma_order=args.arma,
        arma_method=args.method,
        omega_std=args.omega_std,
        warmup_fraction=args.warmup,
        quantization_in_r=not args.r_without_quantization,
    )
    try:
        result = fuse(data, rec.rate_hz, rec.names, options, terms)
    except DataError as exc:
        raise DataError(f"{args.file}: {exc}") from None
    if args.output is not None:
        write_recording(
            args.output,
            t,
            np.column_stack([result.fused, result.vg1, result.vg2]),
            names=[*result.names, "vg1", "vg2"],
            comments=(
                f"vgyro fuse {args.file}: gyro columns as fused (detrend order {args.detrend})",
                "vg1, vg2: omega state of the conventional and the ARMA virtual gyroscope",
            ),
            rate_hz=result.rate_hz,
        )
    if args.json:
        json.dump(result_to_json(result), sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(result_to_text(result))
    return 0


def load_params(path: Path, names: tuple[str, ...]) -> tuple[NoiseTerms, ...]:
    """The noise terms of each gyro from a saved ``vgyro analyze --json``.

    Raises
    ------
    DataError
        Naming the file and the missing or bad key, or a gyro count that does not match the recording.
    """
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataError(f"{path}: no such file") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DataError(f"{path}: not a JSON file from 'vgyro analyze --json' ({exc})") from None
    gyros = _key(doc, "gyros", path, "")
    if not isinstance(gyros, list):
        raise DataError(f"{path}: 'gyros' must be a list")
    if len(gyros) != len(names):
        raise DataError(f"{path}: noise terms for {len(gyros)} gyros, but the recording has {len(names)}")
    out = []
    for i, gyro in enumerate(gyros):
        where = f"gyros[{i}]"
        _key(gyro, "name", path, where)
        coefficients = _key(gyro, "coefficients", path, where)
        out.append(NoiseTerms(**{name: _coefficient(coefficients, name, path, where) for name in TERMS}))
    return tuple(out)


def _coefficient(coefficients: object, name: str, path: Path, where: str) -> Coefficient:
    entry = _key(coefficients, name, path, f"{where}.coefficients")
    here = f"{where}.coefficients.{name}"
    values = {}
    for field in ("value", "sigma", "upper_bound"):
        v = _key(entry, field, path, here)
        if v is not None and not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
            raise DataError(f"{path}: '{here}.{field}' must be a number >= 0 or null, got {v!r}")
        values[field] = None if v is None else float(v)
    unit = term(name).unit
    if isinstance(entry, dict) and entry.get("unit", unit) != unit:
        raise DataError(f"{path}: '{here}.unit' is {entry['unit']!r}, expected {unit!r}")
    return Coefficient(values["value"], values["sigma"], values["upper_bound"], unit)


def _key(doc: object, key: str, path: Path, where: str) -> object:
    if not isinstance(doc, dict) or key not in doc:
        full = f"{where}.{key}" if where else key
        raise DataError(f"{path}: missing key '{full}' (expected the output of 'vgyro analyze --json')")
    return doc[key]


def result_to_json(result: FusionResult) -> dict[str, object]:
    """The ``--json`` document: the issue's keys, plus the parameters, warm-up, Allan deviations and
    the dynamic check."""
    arma = result.arma
    return {
        "samples": result.samples,
        "rate_hz": result.rate_hz,
        "single": [{"name": n, "std": s} for n, s in zip(result.names, result.single_std)],
        "mean": {"std": result.mean_std},
        "vg1": {"std": result.vg1_std},
        "vg2": {
            "std": result.vg2_std,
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
                {"name": t.name, "N": t.N_deg_rh, "K": t.K_deg_h15, "Q": t.Q_deg, "sources": t.sources}
                for t in result.terms
            ],
            "units": {"N": "deg/h^0.5", "K": "deg/h^1.5", "Q": "deg", "omega_std": "deg/s"},
            "correlation": result.correlation.tolist(),
        },
        "allan": {key: {"tau_s": a.tau.tolist(), "adev": a.adev.tolist()} for key, a in result.allan.items()},
        "dynamic": None if result.dynamic is None else result.dynamic.to_dict(),
    }


def result_to_text(result: FusionResult) -> str:
    """A readable summary: the 1-sigma table, the ARMA model and the dynamic check."""
    dyn = result.dynamic
    rms = {} if dyn is None else {**dict(zip(dyn.names, dyn.single_rms)), "mean": dyn.mean_rms}
    if dyn is not None:
        rms.update(vg1=dyn.vg1_rms, vg2=dyn.vg2_rms)
    rows = [*zip(result.names, result.single_std), ("mean", result.mean_std)]
    rows += [("vg1", result.vg1_std), ("vg2", result.vg2_std)]
    lines = [
        f"{result.samples} samples at {result.rate_hz:g} Hz, 1-sigma after the first "
        f"{result.warmup_samples} (warm-up); omega step {result.omega_std:.3g} deg/s "
        f"({result.omega_std_source})",
        f"{'output':<12}{'1-sigma deg/s':>16}{'dynamic RMS deg/s':>20}",
    ]
    for name, std in rows:
        lines.append(f"{name:<12}{std:>16.4e}{rms.get(name, float('nan')):>20.4e}")
    a = result.arma
    lines.append(f"ratio VG1/VG2: {result.ratio:.4f}")
    lines.append(
        f"ARMA model of VG1: ar={[round(float(v), 5) for v in a.ar]} "
        f"ma={[round(float(v), 5) for v in a.ma]} sigma2={a.sigma2:.5g} ({a.message})"
    )
    for t in result.terms:
        fallbacks = [k for k, s in t.sources.items() if s != "fit"]
        if fallbacks:
            lines.append(f"{t.name}: " + ", ".join(f"{k} {t.sources[k]}" for k in fallbacks))
    return "\n".join(lines) + "\n"


def _arma_order(text: str) -> tuple[int, int]:
    try:
        p, q = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected P,Q such as 2,1") from None
    if p < 0 or q < 0 or p + q == 0 or p > 10 or q > 10:
        raise argparse.ArgumentTypeError(f"'{text}': P and Q must be 0 to 10, not both 0")
    return p, q


def _order(text: str) -> int | None:
    if text.lower() == "none":
        return None
    try:
        order = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected a polynomial order 0 to 5 or 'none'") from None
    if not 0 <= order <= 5:
        raise argparse.ArgumentTypeError(f"'{text}': the order must be 0 to 5 or 'none'")
    return order
