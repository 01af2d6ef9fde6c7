"""Files: reading and validating recordings (bounded by :mod:`.files` and :mod:`.shape_limits`),
sessions and results; every file written goes through :mod:`.outputs`.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

io.loader (reading recordings) and io.writer

```python
load_recording(path, *, units=None, data_type=None, rate_hz=None, min_samples=2, time_unit=None,
               time_column=None, gyro_columns=None, progress=None) -> Recording   # progress(fraction
            #   of a CSV's bytes read); raising core.progress.Cancelled or returning False cancels it;
            #   a CSV's gyros hold the parsed table's memory alone (compacted; t, host_t copies)
read_table(path, *, progress=None) -> csv_parse.Table   # io.csv_stream: 1 MB blocks parsed into one
            #   float64 array (peak ~2x the numbers' float64 size); refused up front when the numbers
            #   will not fit (files.available_memory, PEAK_FACTOR 2); a line over 1 MB is refused
assign_roles(names, *, time_column=None, gyro_columns=None) -> ColumnRoles   # io.column_roles:
        #   time/host_time/seq index, time_unit and rate_units the names declare, gyros, aux, ignored, notes
Recording   # core.recording (re-exported by io.loader); frozen, read-only arrays: path, t (s), gyros
            #   (N x n, deg/s, rate), names, rate_hz,
            #   host_t (s) | None, seq (int64) | None, gaps (tuple[Gap]), units (as read, canonical),
            #   data_type (as read), comments, warnings,
            #   .samples, .n_gyros, .gyro(index or name) -> (N,), .longest_segment() -> Recording,
            #   .clock (io.clock.Clock | None), .missing (samples lost in the gaps),
            #   .on_grid() -> (t_grid (M,), data (M, n) with NaN rows where missing, present (M,) bool)
Gap(index, t_before, t_after, missing)   # io.gaps; a jump between rows index-1 and index
find_gaps(t, seq=None, period=None, threshold=None) -> tuple[Gap]   # io.gaps: t step > 1.5 x
                                         #   median step, or seq step != 1; missing = rint(step /
                                         #   period) - 1; threshold: gap_threshold(steps) if known
grid_positions(samples, gaps) -> (N,) int64   # io.gaps: each row's slot on the regular grid
fill_missing_rows(t, values, rate_hz, previous_t=None) -> (t_grid, values_grid)   # io.gaps: NaN rows
                                         #   for dropped frames (live fusion feeds the filters these);
                                         #   at most MAX_FILLED_ROWS (100,000) a block: a longer jump,
                                         #   a step back or a non-finite t is a restart (no NaN rows)
Clock(rate_hz, jitter_s, steps)          # io.clock: .relative_jitter, .summary()
measure_clock(t, threshold=None) -> Clock | None   # mean rate over gap-free steps, jitter = std of those
write_recording(path, t, gyros, names=None, units="deg/s", data_type="rate", comments=(),
                sidecar=None, *, rate_hz=None, host_t=None, seq=None) -> Path
```
- Reading: `.npz` (arrays `gyros` N x n or N, optional `t`, `host_t`, `seq`, `names`, `units`,
  `data_type`, `rate_hz`, `comments`, `missing`); a NaN cell is refused unless the file declares
  `missing: nan` (a `#` comment or an `.npz` array; `write_recording(..., missing=True)` and
  `fuse --output` write it): its NaN gyro cells are then values not measured, with a note, and a
  row with no gyro value is still refused (a gap is a row left out); anything else is text: delimiter
      sniffed (tab , ; | or
  whitespace; with ; or tab a decimal comma is accepted; cells may be quoted), `#`, `//` and `%`
  comment lines anywhere, a header in the last comment line above a first row of numbers (EuRoC),
  blank lines skipped, UTF-8 (BOM allowed; non-UTF-8 read as Latin-1 with a warning). Column roles
  come from `io.column_roles.assign_roles` (its docstring lists the conventions: `t`, else `time`,
  `timestamp`..., else the first name declaring a time unit, in any language; units in names, per
  gyro column (mixed units each converted; a gyro column without one beside others that declare
  one refused); counters; magnitudes/intervals/extra times left out with a note;
  `--time-column`/`--gyro-columns` win; a gyro rising at every row of a file without time is warned
  of as a clock). Columns `t`, `host_t`, `seq`
  (case-insensitive) are special; columns whose names start with `acc`, `temp` or `mag` (any case)
  are auxiliary channels (accelerometer m/s^2, temperature degC, magnetometer uT; `AUX_PREFIXES`,
  `aux_unit(name)`; a unit in the name, `acc_x [g]`, converted by `AUX_UNIT_FACTORS` /
  `aux_factor(name)`, the unit then leaving the name; an undeclared triad averaging about 1 m/s^2
  warned of as being in g), kept in `Recording.aux` (name -> read-only (N,) array, cut like the
  gyros by angle differencing, `longest_segment` and the Allan tab's range), never gyros; every
  other column is a gyro and keeps its name. A file of auxiliary columns only is a `DataError`.
- Declared values: argument, else a comment `# units: rad/s`, `# data: angle` (or `data_type`),
  `# rate_hz: 100`, else the sidecar (`FILE.csv.json` as the recorder and the writer make it; a
  `FILE.json` only when it holds the marker key `SIDECAR_MARKER = "vgyro_sidecar"`, which both write
  (value 1), so `vgyro analyze FILE.csv --json > FILE.json` is never read as metadata; keys `units`,
  `data_type`, `rate_hz`, others ignored; sidecar `gaps` are not used, the data shows them), else
  deg/s rate. rate_hz: declared, else the clock's mean rate over the gap-free stretches
  of t (`io.clock`; not the most common step), else 100 Hz with a warning. Jitter over 10 % of the
  step earns a warning; a clock under 1 Hz (t probably in ms or us) a warning naming
  `--time-unit`; `load_recording(..., time_unit="s"|"ms"|"us")` scales t. A
  declared rate more than 1 % off what t shows earns a warning. No `t`: t = arange(N)/rate, or from
  `seq` (lost frames leave holes) when there is one. A sidecar that is not valid JSON is ignored with a
  warning (the recording still loads).
- Angle data: differenced within each gap-free stretch (the difference across a gap is dropped), so N-1
  rates without gaps; `t[k]` is the end of interval k. Delta-angle: rate = delta x rate_hz, N samples.
  For angle data, units name the angle unit (deg/s and deg/h mean deg); angle units for rate data are
  refused.
- seq gaps unwrap at 2^8, 2^16 or 2^32 (the narrowest width holding every value) when the step back is
  a wrap; otherwise a restart (a Gap with missing from t, maybe 0).
- `longest_segment()` appends 'using the longest gap-free segment: rows A-B of N (...)' (1-based,
  inclusive) to `warnings`; without gaps it returns the recording itself.
- Errors: `DataError("FILE line N[, column 'c']: problem")` (npz: `row N`); a partial last line
  without a newline (wrong field count, non-numeric, or t not increasing) is dropped with a warning;
  a complete last line without newline is kept. Fast path `np.loadtxt`, precise row parser on failure.
- Writing: `.csv` (comma) / `.tsv`, `.tab`, `.txt` (tab) with `# vgyro recording`, `# units:`,
  `# data:`, `# rate_hz:` (when given) and the comments; t to 1 ns, host_t to 1 us, gyros to 12
  significant digits; `.npz` exact. Written to a temporary file and renamed. `sidecar` goes to
  `FILE.csv.json` (`io.loader.sidecar_path`, as the recorder). Bad arrays or names, NaN/inf or a t that does
    not increase raise `ValueError` (the
  loader would refuse the file); unknown extension or unwritable path `DataError`.

io.files (safe reading and writing; issue 19)

```python
check_readable(path, what="file", *, bag_ok=False) -> os.stat_result  # regular files only (a ROS 2
    # bag directory with bag_ok); FIFO, character/block device, socket, directory: one-line DataError
read_bounded(path, limit, what="file") -> bytes     # refused up front beyond `limit` bytes; O_NONBLOCK
open_regular(path, what="file") -> context manager (stream, size)  # the same checks, for streaming readers
available_memory() -> int          # least of MemAvailable, room under RLIMIT_AS (ulimit -v), cgroup v2
    limit
recording_byte_limit() -> int      # .npz only: available_memory() / LOAD_MEMORY_FACTOR (8)
read_json(path, what="JSON", *, max_bytes=64 MB, max_depth=64) -> object  # BOM accepted; NaN refused
read_toml(path, ...), read_document(path, ...) (JSON or TOML by suffix), check_shape(document, ...)
read_yaml(path, ...)   # ruamel's safe loader, bounded as read_json (a ROS 2 metadata.yaml)
    # depth <= 64 and <= 2,000,000 values, the key named where a limit is passed
# io.outputs (every file written; see its module docstring)
check_output(path, *, force=False, inputs=(), option="--output") -> Path  # never an input or an input's
    # sidecar, an existing plain file only with force, never a directory
check_outputs({option: path}, *, force, inputs); check_recording_target(path, force=)  # record -o
OutputFile(path, binary=, what=) / write_output(path, write(stream), *, binary=False, what="file")
    # a plain file: temporary + fsync + rename (a symlink kept); a FIFO, tty or "-": written through
replace_text(path, text, *, what=, in_place_when_full=False)   # the recorder's sidecar: on ENOSPC an
    # existing file is rewritten in place; DiskFull (a DataError) for a full disk
```
Every reader goes through these: `load_recording`, sidecars, `--params` (`io.results.read_analysis_terms`),
sessions. Every writer that replaces a file does too: `write_recording`, the coefficient exports, the
fusion export (`gui/fusion/report.py`), `save_session`. The recorder writes in place to a new file.

Values outside physical sense are `DataError`s naming the cell (`io.readers`): any cell beyond
`MAX_CELL` (1e100) before units; after units |rate| > `MAX_RATE_DEG_S` (1e6 deg/s); a gyro whose
every non-zero rate is below `MIN_PEAK_DEG_S` (1e-30 deg/s: an error, not a rescaling; the analysis
keeps full precision to about 1e-70 deg/s, measured); a sample rate (declared or from t) outside
`RATE_RANGE_HZ` (1e-3..1e6 Hz); |t| or |host_t| > `MAX_TIME` (1e20 s); seq beyond 2^53 or repeating
the previous number; non-ASCII characters in a data cell; column names equal apart from case;
complex arrays in an `.npz`. `read_analysis_terms(path, names, by_order=False)` matches gyros by
name (`vgyro fuse --params-by-order` pairs by position) and refuses booleans, negative values,
values above `MAX_COEFFICIENT` (1e12 customary units) and N below `MIN_ANGLE_RANDOM_WALK`; it also
reads the Allan tab's coefficient JSON (`terms` for `coefficients`).

Names (`io.channel_names`, issue 35): one round-trip rule for every gyro name that enters (a frame
description, the recorder, an `.npz`'s `names`, the writer): `gyro_name_problem(name)` refuses a name
that would break a header (blank, comma, tab, quote, control character, leading `#`, spaces around
it), that a header would give another role (`assign_roles(["t", name])`: t, host_t, a counter, a time,
acc*/temp*/mag*/a_x, a magnitude, a clipping counter) or that declares a unit; `check_gyro_names`
adds repeats ignoring case (one `DataError` line). Names read from a file may fail the rule (PX4's
`gyro_rad[0]`): `writable_gyro_names(names, taken)` renames those for `fuse --output` and `simulate
--params` (`gyro{i}`, a comment line per rename), so that every file written reads back.

io.rosbag and io.sources (ROS bags in)

```python
open_recording(path, *, topic=None, units=None, data_type=None, rate_hz=None, min_samples=2) -> Recording
    # io.sources: a ROS bag -> read_bag, anything else -> load_recording (the CLI and the GUI use it)
read_bag(path, topic=None, *, rate_hz=None, min_samples=2, progress=None) -> Recording   # io.rosbag;
            #   progress(fraction of the topics' messages read), Cancelled or False stops it
imu_topics(path) -> tuple[str]; is_bag(path) -> bool; rostopic_of(recording, gyro=None) -> str | None
```
`rosbags` (pure Python) is imported in `io.rosbag` only; a bag that is not a regular file (a FIFO
named `x.bag`) is refused before it, and a ROS 2 folder's `metadata.yaml` is read first by
`io.rosbag_metadata.check_metadata` (4 MB, 64 levels, 200,000 values; every key rosbags reads
type-checked; its storage files regular). ROS 1 `.bag`, ROS 2 folders, `.mcap` and
`.db3` files; `sensor_msgs/Imu` angular velocity (rad/s) -> `gyro_x/y/z` in deg/s, linear
acceleration -> `aux` `acc_x/y/z` (m/s^2), `t` from the header stamps (int ns, minus the first;
receive stamps when all headers are zero), `comments` `rostopic: /topic`. Several topics: channels
`gyro_x:/topic`, aligned on the first topic's stamps (nearest within half a period; unmatched
messages dropped with a warning; different rates refused). `units`/`data_type` for a bag and `topic`
for a file are `DataError`s, as are a missing, corrupt or Imu-less bag (naming the file).
Messages are decoded in blocks of 65,536 by `io.imu_decode` (NumPy views, each block's first and
last message checked against rosbags; any other layout falls back to rosbags per message). Measured
on 50,000 messages: MCAP 0.65 s, ROS 1 1.1 s, 2.6x and 2.0x faster than deserialising each (the
rest is rosbags' own message iteration).

io.results and io.kalibr (the exports of issue 16)

```python
CoefficientExport(gyros, mode, rate_hz, samples, source=None, ranges={}, settings={}, notes=(),
                  joint_gyros=(), accels=(), rostopic=None)      # joint_gyros, accels, rostopic: Kalibr
coefficient_export(result, source=None, accels=None, rostopic=None) -> CoefficientExport  # vgyro analyze
write_coefficients_csv(path, export); write_coefficients_json(path, export)
write_allan_curve_csv(path, ((gyro, {kind: AllanResult}), ...), rate_hz, samples, source=None)
    # CURVE_COLUMNS: gyro, deviation, tau_s, m, value, lo, hi (deg/s), n, alpha, edf
io.kalibr
kalibr_yaml(export, gyro=None, accel_noise_density=None, accel_random_walk=None) -> (text, notes)
write_kalibr_yaml(path, ...same) -> notes; kalibr_values(...) -> (KalibrValue, ...)
check_accelerometer(has_channels, noise_density, random_walk) -> bool   # True: the given values
```
Kalibr: every `ImuParameters` key (`KALIBR_KEYS`), 10 significant digits, YAML 1.1 floats. N and K
of `gyro`, or the largest over the gyros (identified values before bounds); in range mode a term
without a slope-fit value comes from `joint_gyros`. Accelerometer: the given SI values, else the
joint fits of the `acc*` channels (`core.analysis.analyze_channels`, factors without pi/180), else
`DataError` saying how to give them. A value from a 2-sigma bound is commented as such and returned
in `notes` (the CLI prints them as warnings, the GUI in its status line).


io.results (every result document, written and read)

```python
analysis_to_json(RecordingAnalysis) -> dict          # vgyro analyze --json
read_analysis_terms(path, names) -> tuple[NoiseTerms, ...]   # vgyro fuse --params; DataError naming file
    and key
fusion_to_json(FusionResult) -> dict                 # vgyro fuse --json, the report, sessions
CoefficientExport(...)   # and the Kalibr file, the Allan curve CSV: see "io.results and io.kalibr" above
write_coefficients_csv(path, export), write_coefficients_json(path, export), coefficient_rows(export)
format_coefficient(Coefficient | None) -> "0.3546 ± 0.0093" | "< 156 (2σ)" | "—"
```


io.session

`save_session(path, state) -> Path` (atomic, validated before writing), `load_session(path) -> dict`
(`DataError` naming the file and the dotted key), `SESSION_SUFFIX = ".vgyro"`; the schema
(`{"vgyro_session": 1, "recording": {...}, "allan": {...}, "fusion": {...}, "results": {...}}`) is in
the module docstring. The recording is found by its path relative to the session first, then the
absolute one. Optional `recording.units` / `recording.data_type` (what the file was read as;
absent in older sessions) are passed to `load_recording` when the session opens. Read with
`io.files.read_json` (regular file, 64 MB, 64 levels, BOM); numbers range-checked (`samples` up to
2^31 - 1, `arma_p`/`arma_q` 0..10, taus up to `MAX_TAU_S`, rates in `RATE_RANGE_HZ`, terms up to
`MAX_COEFFICIENT`, correlation entries in [-1, 1] and square), so the tabs never see an absurd value.
"""
