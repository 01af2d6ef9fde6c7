"""core.preload: the heavy libraries imported ahead of need, in a thread of their own, once."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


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


def test_the_preload_is_what_a_file_s_way_to_its_results_imports():
    """After the preload, reading, analysing and fusing a recording imports no heavy module it left out;
    and without it, that way imports every module the preload does (pandas only for a CSV of 32 MB or
    more: the shipped sample is read by the precise parser), so the preload spends no CPU on a module
    nobody asks for (statsmodels' ARIMA model, 0.1 s, once)."""
    code = (
        "import sys\n"
        "from pathlib import Path\n"
        "from vgyro_gui.core.preload import HEAVY_MODULES, start_preloading\n"
        "preloaded = sys.argv[1] == 'preload'\n"
        "if preloaded:\n"
        "    start_preloading().join(120)\n"
        "before = set(sys.modules)\n"
        "from vgyro_gui.core.analysis import analyze_recording\n"
        "from vgyro_gui.core.fusion.recording_input import fuse_input, fusion_input\n"
        "from vgyro_gui.io.loader import load_recording\n"
        "from vgyro_gui.workspace.terms import term_set_from\n"
        "rec = load_recording(Path(sys.argv[2]))\n"
        "terms = term_set_from(analyze_recording(rec), 'range', recording=rec).terms\n"
        "fuse_input(fusion_input(rec), terms=terms)\n"
        "heavy = ('scipy', 'pandas', 'statsmodels', 'numba')\n"
        "if preloaded:\n"
        "    late = sorted(m for m in set(sys.modules) - before if m.split('.')[0] in heavy)\n"
        "    assert not late, late\n"
        "else:\n"
        "    unused = [m for m in HEAVY_MODULES if m not in sys.modules and m != 'pandas']\n"
        "    assert not unused, unused\n"
        "    assert 'statsmodels' not in sys.modules\n"
    )
    sample = Path(__file__).parents[2] / "resources" / "sample_recording.csv"
    for mode in ("preload", "none"):
        done = subprocess.run(
            [sys.executable, "-c", code, mode, str(sample)], capture_output=True, text=True, timeout=300
        )
        assert done.returncode == 0, (mode, done.stderr[-2000:])
