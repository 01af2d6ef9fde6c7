"""The window starts the heavy libraries loading in the background once it is up (core.preload), and
quits cleanly while they load."""

from __future__ import annotations

import os
import subprocess
import sys

PROBE = (
    "import sys, threading\n"
    "from vgyro_gui.cli import main\n"
    "from vgyro_gui.core.preload import HEAVY_MODULES\n"
    "status = main(['gui', '--quit-after', '{quit}'])\n"
    "loading = [t for t in threading.enumerate() if t.name == 'preload']\n"
    "for t in loading: t.join(120)\n"
    "print('started:', bool(loading) or all(m in sys.modules for m in HEAVY_MODULES))\n"
    "print('missing:', [m for m in HEAVY_MODULES if m not in sys.modules])\n"
    "sys.exit(status)\n"
)


def _run(quit_after: str, tmp_path) -> subprocess.CompletedProcess:
    env = {**os.environ, "QT_QPA_PLATFORM": "offscreen", "XDG_CONFIG_HOME": str(tmp_path)}
    code = PROBE.format(quit=quit_after)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=240, env=env)


def test_the_window_loads_the_heavy_libraries_once_it_is_up(tmp_path):
    done = _run("1.5", tmp_path)
    assert done.returncode == 0, done.stderr
    assert "started: True" in done.stdout and "missing: []" in done.stdout, done.stdout


def test_a_window_quit_at_once_quits_cleanly_whatever_is_loading(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "vgyro_gui", "gui", "--quit-after", "0.4"],
        capture_output=True,
        text=True,
        timeout=240,
        env={**os.environ, "QT_QPA_PLATFORM": "offscreen", "XDG_CONFIG_HOME": str(tmp_path)},
    )
    assert done.returncode == 0 and "Traceback" not in done.stderr and "Fatal" not in done.stderr, done.stderr
