"""GUI fixtures: a main window with its own settings file, closed (threads stopped) after each test."""

from __future__ import annotations

import gc

import pytest
from PySide6.QtCore import QSettings

from vgyro_gui.gui import gc_guard


@pytest.fixture(autouse=True)
def _gc_on_the_gui_thread(qapp):
    """As in the app: no garbage collection in worker threads (it could destroy widgets there).

    Each test ends with a full collection on the GUI thread, so one test's windows are gone before
    the next one starts its workers; the non-GUI tests after it run with automatic collection again.
    """
    gc_guard.install(qapp)
    yield
    gc.collect()
    gc.enable()


@pytest.fixture(autouse=True)
def _private_settings(tmp_path):
    """Every GUI test reads and writes QSettings in its own folder, starting empty."""
    QSettings.setDefaultFormat(QSettings.IniFormat)
    QSettings.setPath(QSettings.IniFormat, QSettings.UserScope, str(tmp_path / "settings"))
    yield


def _shown_window(qtbot):
    from vgyro_gui.gui.app import make_application
    from vgyro_gui.gui.main_window import MainWindow

    make_application()
    window = MainWindow()
    qtbot.addWidget(window)
    window.show()
    qtbot.waitExposed(window)
    return window


@pytest.fixture
def main_window(qtbot):
    """A shown MainWindow; closed at the end so every thread it started is stopped."""
    window = _shown_window(qtbot)
    yield window
    window.close()


@pytest.fixture
def new_window(qtbot):
    """A second shown MainWindow (as a second start of the program would make), closed at the end."""
    window = _shown_window(qtbot)
    yield window
    window.close()
