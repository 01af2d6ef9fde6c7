"""Start the Qt application for ``vgyro gui``: window, command-line hooks, screenshot and timed quit."""

from __future__ import annotations

import argparse
import sys

from PySide6.QtCore import QThreadPool, QTimer
from PySide6.QtWidgets import QApplication

from vgyro_gui import __version__
from vgyro_gui.core.preload import start_preloading
from vgyro_gui.gui import gc_guard

#: the window size used for ``--screenshot`` without ``--geometry``, whatever geometry QSettings
#: remembers (pixels); a smaller screen gets a window as large as it
SCREENSHOT_SIZE = (1280, 800)
#: how long after the application starts the heavy libraries start loading [ms]
PRELOAD_DELAY_MS = 300


def screenshot_size(window, size: tuple[int, int] | None = None) -> tuple[int, int]:
    """``size`` (``--geometry``; else :data:`SCREENSHOT_SIZE`), or the screen's available size where
    that is smaller (pixels)."""
    width, height = size or SCREENSHOT_SIZE
    screen = window.screen().availableGeometry()
    return min(width, screen.width()), min(height, screen.height())


def make_application(argv: list[str] | None = None) -> QApplication:
    """The QApplication (created once), with the names QSettings uses; the heavy libraries the analyses
    need start loading in the background (:mod:`vgyro_gui.core.preload`)."""
    existing = QApplication.instance()
    app = existing or QApplication(argv if argv is not None else sys.argv[:1])
    app.setOrganizationName("vgyro")
    app.setApplicationName("vgyro")
    app.setApplicationVersion(__version__)
    gc_guard.install(app)
    if existing is None:  # once the window is up: beside its construction they would slow its first paint
        QTimer.singleShot(PRELOAD_DELAY_MS, start_preloading)
    return app


def run_app(args: argparse.Namespace) -> int:
    """Show the main window configured from the ``vgyro gui`` arguments and run the event loop."""
    from vgyro_gui.gui.main_window import MainWindow

    app = make_application()
    window = MainWindow()
    geometry = getattr(args, "geometry", None)
    if args.screenshot or geometry:  # the size asked for, not the one remembered
        window.resize(*screenshot_size(window, geometry))
    window.show()
    if getattr(args, "board", None) is not None:  # vgyro gui --array: read and checked already
        window.workspace.fusion.set_board(args.board)
    window.apply_startup(file=args.file, port=args.port, demo=args.demo, tab=args.tab, topic=args.topic)
    if args.quit_after is not None:

        def finish() -> None:
            window.acquisition_tab.stop_recording()  # quitting on a timer never waits for a question
            if args.screenshot:
                window.resize(*screenshot_size(window, geometry))
                window.grab().save(args.screenshot)
            window.close()
            app.quit()

        QTimer.singleShot(int(args.quit_after * 1000), finish)
    elif args.screenshot:
        QTimer.singleShot(0, lambda: window.grab().save(args.screenshot))
    status = app.exec()
    # the jobs cancelled when the window closed (it did not wait: workers.close_all) end here
    QThreadPool.globalInstance().waitForDone()
    return status
