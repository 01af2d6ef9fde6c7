"""A simulated array board for the Fusion tab's tests: four IMUs of the paper's gyros, the even ones
upside down ((x, y, z) -> (-y, -x, -z), as on the MIMU4444), at rest; its ``[[imus]]`` description;
and noise terms published as the Allan tab would (no estimation in the test)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vgyro_gui.core.noise.terms import Coefficient, NoiseTerms
from vgyro_gui.core.recording import Recording
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, simulate_array
from vgyro_gui.workspace.terms import RecordingRef, TermSet

RATE_HZ = 100.0
SAMPLES = 1_500
MAPS = ("x,y,z", "-y,-x,-z") * 2
NAMES = tuple(f"g{i}_{a}" for i in (1, 2, 3, 4) for a in "xyz")


def write_description(folder: Path, maps=MAPS) -> Path:
    """The board's ``[[imus]]`` as a TOML file in ``folder``."""
    blocks = [
        f'[[imus]]\nname = "{i}"\ngyros = {json.dumps([f"g{i}_{a}" for a in "xyz"])}\nmap = {json.dumps(m)}\n'
        for i, m in enumerate(maps, start=1)
    ]
    path = folder / "board.toml"
    path.write_text("\n".join(blocks))
    return path


def board_recording(seed: int = 29) -> Recording:
    """The board at rest: 12 gyro columns ``g1_x`` ... ``g4_z``, deg/s."""
    data = simulate_array(PAPER_PRESET * 4, SAMPLES, RATE_HZ, seed=seed)
    return Recording(None, np.arange(SAMPLES) / RATE_HZ, data, NAMES, RATE_HZ)


def published_terms(rec: Recording, k_bound: tuple[int, ...] = ()) -> TermSet:
    """The paper's levels for every channel as the Allan tab publishes them; the gyros ``k_bound``
    have K only as its 2-sigma upper bound (150 deg/h^1.5, not identified)."""

    def terms(i: int) -> NoiseTerms:
        bound = i in k_bound
        k = (
            Coefficient(None, None, 150.0, "deg/h^1.5")
            if bound
            else Coefficient(100.0, 0.0, None, "deg/h^1.5")
        )
        return NoiseTerms(
            quantization=Coefficient(0.001, 0.0, None, "deg"),
            angle_random_walk=Coefficient(0.315, 0.0, None, "deg/h^0.5"),
            bias_instability=Coefficient(7.8, 0.0, None, "deg/h"),
            rate_random_walk=k,
            rate_ramp=Coefficient(None, None, None, "deg/h^2"),
        )

    return TermSet(rec.names, tuple(terms(i) for i in range(rec.n_gyros)), "file", RecordingRef.of(rec))
