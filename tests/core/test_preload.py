"""core.preload: the heavy libraries imported ahead of need, in a thread of their own, once."""

from __future__ import annotations

import subprocess
import sys


def test_the_preload_thread_imports_every_heavy_module_and_loads_the_kernels_once_per_process():
    code = (
        "import sys\n"
        "from vgyro_gui.core.preload import HEAVY_MODULES, start_preloading\n"
        "assert not any(m in sys.modules for m in HEAVY_MODULES), 'imported before the preload'\n"
        "thread = start_preloading()\n"
        "assert start_preloading() is thread and thread.daemon and thread.name == 'preload'\n"
        "thread.join(120)\n"
        "missing = [m for m in HEAVY_MODULES if m not in sys.modules]\n"
        "assert not missing, missing\n"
        "from vgyro_gui.core.kalman import kernels\n"
        "assert set(kernels._COMPILED) == set(kernels._KERNELS), sorted(kernels._COMPILED)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr


def test_a_module_that_does_not_import_is_left_to_its_user():
    from vgyro_gui.core.preload import preload

    preload(("vgyro_gui.no_such_module", "json"))
    assert "json" in sys.modules
