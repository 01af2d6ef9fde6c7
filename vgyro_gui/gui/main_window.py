"""The main window: the Acquisition, Allan and Fusion tabs, menus and status bar."""

from __future__ import annotations

from PySide6.QtWidgets import QLabel, QMainWindow, QTabWidget

TAB_TITLES = {"acquisition": "Acquisition", "allan": "Allan", "fusion": "Fusion"}


class MainWindow(QMainWindow):
    """The application window. Tabs hold no analysis state of their own beyond what they draw."""

    def __init__(self) -> None:
        super().__init__()
        self.setWindowTitle("vgyro")
        self.tabs = QTabWidget()
        self._tab_index: dict[str, int] = {}
        for key, title in TAB_TITLES.items():
            self._tab_index[key] = self.tabs.addTab(QLabel(title), title)
        self.setCentralWidget(self.tabs)
        self.statusBar().showMessage("Ready")

    def show_tab(self, key: str) -> None:
        """Bring the tab named ``key`` (acquisition, allan, fusion) to the front."""
        self.tabs.setCurrentIndex(self._tab_index[key])

    def apply_startup(
        self, file: str | None, port: str | None, demo: bool, tab: str | None
    ) -> None:
        """Apply the ``vgyro gui`` options once the window is shown."""
        if tab:
            self.show_tab(tab)
