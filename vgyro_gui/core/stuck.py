"""Samples a gyro sent but did not measure: a channel stuck on one value, or held at a rail.

Both leave numbers that look like data and are not: a stuck stretch has no noise (an Allan deviation
over it falls as 1/tau, and N comes out low), a saturated or clipped one caps the rate (the ADEV of
a 20 s plateau at +300 deg/s dominates every long tau). They are found with rules that adapt to the
gyro's own output, and reported with the words "stuck" or "clipped"; the data stay as recorded.

- **Stuck run**: ``L`` consecutive identical samples where the gyro's own output makes such a run
  improbable. Were the samples independent, a run at value ``v`` would go on with probability
  ``p_v``, the share of samples at ``v`` (a quantized output repeats its common values often, a
  fine-grained one almost never): runs at ``v`` would be geometric, lasting at least ``L`` with
  probability ``p_v^(L-1)``, and ``p_v`` is the fraction of the *other* runs at ``v`` that last 2
  or more (a run is no evidence for itself; counted over runs, so that a few long stuck runs hardly
  move it; over all runs where ``v`` has no other, as for fine-grained data). A run is stuck when
  ``R_v p_v^(L-1)`` < :data:`RUN_FALSE_RATE` (``R_v`` those other runs) and ``L >= MIN_RUN``. The
  rate is a millionth, not a thousandth, as a margin for band-limited outputs, whose repeats are
  not quite independent (on the real ADIS16405, HiPNUC CH104, Xsens MTi-G and MPU-9150 records no
  run is flagged; their longest runs are 4 to 8 samples).
- **Clipped at a rail**: the gyro's largest (or smallest) value holds at least :data:`RAIL_FRACTION`
  of its samples (and :data:`RAIL_MIN_SAMPLES`) and more than :data:`RAIL_PILE_UP` times as many as
  the next value inward: an unclipped distribution thins out towards its extremes, a clipped one
  piles its tail up on the rail.
  Only for gyros with at least :data:`MIN_LEVELS` distinct values (an output of two or three levels,
  far below its quantum, has no tail to pile up).
- A gyro constant over the whole record is stuck by both rules' spirit and is said so directly.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

MIN_RUN = 10
"""Fewest identical consecutive samples for a stuck run (whatever the gyro's repeat rate)."""
RUN_FALSE_RATE = 1e-6
"""Expected number of runs as long by chance, per gyro record, below which a run is stuck."""
RAIL_FRACTION = 1e-3
"""Fewest samples, as a fraction, at a gyro's extreme value for a rail."""
RAIL_MIN_SAMPLES = 10
"""Fewest samples at a gyro's extreme value for a rail (a short record's tail holds 1 to 3 there)."""
RAIL_PILE_UP = 2.0
"""How many times the next value inward the extreme must hold for a rail."""
MIN_LEVELS = 5
"""Fewest distinct values of a gyro for the rail rule."""
#: runs listed in a note at most, per gyro
NOTE_RUNS = 3


@dataclass(frozen=True)
class StuckRun:
    """``length`` samples of gyro ``gyro`` from row ``start`` all equal to ``value`` (deg/s)."""

    gyro: int
    start: int
    length: int
    value: float


@dataclass(frozen=True)
class Rail:
    """Gyro ``gyro`` clipped at ``value`` (deg/s, its largest or smallest): ``samples`` samples there."""

    gyro: int
    value: float
    samples: int


def stuck_runs(x: np.ndarray, gyro: int = 0) -> list[StuckRun]:
    """The stuck runs of one gyro's rates ``x`` (finite; see the module notes)."""
    n = x.size
    if n < MIN_RUN or not _holds_run(x[1:] == x[:-1], MIN_RUN - 1):
        return []  # no MIN_RUN equal samples in a row (a noisy output): no run arrays of the record's length
    change = np.flatnonzero(x[1:] != x[:-1]) + 1
    starts = np.concatenate([[0], change])
    lengths = np.diff(np.concatenate([starts, [n]]))
    # independent samples repeat value v with probability p_v (its share): runs at v are geometric,
    # P(L >= 2) = p_v, counted over the other runs at v (over all runs where v has no other): a run
    # is not evidence for itself, and a few long stuck runs hardly move the count
    at_start, repeated = x[starts], lengths >= 2
    p_all = float(np.count_nonzero(repeated)) / lengths.size
    long = np.flatnonzero(lengths >= MIN_RUN)
    values, which = np.unique(at_start[long], return_inverse=True)
    # per value of a long run: its other runs, and how many of them repeat (the long run does)
    others = np.array([np.count_nonzero(at_start == v) for v in values])[which] - 1
    again = np.array([np.count_nonzero((at_start == v) & repeated) for v in values])[which] - 1
    p = np.where(others > 0, again / np.maximum(others, 1), p_all)
    # others p^(L-1) < RUN_FALSE_RATE  <=>  L - 1 > log(RUN_FALSE_RATE / others) / log(p)
    with np.errstate(divide="ignore"):
        shortest = 1.0 + np.log(RUN_FALSE_RATE / np.maximum(others, 1)) / np.log(p)
    stuck = long[(p == 0.0) | (lengths[long] > shortest)]
    return [StuckRun(gyro, int(starts[k]), int(lengths[k]), float(at_start[k])) for k in stuck]


def _holds_run(flags: np.ndarray, length: int) -> bool:
    """Whether the 1-D boolean ``flags`` hold ``length`` True in a row (arrays of its number of runs only)."""
    edges = np.diff(flags.view(np.int8), prepend=np.int8(0), append=np.int8(0))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return bool(np.any(stops - starts >= length))


def rails(x: np.ndarray, gyro: int = 0) -> list[Rail]:
    """The rails one gyro's rates ``x`` (finite) are clipped at (see the module notes); O(N), no sort."""
    if np.unique(x[:: max(1, x.size // 100_000)]).size < MIN_LEVELS and np.unique(x).size < MIN_LEVELS:
        return []
    found = []
    for extreme, beyond in ((np.max, np.greater_equal), (np.min, np.less_equal)):
        value = extreme(x)
        at = int(np.count_nonzero(x == value))
        if at < max(RAIL_MIN_SAMPLES, RAIL_FRACTION * x.size):
            continue
        rest = x[~beyond(x, value)]  # the values inward of it
        inward = int(np.count_nonzero(rest == extreme(rest)))
        if at > RAIL_PILE_UP * inward:
            found.append(Rail(gyro, float(value), at))
    return found


@dataclass(frozen=True)
class StuckSamples:
    """What :func:`find_stuck` found in an array of gyros."""

    runs: tuple[StuckRun, ...]
    rails: tuple[Rail, ...]
    constant: tuple[int, ...]  # gyros with a single value over the whole record

    @property
    def count(self) -> int:
        return len(self.runs) + len(self.rails) + len(self.constant)

    @property
    def gyros(self) -> set[int]:
        """The gyros with stuck runs, rails or a single value: their results are doubtful."""
        return {r.gyro for r in self.runs} | {r.gyro for r in self.rails} | set(self.constant)

    def note(self, t: np.ndarray, names: tuple[str, ...], unit: str = "deg/s") -> str:
        """One sentence for the user (empty when nothing was found); ``t`` the rows' times, s;
        ``unit`` the samples' (m/s^2 for accelerometers)."""
        parts = [f"{names[g]} is stuck: one value over the whole record" for g in self.constant]
        for g in sorted({run.gyro for run in self.runs}):
            mine = sorted((r for r in self.runs if r.gyro == g), key=lambda r: -r.length)
            total = sum(r.length for r in mine)
            where = ", ".join(
                f"{r.length:,} samples at {r.value:+.4g} {unit} from t = {t[r.start]:.3f} s"
                for r in mine[:NOTE_RUNS]
            )
            more = f" and {len(mine) - NOTE_RUNS} more" if len(mine) > NOTE_RUNS else ""
            runs = f"{len(mine)} run{'s' if len(mine) > 1 else ''}"
            parts.append(f"{names[g]} is stuck in {runs} ({total:,} samples): {where}{more}")
        parts += _rails_note(self.rails, names, unit)
        if not parts:
            return ""
        return (
            "; ".join(parts)
            + ": those samples are not measurements, and the results of "
            + ("that gyro are doubtful" if len(self.gyros) == 1 else "those gyros are doubtful")
        )


#: gyros named in a note of the rails at one value, at most (a 24-gyro board spun past its range has
#: all of them there)
NOTE_RAIL_GYROS = 3


def _rails_note(found: tuple[Rail, ...], names: tuple[str, ...], unit: str) -> list[str]:
    """One clause per rail value: the gyros clipped there (the first :data:`NOTE_RAIL_GYROS` named)
    and their samples at it."""
    parts = []
    for value in sorted({r.value for r in found}, key=lambda v: -v):
        at = [r for r in found if r.value == value]
        counts = [r.samples for r in at]
        if len(at) == 1:
            parts.append(
                f"{names[at[0].gyro]} is clipped at {value:+.4g} {unit} ({counts[0]:,} samples "
                "there: a saturated or clipped output)"
            )
            continue
        named = ", ".join(names[r.gyro] for r in at[:NOTE_RAIL_GYROS])
        more = f" and {len(at) - NOTE_RAIL_GYROS} more" if len(at) > NOTE_RAIL_GYROS else ""
        parts.append(
            f"{len(at)} gyros ({named}{more}) are clipped at {value:+.4g} {unit} ({min(counts):,} to "
            f"{max(counts):,} samples each: a saturated or clipped output)"
        )
    return parts


def find_stuck(data: np.ndarray, rows: np.ndarray | None = None) -> StuckSamples:
    """Stuck runs, rails and constant gyros of ``data`` (N, n) in deg/s (NaN: missing, left out; a
    run's ``start`` is a row of ``data``), over the ``rows`` (boolean (N,); None: all) only: e.g. the
    rows at rest, when the motion is left out of the analysis (a board spun past full scale is clipped
    in its turns, not at rest)."""
    runs, found_rails, constant = [], [], []
    for g in range(data.shape[1]):
        column = data[:, g]
        kept = np.isfinite(column) if rows is None else np.isfinite(column) & rows
        where = None if kept.all() else np.flatnonzero(kept)
        x = column if where is None else column[where]
        if x.size and np.all(x == x[0]):
            constant.append(g)
            continue
        found = stuck_runs(x, g)
        runs += found if where is None else [replace(r, start=int(where[r.start])) for r in found]
        found_rails += rails(x, g)
    return StuckSamples(tuple(runs), tuple(found_rails), tuple(constant))
