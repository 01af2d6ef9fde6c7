"""The Help menu's windows: the user guide (bundled Markdown, works offline) and the keyboard shortcuts.

The guide is ``resources/guide/user_guide.md`` (built by ``scripts/make_user_guide.py`` from
``docs/user_guide.md`` and the README), rendered by a QTextBrowser. The shortcuts are read off the
window's menus, so the list cannot drift from what the keys do, plus the few keys that live in a tab.
"""

from __future__ import annotations

from html import escape

from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import QDialog, QDialogButtonBox, QMainWindow, QTextBrowser, QVBoxLayout, QWidget

from vgyro_gui import assets

USER_GUIDE = "guide/user_guide.md"
#: keys handled inside a tab or a table, not by a menu: (keys, what they do)
TAB_SHORTCUTS = (
    ("M", "Acquisition: add an event marker (Ctrl+M from anywhere in the window)"),
    ("Ctrl+C", "in a results or coefficient table: copy it (the selection, else all), tab-separated"),
)


def guide_markdown() -> str:
    """The bundled user guide (Markdown)."""
    return assets.resource_path(USER_GUIDE).read_text(encoding="utf-8")


def _text_window(parent: QWidget, title: str, browser: QTextBrowser, size: tuple[int, int]) -> QDialog:
    dialog = QDialog(parent)
    dialog.setWindowTitle(title)
    layout = QVBoxLayout(dialog)
    layout.addWidget(browser)
    buttons = QDialogButtonBox(QDialogButtonBox.Close)
    buttons.rejected.connect(dialog.close)
    layout.addWidget(buttons)
    # at most the screen's size less a margin, so the Close button stays reachable on a small screen
    screen = parent.screen().availableGeometry() if parent.screen() else None
    width, height = size
    if screen is not None:
        width, height = min(width, screen.width() - 40), min(height, screen.height() - 60)
    dialog.resize(width, height)
    return dialog


def user_guide_dialog(parent: QWidget) -> QDialog:
    """A non-modal window showing the user guide; ``dialog.browser`` is its QTextBrowser."""
    browser = QTextBrowser()
    browser.setOpenExternalLinks(True)
    browser.setMarkdown(guide_markdown())
    dialog = _text_window(parent, "vgyro user guide", browser, (820, 900))
    dialog.browser = browser
    return dialog


def menu_shortcuts(window: QMainWindow) -> list[tuple[str, str, str]]:
    """(menu, action, keys) of every menu action that has a shortcut, in menu order."""
    rows = []
    for top in window.menuBar().actions():
        menu = top.menu()
        if menu is None:
            continue
        for action in menu.actions():
            if not action.shortcut().isEmpty():
                keys = action.shortcut().toString(QKeySequence.NativeText)
                rows.append((top.text().replace("&", ""), action.text().replace("&", ""), keys))
    return rows


def shortcuts_html(window: QMainWindow) -> str:
    """The keyboard shortcuts as an HTML table."""
    rows = [(keys, f"{menu} > {action}") for menu, action, keys in menu_shortcuts(window)]
    rows += list(TAB_SHORTCUTS)
    body = "".join(f"<tr><td><b>{escape(k)}</b></td><td>{escape(what)}</td></tr>" for k, what in rows)
    return f"<h3>Keyboard shortcuts</h3><table cellpadding='4'>{body}</table>"


def shortcuts_dialog(window: QMainWindow) -> QDialog:
    """A window listing the keyboard shortcuts; ``dialog.browser`` is its QTextBrowser."""
    browser = QTextBrowser()
    browser.setHtml(shortcuts_html(window))
    dialog = _text_window(window, "Keyboard shortcuts", browser, (560, 480))
    dialog.browser = browser
    return dialog
