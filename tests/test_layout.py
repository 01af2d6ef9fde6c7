"""The layout rule: everything outside vgyro_gui/gui imports without Qt or pyqtgraph."""

import os
import pkgutil
import subprocess
import sys

import vgyro_gui

BLOCK_QT = """
import importlib, sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {'PySide6', 'PyQt5', 'PyQt6', 'shiboken6', 'pyqtgraph'}:
            raise ImportError('blocked: ' + name)
sys.meta_path.insert(0, Block())
for name in sys.argv[1:]:
    importlib.import_module(name)
"""


def non_gui_modules() -> list[str]:
    names = []
    for info in pkgutil.walk_packages(vgyro_gui.__path__, "vgyro_gui."):
        if info.name == "vgyro_gui.gui" or info.name.startswith("vgyro_gui.gui."):
            continue
        if info.name == "vgyro_gui.__main__":
            continue
        names.append(info.name)
    return names


def test_every_non_gui_module_imports_without_qt():
    modules = non_gui_modules()
    assert "vgyro_gui.cli" in modules and "vgyro_gui.core.progress" in modules
    proc = subprocess.run(
        [sys.executable, "-c", BLOCK_QT, *modules], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr


def test_cli_help_lists_every_command():
    proc = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "--help"], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0
    for command in ("gui", "simulate", "analyze", "fuse", "record", "serve-sim"):
        assert command in proc.stdout


def test_gui_without_a_display_is_a_one_line_error():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
    proc = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "gui", "--quit-after", "1"],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: no display") and proc.stderr.count("\n") == 1


def test_layers_hold():
    """import-linter's contracts in pyproject.toml: core < io < acquisition < workspace < gui <
    commands (a lower layer never imports a higher one, even inside a function)."""
    lint = os.path.join(os.path.dirname(sys.executable), "lint-imports")
    proc = subprocess.run(
        [lint, "--no-cache"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=os.path.dirname(vgyro_gui.__path__[0]),
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
