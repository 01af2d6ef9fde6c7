"""``vgyro simulate``: write a simulated gyro-array recording with known noise coefficients.

``vgyro simulate [--preset paper] [--samples N | --seconds S] [--rate HZ] [--seed S]
[--units deg/s|rad/s|deg/h] [--digits D] -o FILE [--force]``; the format follows FILE's extension
(``.csv``, ``.tsv``, ``.npz``; see :mod:`vgyro_gui.io.writer`). The paper preset is three gyros at
the levels of the paper's Table 1 (see :data:`vgyro_gui.core.simulation.gyro_array.PAPER_PRESET`). The file's
comments give the preset, the seed (drawn fresh, and written, when none is given) and every
gyro's coefficients, so that the file can be regenerated and its analysis checked.

``--params ANALYSIS.json`` simulates instead the gyros of a saved ``vgyro analyze --json``, from
their identified coefficients (a term not identified is left out), at that analysis' rate and
length unless ``--rate`` / ``--samples`` / ``--seconds`` say otherwise: its analysis should give the
same curve as the measured one wherever the model describes the data.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from vgyro_gui.core.preprocess import RATE_UNITS, to_deg_per_s
from vgyro_gui.core.simulation.from_terms import noise_from_terms
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.errors import DataError
from vgyro_gui.io.channel_names import writable_gyro_names
from vgyro_gui.io.outputs import check_output
from vgyro_gui.io.results import read_analysis
from vgyro_gui.io.writer import FORMATS, write_recording

PRESETS: dict[str, tuple[GyroNoise, ...]] = {"paper": PAPER_PRESET}
#: the paper's record length (450 s at 100 Hz)
DEFAULT_SECONDS = 450.0
#: doubles carry 17 significant digits at most
MAX_DIGITS = 17
#: the most samples per gyro simulate makes: 5e7 (nearly 6 days at 100 Hz) holds an array of a few
#: gyros in about a GB of memory; beyond it a length is a typing mistake, refused before any work
MAX_SAMPLES = 50_000_000


#: ``vgyro simulate --help``, written for a terminal
SIMULATE_HELP = """\
Write a simulated gyro-array recording with known noise coefficients.

  vgyro simulate --preset paper --samples 720000 --rate 100 --seed 1 -o two_hours.csv
  vgyro simulate --params terms.json -o like_mine.csv

The format follows the output's extension: .csv, .tsv or .npz. The paper
preset is three gyros at the levels of the paper's Table 1. The file's comment
lines give the preset, the seed (drawn fresh, and written, when none is given)
and every gyro's coefficients, so the file can be made again and its analysis
checked.

