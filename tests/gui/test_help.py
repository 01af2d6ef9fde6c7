"""The Help menu: the bundled user guide opens offline, the shortcuts list, and Ctrl+R in a menu."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from vgyro_gui import assets
from vgyro_gui.gui.help import USER_GUIDE

ROOT = Path(__file__).resolve().parents[2]


def _menu_texts(window, title: str) -> list[str]:
    menu = next(a.menu() for a in window.menuBar().actions() if a.text().replace("&", "") == title)
    return [a.text().replace("&", "") for a in menu.actions() if not a.isSeparator()]


def test_help_menu_opens_the_user_guide(qtbot, main_window):
    assert _menu_texts(main_window, "Help") == ["User guide", "Keyboard shortcuts", "About vgyro"]
    main_window.show_user_guide()
    dialog = main_window.guide_window
    qtbot.waitExposed(dialog)
    text = dialog.browser.toPlainText()
    assert "Allan tab: the noise coefficients" in text  # a heading of the app's part
    assert "Connecting real hardware" in text  # one of the README's
    assert "##" not in text  # rendered, not shown as source
    dialog.close()


def test_the_bundled_guide_is_built_from_the_docs_and_readme():
    spec = importlib.util.spec_from_file_location("make_user_guide", ROOT / "scripts" / "make_user_guide.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    bundled = assets.resource_path(USER_GUIDE).read_text(encoding="utf-8")
    assert bundled == module.build_guide(), "run scripts/make_user_guide.py"
    assert "](docs/screenshots" not in bundled  # no image the bundle does not carry


def test_shortcuts_are_listed_and_ctrl_r_is_in_a_menu(qtbot, main_window):
    main_window.show_shortcuts()
    text = main_window.shortcuts_window.browser.toPlainText()
    for keys in ("Ctrl+O", "Ctrl+R", "Ctrl+E", "Ctrl+1", "F1", "Ctrl+C", "Ctrl+M"):
        assert keys in text, keys
    assert main_window.run_fusion_action.shortcut().toString() == "Ctrl+R"
    main_window.shortcuts_window.close()
    main_window.open_sample()
    qtbot.waitUntil(lambda: main_window.recording is not None, timeout=20000)
    with qtbot.waitSignal(main_window.fusion_tab.fusion_finished, timeout=60000):
        main_window.run_fusion_action.trigger()
    assert main_window.current_tab() is main_window.fusion_tab
