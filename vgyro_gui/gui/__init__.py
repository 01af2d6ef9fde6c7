"""The Qt application (PySide6 + pyqtgraph). The only package that may import Qt.

Contracts in detail (the map is DEVELOPERS.md)
----------------------------------------------

gui

- `app.make_application()` creates the QApplication and installs `gc_guard` (Python's cyclic GC runs
  only from a GUI-thread timer: a collection in a worker thread could destroy widgets there and
  deadlock Qt). `app.run_app(args)` applies the `vgyro gui` options.
- `workers.TaskRunner`: `submit(fn)` runs `fn(progress)` in the QThreadPool, cancelling the job it
  supersedes; signals `progress(float)`, `finished(object)`, `failed(str)`, `cancelled()`,
  `running_changed(bool)` for the current job only; `shutdown()` cancels and waits, and from then on
  `submit` starts nothing (returns 0) and no signal is emitted (a window closing during a read prints
  no traceback; `tests/gui/test_clean_exit.py`).
- `analysis_service.AnalysisService(workspace)`: runs the workspace's analyses in a worker;
  `request(rec, request, live=False)` starts nothing when that analysis is stored (re-emits it) or
  running; `running`, `running_for(rec)`, signals `progress`, `running_changed`, `failed(str, live)`,
  `cancelled`. The Allan tab's `runner` is this service.
- `main_window.MainWindow` owns the `Workspace`, the `AnalysisService` and the three tabs (views of
  the workspace: `AllanTab(parent, workspace, service)`, `FusionTab(parent, workspace, service)`; alone
  they make their own). `recording` is the workspace's. Reading a file shows its progress (the bytes of a
  CSV, the messages of a bag; an `.npz` a busy bar) and Cancel in the status bar (Cancel stops the
  reader), then the analysis' progress.
  Each tab sits in a scroll area (`current_tab()` is the tab in front; the window's minimum is
  `MINIMUM_SIZE`, so a 1024 x 700 screen holds it). A file or session that fails to open leaves
  Open recent (`forget_recent(path)`); one refused on a bad row gets "Skip bad rows and open" in its
  dialog (`gui.read_error.offers_skip`; `open_file(..., skip_bad_rows=True)`, kept by a re-read in other
  units); `show_error(message, action=None)`, `show_event(message)` (an event for `EVENT_MESSAGE_MS`,
  then the state). `vgyro gui --geometry WxH` sizes the window (`app.screenshot_size`).
  Menus: Analysis > Run VG1 + VG2 (Ctrl+R, `run_fusion()`), Help >
  User guide (F1; `gui.help.user_guide_dialog`: `resources/guide/user_guide.md`, built by
  `scripts/make_user_guide.py` from `docs/user_guide.md` and the README), Keyboard shortcuts
  (`gui.help.shortcuts_dialog`, read off the menus), About.
  - Tables: `gui.widgets.table_copy.install_copy(table)` gives "Copy" / "Copy whole table" and Ctrl+C
    (tab-separated with headers; `table_text(table, selection_only)`); on the coefficient, 1σ,
    comparison, terms and correlation tables.
  - `gui.allan.term_help`: `term_tooltip(term)`, `reading_text(term)` (how IEEE Std 952 reads each
    term; B = the floor / 0.664), `few_points_warning(RangeFit)` (under `MIN_CHECKED_POINTS` = 3).
  - `AcquisitionTab(parent, workspace)`: signals `error(str)`, `analyse_requested(Recording)`; it writes
    the workspace's `LiveState` (the source on connect and disconnect, new frames, the live recording
    every ~5 s, the host-clock check shown as a warning under the status); `connect_simulated()`,
    `connect_port(path)`, `start_recording()`, `stop_recording()`, `is_recording`, `export()`,
    `shutdown()`, `send_to_device(bytes)`. Parts:
    `source_panel` (format list: built-ins, shipped and loaded descriptions, "Load description…";
    `load_description(path) -> bool`, signal `error`; `SourceChoice.frame_spec`; "Options…" of a
    built-in format: `format_dialog.FormatOptionsDialog`, `format_options()`,
    `set_format_options(key, options)`), `channel_picker`
    (`widgets.channel_picker.ChannelPicker`: `set_names(names, selected, colours)`, `selected()`,
        `indices_of(names)`,
    `set_selected(indices)`, signal `selection_changed(list)`), `plots`
    (`live_plots.LivePlots.set_channels(names, selected)`, `set_selected`, `.columns`: one plot per
    gyro up to `STACK_MAX` = 4, beyond that the chosen gyros overlaid in 4 plots, `plot_groups`;
    the frames in view peak-decimated by `peak_decimate(t, rates, bin_s)` into bins of one pixel, two
    when overlaid, fixed in time (every bin the same whole number of pixels wide, the same frames
    from one redraw to the next; `peak_cache.PeakCache` keeps the complete bins from one redraw to
    the next and reduces only the newest, while the history, `LiveHistory.appended` numbering its
    frames, still holds all their frames); each plot's curves are one `curve_bundle.CurveBundle`
        (`set_data(x,
    ys)`: one path per gyro, one paint call, cosmetic 1-px pens, no antialiasing; painted on screen
    through `curve_image.CurveImage`, an image of the plot's pixels that a following redraw shifts by
    whole pixels (the view's right edge on the bins' grid; during the first window after the start
    or a clear, until the history is full, the axis stays on `window_s` from the first frame and the
    image is not shifted) and paints again only from the first changed segment on, pixel for pixel a full
        paint; `.image.full_paints` counts the full ones; an
    SVG or a printer gets the paths drawn directly; `set_x_grid`: the
    plots above the bottom one have no time axis, their time grid is the bottom axis's ticks, from
    `time_axis.TimeAxis.grid_levels`, rebuilt only when the ticks change), `.bundles`, `.curves` (a
    `BundledCurve` per gyro: legend entry and click-to-hide, `getOriginalDataset()`), `.legends` (an
    overlaid plot's `legend_strip.LegendStrip`: one item painted once, `entry_rect(i)`, a click hides
    or shows the gyro), `.draws` (redraws done). Budget: one paint per redraw (the
    view boxes' new ranges applied in `_draw`, not in the paint), legends, axis titles and left axes
    cached as pixmaps, no auto SI prefix on any axis (the hidden ones re-typeset their titles at every
    scroll otherwise); redraws only once a bin of new data came (`redraw`); benchmark
    `tests/benchmarks/bench_acquisition_gui.py --gyros 24`),
    `status_panel` (`set_channels(names)`, `set_diagnosis(LinkDiagnosis)`: badge state `no_frames`,
    amber), `raw_console` (`raw_console.RawConsole.show_bytes(tail, total)`, Pause, Send: signal
    `send_requested(bytes)`; `hex_dump`, `bytes_to_send(text, mode)`).
  - `AllanTab`: `set_recording(rec)` (puts it in the workspace), `follow_live(rec)` (the workspace's
    live recording, when "Follow live recording" is ticked), `analysis` (the one drawn: the workspace's,
    the gyros', or with the state's `kind` "accelerometer" the tab's own of the `acc*` axes,
    `gui.allan.channel_analysis.ChannelAnalysis`, `showing_accelerometers()`, `analysed_recording()`);
    it publishes the table's gyro terms (never an accelerometer's) to the workspace as a `TermSet` and
    as the signal `noise_terms_changed(tuple[(name, NoiseTerms), ...])`; `error(str)`, `export()`,
    `session_state()` / `restore_session(state)`, `shutdown()`. Its "File holds" selector (shown
    from `Recording.units`/`.data_type`, disabled without a path) emits
    `reinterpret_requested(units, data_type)`; the window re-reads the file with
    `open_file(path, units=, data_type=)` and calls `reset_file_format()` when that fails; so does
    `unit_offer.UnitOffer`'s "Read as rad/s" (the units `core.unit_sense.suggested_units` reads back from
    the recording's warnings). An edge of the analysed range dropped within `drift_marks.SNAP_PX` of a
    marker line snaps to it (`MarkerLines.snap`). A slope the points reject is a ⚠ unless the joint fit
    explains it (`fit_overlays.explained`). Reusable plot:
    `widgets.allan_plot.AllanPlot(legend_share=)` (the legend only while at most that share of the
    plot's height: the Allan tab's, 0.5) `.add_curve(name, AllanResult, color, band=True)`, `set_units(u)` for
    `UNIT_SCALE` = `core.display_units.RATE_SCALE` (deg/h, deg/s, rad/s; the crosshair read-out follows)
    and the accelerations' m/s^2, mg, ug of data in m/s^2 (`DISPLAY_SCALE`),
    no SI prefix on any axis; `widgets.allan_plot.export_ready(scene)` (context manager) hides the items
    marked `TRANSIENT` (the crosshair) while a file is rendered (Allan PNG/SVG export, the Fusion report's
    figures). `widgets.coefficient_table.CoefficientTable(units=)`: `set_cell(...)` takes customary
    units (`set_cells(cells)` many, with one fit of the height), `set_units(u)` shows SI
    with rad/s, IEEE Std 1293 names' units with an acceleration unit
    (`kind`; `coefficient()` stays customary); its height follows its
    rows on every change, show and width change (`fitting_height()`).
    `widgets.shown_refresh.ShownRefresh(widget, refresh)`, called: `refresh()` now if the widget shows
    (or its window does not), else on its next show (the Allan tab's comparison page and array
    summary, which a live analysis redrew while another tab showed). The Allan export dialog starts at
    `gui.allan.export.default_export_path(recording)` (QSettings `allan/export_folder`, else the
    recording's folder, else `last_folder`, else home; `remember_export_folder(path)` after a write).
  - Colours: `widgets.palette`: `gyro_colour(i)` / `gyro_colours(n)` (`GYRO_COLOURS`: Okabe-Ito, then
    Tol muted, 16, cycled), `OUTPUT_COLOURS` / `output_colour(key)` for vg1, vg2, mean, truth,
    `output_pen(key, width)` (VG2 2.5x wide, translucent; VG1 0.7x, opaque) and `output_z(key)` (VG1
    over VG2). The Allan, Fusion and Acquisition tabs all use it.
  - Fusion plots (`gui.fusion.plots`): `styled_plot`, `legend_above(layout, plot)` (time-domain pages:
    the legend in a row above the plot; `figures()` exports those pages' whole layout, legend included),
    `output_curve(plot, key, name, width)`, `robust_range(series, start)` (the VG1 vs VG2 page's y
    range from the samples after the warm-up; the warm-up shaded).
  - Allan tab's `FitPanel` (issue 12): `joint_controls` (`gui.allan.joint_controls.JointControls`:
    τ range edit, "Simulate from these terms", "Apply these ranges to all gyros", the poor-fit
    `warning` line), `set_joint_range((lo, hi) | None)`, `joint(gyro)` (the JointFit shown),
    `simulate_from_terms()`, `apply_range_to_all()`, `checker` (their TaskRunner). Ranges without a
    suggestion start at `core.noise.seeding.closest_window` (where the joint model says the term dominates,
        else the closest slopes; past the cut).
  - `FusionTab`: `set_recording(rec)` (puts it in the workspace; runs VG1 + VG2 on the gyros ticked
    in `channels` (`fusion.channels.FusionChannels`, "Fuse n/N", at least 2; `only_gyros(FusionInput,
    indices)`) once the workspace's terms for it arrive, with their source on the terms box; terms of
        another recording are said, not used),
    `feed_live(t, block, rate_hz)` (live fusion with `StreamingFilter`, when "Live fusion" is ticked;
    on the stream's gyros the run fused: `LiveFusion.set_models(vg1, vg2, rate_hz, columns, of)`),
    `export()` / `export_to(path)` (HTML report, JSON, CSV), `session_state()` /
    `restore_session(state)`, signal `fusion_finished(FusionResult)`, `shutdown()`; `last_run` is the
    workspace's `FusionResult` (the plots, results panel and report take it directly); read-only `running`,
    signal `partial_shown(PreviewFrame)` (`gui.fusion.run_drawing`: what the worker made of each partial).
    Its correlation table is computed in a worker. Display unit:
    the `units` combo / `set_units(u)` (`gui.fusion.units`: deg/s, deg/h, rad/s; QSettings
    `fusion/display_units`, default deg/s) rescales every plot (`FusionPlots.set_units`, via
    `ShownRates`, which keeps each curve's deg/s data), table (`FusionResults.set_units`,
    `ComparisonTable.set_units`: ARW/BI levels in SI with rad/s) and text, for the run shown and the
    next, without a new run (the result stays in deg/s); the terms table and the ω step keep theirs,
    the exports are in deg/s (`export_to` draws the report's figures in deg/s, then back).
  - `session_io.SessionController(window)`: `save(path)` (writes `workspace.session.session_document`),
    `open(path)` (puts the saved tab settings in the workspace, then opens the recording), signal
      `restored(str)`.
  - `open_file(path, ..., topic=None)` reads through `io.sources.open_recording`; for a bag with
    several Imu topics and no `topic`, `gui.topic_dialog.ask_topic` asks (all aligned, or one).
  - Allan tab extras: `gui.allan.deviation_panel.DeviationPanel(tab)` ("Compare with": MDEV, HDEV or
    TOTDEV of the same range drawn dashed beside ADEV, computed in its own TaskRunner after each
    `analysis_ready`; "Export curves..."); `gui.allan.export.export_file(path, tab)` by name:
    `.allan.csv` curves, `.csv`/`.json` coefficients, `.yaml` Kalibr (`gui.allan.kalibr_export`:
    accelerometer from the `acc*` channels, else `AccelerometerDialog`), `.png`/`.svg` the plot with
    its caption (`gui.allan.plot_caption.Caption`: title, record, coefficients with 1σ, bounds, flags
    and warnings; `export.tab_caption(tab)`).
    The curves and the Kalibr file read every sample: `export_file` returns them as a job
    (`kalibr_export.ExportJob`, prepared on the GUI thread) that `AllanTab.export_to` runs in its
    own TaskRunner; `AllanTab.exported(path)` says when any export is written; `.html` the
    characterisation report (`gui.allan.report_export.write_tab_report`: of the comparison when its
    page is in front, in the tab's fit mode through `io.report_html`'s `shown=`).
  - Allan tab comparison (issue 34): `AllanTab.pages` ("This recording", "Comparison"),
    `AllanTab.comparison` (`gui.allan.comparison.ComparisonPanel`: `add_files(paths)`, `remove(paths)`,
    `cancel()`, `write_report(path)`, `refresh()`, `running`, signals `error`, `refreshed`; its own
    TaskRunner reads and analyses each member in turn), `gui.allan.comparison_table.ComparisonTable`
    (rows = `io.report_html.coefficient_row`); the members are `Workspace.comparison`
    (`workspace.comparison`). `MainWindow.open_files(paths)`: the first opens, the rest are compared.
- Tests: `tests/gui/conftest.py` gives every test its own QSettings folder and a `main_window`
  fixture; all threads a test starts are stopped at its end.
"""