--params ANALYSIS.json simulates instead the gyros of a saved
'vgyro analyze --json', from their identified coefficients (a term not
identified is left out), at that analysis' rate and length unless --rate,
--samples or --seconds say otherwise.
"""


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    """Register ``vgyro simulate``."""
    p = sub.add_parser(
        name,
        help="write a simulated gyro-array recording",
        description=SIMULATE_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--preset", default="paper", choices=sorted(PRESETS), help="noise levels (default paper)")
    p.add_argument(
        "--params",
        type=Path,
        metavar="ANALYSIS.json",
        help="simulate the gyros of a saved 'vgyro analyze --json' from their coefficients (not --preset)",
    )
    length = p.add_mutually_exclusive_group()
    length.add_argument("--samples", type=int, help="number of samples per gyro")
    length.add_argument("--seconds", type=float, help=f"record length in s (default {DEFAULT_SECONDS:g})")
    p.add_argument(
        "--rate", type=float, help="sample rate in Hz (default 100, or the analysis' with --params)"
    )
    p.add_argument("--seed", type=int, help="random seed (default: fresh, written in the file)")
    p.add_argument("--units", default="deg/s", choices=RATE_UNITS, help="rate units (default deg/s)")
    p.add_argument("--digits", type=int, help="round the rates to D significant digits (default: all)")
    p.add_argument("-o", "--output", required=True, type=Path, help="output file: .csv, .tsv or .npz")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.set_defaults(run=run)


def sample_count(samples: int | None, seconds: float | None, rate_hz: float) -> int:
    """Samples per gyro from ``--samples`` or ``--seconds`` (default 450 s) at ``rate_hz``."""
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise DataError(f"--rate {rate_hz:g}: the sample rate must be a positive number of Hz")
    if samples is None:
        seconds = DEFAULT_SECONDS if seconds is None else seconds
        if not (math.isfinite(seconds) and seconds > 0):
            raise DataError(f"--seconds {seconds:g}: the length must be a positive number of seconds")
        samples = round(seconds * rate_hz)
    if samples < 1:
        raise DataError(f"--samples {samples}: at least one sample is needed")
    if samples > MAX_SAMPLES:
        asked = f"--samples {samples}" if seconds is None else f"--seconds {seconds:g} at {rate_hz:g} Hz"
        raise DataError(
            f"{asked}: {samples:.3g} samples per gyro, more than the {MAX_SAMPLES:.3g} simulate makes"
        )
    return samples


def round_significant(values: np.ndarray, digits: int) -> np.ndarray:
    """``values`` rounded to ``digits`` significant digits (1 to 17), as the nearest doubles.

    Each value becomes the double nearest its rounded decimal, so a shortest-repr writer prints at
    most ``digits`` digits. Values below 1e-300 in magnitude become 0.
    """
    if not 1 <= digits <= MAX_DIGITS:
        raise DataError(f"digits: {digits}, use 1 to {MAX_DIGITS} significant digits")
    magnitude = np.floor(np.log10(np.abs(np.where(values == 0, 1.0, values))))
    power = np.clip(digits - 1 - magnitude, -300, 300)  # decimals to keep; negative for large values
    scale = 10.0 ** np.abs(power)  # exact for |power| <= 22
    return np.where(power >= 0, np.round(values * scale) / scale, np.round(values / scale) * scale)


def describe(preset: str, seed: int, noises: tuple[GyroNoise, ...]) -> list[str]:
    """Comment lines recording how a simulated file was made."""
    lines = [
        "source: vgyro simulate (simulated gyro array)",
        f"preset: {preset}",
        f"seed: {seed}",
        "coefficients: IEEE Std 952, Q deg, N deg/h^0.5, B deg/h, K deg/h^1.5, R deg/h^2",
    ]
    for i, g in enumerate(noises, start=1):
        lines.append(f"gyro{i}: " + " ".join(f"{key}={float(getattr(g, key))!r}" for key in "QNBKR"))
    return lines


def write_simulation(
    path: Path,
    preset: str,
    samples: int,
    rate_hz: float,
    seed: int,
    units: str = "deg/s",
    digits: int | None = None,
    noises: tuple[GyroNoise, ...] | None = None,
    names: tuple[str, ...] | None = None,
) -> None:
    """Simulate ``samples`` samples of ``preset`` and write them to ``path`` (replacing it).

    Parameters
    ----------
    path : Path
        Output file; the format follows its extension.
    preset : str
        A key of :data:`PRESETS`.
    samples : int
        Samples per gyro.
    rate_hz : float
        Sample rate, Hz.
    seed : int
        Random seed, written in the comments.
    units : str
        Rate units of the file: deg/s, rad/s or deg/h.
    digits : int, optional
        Round the rates to this many significant digits (text formats print at most 12).
    noises, names : optional
        The gyros to simulate instead of the preset's (``preset`` then names their source), and
        their column names.
    """
    noises = PRESETS[preset] if noises is None else noises
    gyros = simulate_array(noises, samples, rate_hz, seed=seed) / to_deg_per_s(1.0, units)
    if digits is not None:
        gyros = round_significant(gyros, digits)
    t = np.arange(samples) / rate_hz
    comments = describe(preset, seed, noises)
    if names is not None:  # a saved analysis' names, as a file vgyro reads back can hold them
        names, renamed = writable_gyro_names(names)
        comments = [*comments, *renamed]
    write_recording(path, t, gyros, names=names, units=units, comments=comments, rate_hz=rate_hz)


def run(args: argparse.Namespace) -> int:
    """Check the arguments, simulate and write the file; prints one summary line."""
    path: Path = args.output
    if path.suffix.lower() not in FORMATS:
        raise DataError(f"{path}: unknown recording format '{path.suffix}' (use {', '.join(FORMATS)})")
    check_output(path, force=args.force, inputs=(args.params,))
    preset, noises, names, rate = args.preset, None, None, args.rate
    if args.params is not None:
        saved = read_analysis(args.params)
        noises = tuple(noise_from_terms(terms) for _, terms in saved.gyros)
        names = tuple(name for name, _ in saved.gyros)
        preset = f"terms of {args.params}"
        rate = rate if rate is not None else saved.rate_hz
        if args.samples is None and args.seconds is None and saved.samples is not None:
            args.samples = saved.samples
    rate = 100.0 if rate is None else rate
    samples = sample_count(args.samples, args.seconds, rate)
    if args.digits is not None and not 1 <= args.digits <= MAX_DIGITS:
        raise DataError(f"--digits {args.digits}: use 1 to {MAX_DIGITS} significant digits")
    if args.seed is not None and args.seed < 0:
        raise DataError(f"--seed {args.seed}: the seed must be a whole number >= 0")
    seed = int(np.random.SeedSequence().entropy) if args.seed is None else args.seed
    write_simulation(path, preset, samples, rate, seed, args.units, args.digits, noises, names)
    count = len(PRESETS[args.preset] if noises is None else noises)
    shape = f"{samples} samples x {count} gyros at {rate:g} Hz ({args.units})"
    print(f"wrote {path}: {shape}, seed {seed}")
    return 0
