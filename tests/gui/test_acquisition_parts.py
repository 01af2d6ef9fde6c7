"""The Acquisition tab's parts on their own: the GUI-side history, the source panel's settings, the
live statistics, the plots' freeze and markers."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.acquisition.live_session import LiveHistory, SourceChoice
from vgyro_gui.acquisition.ports import PortSettings
from vgyro_gui.acquisition.ring_buffer import RingBuffer


def write(ring: RingBuffer, start: int, count: int) -> None:
    index = np.arange(start, start + count)
    rates = np.column_stack([index, -index, 2 * index]).astype(float)
    ring.write(index / 100.0, index / 100.0 + 5.0, index, rates)


def test_history_keeps_the_newest_capacity_frames_contiguous():
    ring = RingBuffer(capacity=50, n_channels=3)
    history = LiveHistory(capacity=50, n_channels=3)
    seen = 0
    for block in (7, 30, 1, 45, 13, 50, 0, 22):
        write(ring, seen, block)
        t, rates = history.pull(ring)
        assert len(t) == block and rates.shape == (block, 3)
        seen += block
        held = min(seen, 50)
        assert len(history) == held
        expected = np.arange(seen - held, seen)
        np.testing.assert_array_equal(history.t, expected / 100.0)
        np.testing.assert_array_equal(history.rates[:, 2], 2.0 * expected)
        np.testing.assert_array_equal(history.host_t, expected / 100.0 + 5.0)
    window = history.window(history.t[10], history.t[19])
    assert window.stop - window.start == 10
    history.clear()
    assert len(history) == 0
    write(ring, seen, 3)
    history.pull(ring)
    np.testing.assert_array_equal(history.t, np.arange(seen, seen + 3) / 100.0)


def test_history_catches_up_after_falling_more_than_a_capacity_behind():
    ring = RingBuffer(capacity=20, n_channels=3)
    history = LiveHistory(capacity=20, n_channels=3)
    write(ring, 0, 15)
    history.pull(ring)
    write(ring, 15, 65)  # more than the ring holds since the last pull
    history.pull(ring)
    np.testing.assert_array_equal(history.t, np.arange(60, 80) / 100.0)


def test_visible_stats_are_those_of_the_frames_shown(qtbot):
    from vgyro_gui.gui.acquisition.live_plots import visible_stats

    ring = RingBuffer(capacity=1000, n_channels=3)
    history = LiveHistory(1000, 3)
    rng = np.random.default_rng(3)
    rates = rng.normal([1.0, -2.0, 0.0], [0.1, 0.2, 0.3], size=(1000, 3))
    t = np.arange(1000) / 100.0
    ring.write(t, t * 1.01, np.arange(1000), rates)
    history.pull(ring)
    stats = visible_stats(history, 2.0, 5.0)
    shown = rates[200:501]
    for i, (n, rate_hz, mean, sigma) in enumerate(stats):
        assert n == 301
        assert rate_hz == pytest.approx(100.0)  # by the time axis, whatever the host clock says
        assert mean == pytest.approx(shown[:, i].mean())
        assert sigma == pytest.approx(shown[:, i].std(ddof=1))
    assert all(np.isnan(s[2]) for s in visible_stats(history, 50.0, 60.0))
    burst = RingBuffer(capacity=1000, n_channels=3)  # 100 frames queued while the port opened
    host = np.where(np.arange(1000) < 100, 0.01, t)
    burst.write(t, host, np.arange(1000), rates)
    queued = LiveHistory(1000, 3)
    queued.pull(burst)
    assert visible_stats(queued, 0.0, 10.0)[0][1] == pytest.approx(100.0, rel=1e-9)  # no burst rate
    dropped = RingBuffer(capacity=1000, n_channels=3)  # every tenth frame lost: 90 frames a second
    kept = np.arange(1000) % 10 != 9
    dropped.write(t[kept], t[kept], np.arange(1000)[kept], rates[kept])
    lossy = LiveHistory(1000, 3)
    lossy.pull(dropped)
    assert visible_stats(lossy, 0.0, 10.0)[0][1] == pytest.approx(90.0, rel=0.01)


def test_source_panel_remembers_the_port_settings_and_format(qtbot):
    from vgyro_gui.gui.acquisition.source_panel import SourcePanel

    panel = SourcePanel()
    qtbot.addWidget(panel)
    assert panel.choice().port is None  # the simulated array by default
    assert not panel.baud_box.isEnabled()  # port settings do not apply to it
    choice = SourceChoice("/dev/ttyUSB7", PortSettings(57600, 7, "even", 2.0, rtscts=True), "binary", 200.0)
    panel.set_choice(choice)
    assert panel.choice() == choice and panel.baud_box.isEnabled()
    panel.save(choice)

    again = SourcePanel()
    qtbot.addWidget(again)
    assert again.choice() == choice
    again.baud_box.setEditText("fast")
    with pytest.raises(Exception, match="baud rate 'fast'"):
        again.choice()


def test_a_remembered_description_is_kept_by_its_full_path_and_dropped_once_gone(
    qtbot, tmp_path, monkeypatch
):
    import shutil

    from vgyro_gui import assets
    from vgyro_gui.gui.acquisition.source_panel import SourcePanel

    shutil.copy(assets.resource_path("frames/mimu4444.toml"), tmp_path / "board.toml")
    monkeypatch.chdir(tmp_path)
    panel = SourcePanel()
    qtbot.addWidget(panel)
    panel.save(SourceChoice(None, frame_spec="board.toml"))  # as `vgyro record --frame-spec board.toml`
    monkeypatch.chdir("/")  # the app started from another folder finds it all the same
    again = SourcePanel()
    qtbot.addWidget(again)
    assert again.choice().frame_spec == str(tmp_path / "board.toml")
    (tmp_path / "board.toml").unlink()  # moved away since: the built-in format, no "(unreadable)"
    gone = SourcePanel()
    qtbot.addWidget(gone)
    assert gone.choice().frame_spec is None and gone.choice().wire_format == "ascii"
    texts = [gone.format_box.itemText(i) for i in range(gone.format_box.count())]
    assert not any("unreadable" in text or "board.toml" in text for text in texts)


def test_plots_freeze_markers_and_clear(qtbot):
    from vgyro_gui.gui.acquisition.live_plots import LivePlots

    plots = LivePlots(window_s=1.0)
    qtbot.addWidget(plots)
    plots.resize(800, 500)
    plots.show()
    ring = RingBuffer(capacity=1000, n_channels=3)
    history = LiveHistory(1000, 3)
    plots.set_history(history)
    write(ring, 0, 300)
    history.pull(ring)
    plots.refresh()
    x0, x1 = plots.visible_range()
    pixel_s = 1.0 / plots.plots[0].getViewBox().width()
    assert x1 - x0 == pytest.approx(1.0)  # the last second, to just after the newest frame's bin
    assert 2.99 < x1 <= 2.99 + pixel_s + 1e-9
    assert min(plots.curve_lengths()) >= 100  # the view and a view width before it
    (y0, y1) = plots.plots[2].getViewBox().viewRange()[1]
    assert y0 <= 2 * 199 and y1 >= 2 * 299  # fitted to the data shown

    plots.set_frozen(True)
    write(ring, 300, 200)
    history.pull(ring)
    plots.redraw()
    assert plots.visible_range() == pytest.approx((x0, x1))
    plots.set_frozen(False)
    plots.redraw()
    assert 4.99 < plots.visible_range()[1] <= 4.99 + pixel_s + 1e-9

    plots.add_marker(4.5, "door")
    plots.add_marker(4.9, "M2")
    assert plots.markers == [(4.5, "door"), (4.9, "M2")]
    assert [line.value() for line in plots.marker_lines()] == [4.5, 4.9]
    assert sum(len(p.items) for p in plots.plots) >= 6
    plots.clear_markers()
    assert plots.markers == [] and plots.marker_lines() == []


def test_peak_decimation_keeps_every_bins_extremes_on_a_grid_fixed_in_time():
    from vgyro_gui.gui.acquisition.curve_bundle import peak_decimate

    rng = np.random.default_rng(3)
    t = np.arange(10_000) / 100.0
    rates = rng.normal(size=(10_000, 5))
    bin_s = 0.146  # 14.6 frames a bin: bins of 14 and of 15 frames
    x, y = peak_decimate(t[37:], rates[37:], bin_s)
    bin_of = np.floor(t / bin_s)
    starts = [37, *np.flatnonzero(np.diff(bin_of[37:])) + 38]
    assert set(np.diff(starts[1:])) == {14, 15}  # after a partial first bin
    for k, start in enumerate(starts):
        stop = starts[k + 1] if k + 1 < len(starts) else 10_000
        np.testing.assert_array_equal(y[2 * k], rates[start:stop].min(axis=0))
        np.testing.assert_array_equal(y[2 * k + 1], rates[start:stop].max(axis=0))
        assert x[2 * k] == x[2 * k + 1] == pytest.approx(bin_of[start] * bin_s)  # the bin's start
    # the strokes are evenly spaced (a whole number of pixels apart on screen), not frame-aligned
    np.testing.assert_allclose(np.diff(x[2::2]), bin_s)
    # one frame later, the same bins (no shimmer while scrolling)
    x2, y2 = peak_decimate(t[38:], rates[38:], bin_s)
    np.testing.assert_array_equal(y2[2:], y[2:])
    np.testing.assert_array_equal(x2, x)
    # fewer than two frames a bin: given as they are
    x3, y3 = peak_decimate(t[:900], rates[:900], bin_s=0.015)
    assert len(x3) == 900 and np.array_equal(y3, rates[:900])
