"""A saved ``vgyro analyze --json`` as a noise model per channel: the terms and the correlation
(``vgyro fuse --array --params``: the model of the channels at rest, for a record with turns)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vgyro_gui.core.array.fusion import ChannelNoise
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import read_json
from vgyro_gui.io.results import read_analysis, read_analysis_terms

#: how far from symmetric a saved correlation may be (it is written to 17 significant digits)
SYMMETRY_TOLERANCE = 1e-9


def read_channel_noise(path: Path, names: tuple[str, ...], by_order: bool = False) -> ChannelNoise:
    """The terms (:func:`~vgyro_gui.io.results.read_analysis_terms`) and the ``correlation`` of the
    analysis in ``path``, in the order of the recording's gyro ``names``.

    Raises
    ------
    DataError
        Naming the file and key: the terms' own errors, or a ``correlation`` that is not a square
        table of numbers from -1 to 1 over the analysis's gyros, symmetric, with a unit diagonal.
    """
    terms = read_analysis_terms(path, names, by_order)
    saved = [name for name, _ in read_analysis(path).gyros]
    order = list(range(len(names))) if by_order else [saved.index(name) for name in names]
    doc = read_json(path, "--params (vgyro analyze --json)")
    rows = doc.get("correlation") if isinstance(doc, dict) else None
    if rows is None:
        return ChannelNoise(tuple(names), terms, None)
    n = len(saved)
    if (
        not isinstance(rows, list)
        or len(rows) != n
        or not all(isinstance(r, list) and len(r) == n for r in rows)
    ):
        raise DataError(f"{path}: 'correlation' must be a {n} x {n} table (one row per gyro)")
    for i, row in enumerate(rows):
        for j, v in enumerate(row):
            number = isinstance(v, int | float) and not isinstance(v, bool)
            if not (number and math.isfinite(v) and -1.0 <= v <= 1.0):
                raise DataError(f"{path}: 'correlation[{i}][{j}]' must be a number from -1 to 1, got {v!r}")
    rho = np.array(rows, dtype=float)
    if (
        np.max(np.abs(rho - rho.T)) > SYMMETRY_TOLERANCE
        or np.max(np.abs(np.diag(rho) - 1.0)) > SYMMETRY_TOLERANCE
    ):
        raise DataError(f"{path}: 'correlation' must be symmetric with 1 on its diagonal")
    return ChannelNoise(tuple(names), terms, rho[np.ix_(order, order)])
