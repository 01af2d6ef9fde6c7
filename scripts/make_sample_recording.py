"""Write the bundled sample recording, ``resources/sample_recording.csv``.

Three minutes at 100 Hz of the paper preset (three gyros at the levels of the paper's Table 1,
Q = 0.001 deg, R = 0), a fixed seed, rates in deg/s rounded to 6 significant digits. The file is
committed; rerun this script after changing the simulator, or give another output path:

    .venv/bin/python scripts/make_sample_recording.py [OUTPUT]
"""

from __future__ import annotations

import sys
from pathlib import Path

from vgyro_gui.commands.simulate import write_simulation

OUTPUT = Path(__file__).resolve().parent.parent / "resources" / "sample_recording.csv"
SEED = 952
SECONDS = 180
RATE_HZ = 100.0
DIGITS = 6


def make(output: Path = OUTPUT) -> None:
    """Write the sample to ``output``, replacing it."""
    write_simulation(output, "paper", round(SECONDS * RATE_HZ), RATE_HZ, SEED, digits=DIGITS)
    print(f"wrote {output}")


if __name__ == "__main__":
    make(Path(sys.argv[1]) if len(sys.argv) > 1 else OUTPUT)
