"""Allan deviation: the overlapping estimate on Stable32's tau grids (:mod:`.deviation`), noise
identification (:mod:`.noise_id`), EDF and chi-square bounds (:mod:`.confidence`), and the
covariance between AVAR estimates at different taus used by the noise fit (:mod:`.covariance`).

The public contract ``vgyro_gui.core.allan.allan_deviation`` is re-exported here.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

core.allan (package: deviation, noise_id, confidence, covariance)

```python
allan_deviation(data, rate, taus="octave", data_type="rate", confidence=True, progress=None) -> AllanResult
AllanResult(tau, m, adev, n, alpha, lo, hi, edf)   # frozen dataclass of 1-D arrays; tau in s, adev in data
    units
tau_grid(n_samples, rate, taus="octave") -> np.ndarray of averaging factors m (ints)
```
`alpha`, `lo`, `hi`, `edf` are `None` when `confidence=False`. `data` is 1-D. For `data_type="angle"`,
`data` is the integrated angle (phase), and the deviation is of its rate.
Grids, as Stable32 (checked against its files): "octave", "decade" (1, 2, 4, 10, 20, 40, ...), "all",
"log" (10 per decade) or "log:N" (N per decade), all up to m = n_samples // 4 (n_samples = rate
samples = angle samples - 1); an array of taus in s is rounded to m, sorted, de-duplicated, and may
reach n_samples // 2 (one term). Bad data or parameters raise `DataError`; at least 4 rate samples.
Missing samples: rate `data` may hold NaN (the agreed representation of gaps: the recording on its
regular grid, `Recording.on_grid()`); `core.allan.gapped` averages each window over the samples
present and skips a term when either window is under `MIN_PRESENT` (90 %) full (at m < 10: exactly
the terms touching a gap). `n` = terms used; EDF = `greenhall_edf(alpha, m, n + 2m)` (a gap-free
record with that many terms); a tau without a usable term is left out. Without NaN the ordinary
path runs, bit for bit as before. Bias and choices: the module docstring. inf is still a DataError.
Speed (`tests/benchmarks/bench_allan_gaps.py`, 10^7 samples, octave taus, same run, load 1.7-3):
with gaps 1.1-1.5x the gap-free time with confidence (noise ID shared; runs up to 2.1x seen), and
1.3-1.7x for the deviation alone: the 1.5x target is not met in every run. The extra is mostly
the division of window sums by their counts and the second cumulative sum it reads (the module
docstring says how the work is done).
Noise ID: lag-1 autocorrelation with >= 30 averaged points, else B1 (alpha 0, -1 or -2 only); see
`core.allan.noise_id`. EDF and bounds: `core.allan.confidence.greenhall_edf(alpha, m, n_phase)`,
`chi2_bounds(adev, edf)`. `progress` is called once per tau.
`AllanResult.kind` says which deviation `adev` holds ("adev" here); `tau_grid(..., largest=None)`
takes another top m for named grids.

core.allan.deviations (MDEV, overlapping HDEV, TOTDEV)

```python
DEVIATIONS = ("adev", "mdev", "hdev", "totdev"); LABELS[kind] -> "modified Allan deviation", ...
deviation(data, rate, kind="adev", taus="octave", data_type="rate", confidence=True, progress=None) ->
    AllanResult
deviation_curves(data, rate, kinds=DEVIATIONS, taus="octave", progress=None) -> {kind: AllanResult}
greenhall_edf(alpha, m, n_phase, d=2, modified=False)   # confidence.py: d=3 Hadamard, modified=True MDEV
```
Same phase, checks and noise identification as `allan_deviation` ("adev" delegates to it); `n` is
Stable32's `#` (N-3m+1, N-3m, N-2 for N phase points); named grids reach n//4 (n//2 for TOTDEV),
explicit taus n//3 (n//2). EDFs: Greenhall (MDEV d=2 F=1; HDEV d=3 F=m), TOTDEV SP 1065 Table 7 for
FM noise and Table 5's simple ADEV formulas for PM (the module docstring says where and why).
Missing samples (NaN rate data): MDEV and HDEV are gap-tolerant as the ADEV (window means over the
samples present; a term is skipped when any window it uses is under `MIN_PRESENT` full: HDEV's 3,
MDEV's 2m); `n` = terms used, EDF = Greenhall's for `n + 3m - 1` (MDEV) / `n + 3m` (HDEV) phase
points, streamed chunk by chunk from `GappedPhase.window_means(m, low, high, out)` and
`GappedPhase.skipped_terms(m, bands, terms)` (a `SkippedTerms`, `.zero(d, start)`, `.total`). TOTDEV is not
  defined across gaps: it is computed on the longest gap-free stretch and
`AllanResult.note` says so (`vgyro analyze --deviation totdev` prints it; JSON `deviation.note`).
Without NaN the ordinary path runs, bit for bit as before. `AllanResult.note` is "" otherwise.
Checked against Stable32's tables (`tests/data/stable32`, excerpts from allantools' test suite) on
the four reference sets and against allantools; `tests/benchmarks/bench_deviations.py`.
"""

from vgyro_gui.core.allan.deviation import AllanResult, allan_deviation, tau_grid

__all__ = ["AllanResult", "allan_deviation", "tau_grid"]
