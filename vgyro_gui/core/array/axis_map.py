"""An IMU's axis map to the board frame, and the check that it is a rotation.

A map is written either as a string of three signed axis letters, ``"-y,-x,-z"``, read "the board's
x, y and z axes are the IMU's -y, -x and -z", or as a 3 x 3 matrix ``M`` (rows: board axes; columns:
IMU axes) with ``board_rate = M @ imu_rate``. The string ``"-y,-x,-z"`` is the matrix
``[[0, -1, 0], [-1, 0, 0], [0, 0, -1]]``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from vgyro_gui.errors import DataError

AXES = ("x", "y", "z")
#: largest |M M^T - I| entry accepted. A rotation typed to 4 decimals (0.7071 for 1/sqrt 2) is off by
#: about 1e-4; a wrong one (a sign, a swapped row, a scale) by 0.1 or more. The accepted matrix is
#: then replaced by the nearest exact rotation (its polar factor).
ROTATION_TOLERANCE = 1e-3
_LETTER = re.compile(r"^([+-]?)([xyz])$")


def parse_axis_map(value: object) -> np.ndarray:
    """The rotation (3, 3) of a map string or matrix (see the module docstring).

    Raises
    ------
    DataError
        Without the key (the caller names it): a string that is not three signed axis letters each
        used once, a matrix that is not 3 x 3 numbers, or not a rotation (:func:`checked_rotation`).
    """
    if isinstance(value, str):
        return _from_letters(value)
    if isinstance(value, Sequence) and len(value) == 3:
        rows = [
            row for row in value if isinstance(row, Sequence) and not isinstance(row, str) and len(row) == 3
        ]
        cells = [cell for row in rows for cell in row]
        if len(rows) == 3 and all(isinstance(c, int | float) and not isinstance(c, bool) for c in cells):
            return checked_rotation(np.array(cells, dtype=float).reshape(3, 3))
    raise DataError(f'{value!r} is not an axis map: expected a string such as "-y,-x,-z" or a 3 x 3 matrix')


def _from_letters(text: str) -> np.ndarray:
    parts = [part.strip() for part in text.split(",")]
    found = [_LETTER.match(part) for part in parts]
    if len(parts) != 3 or not all(found):
        raise DataError(f'{text!r} is not an axis map: expected three signed axes such as "-y,-x,-z"')
    letters = [m.group(2) for m in found if m]
    if sorted(letters) != list(AXES):
        raise DataError(f"{text!r} is not an axis map: each of x, y and z must appear once")
    matrix = np.zeros((3, 3))
    for row, m in enumerate(found):
        if m:
            matrix[row, AXES.index(m.group(2))] = -1.0 if m.group(1) == "-" else 1.0
    return checked_rotation(matrix)


def checked_rotation(matrix: np.ndarray) -> np.ndarray:
    """``matrix`` as an exact rotation (its polar factor), after checking it is one within
    :data:`ROTATION_TOLERANCE` with determinant +1.

    Raises
    ------
    DataError
        Not finite, not orthonormal, or a mirror (determinant -1: one axis's sign is wrong).
    """
    m = np.asarray(matrix, dtype=float)
    if m.shape != (3, 3) or not np.isfinite(m).all():
        raise DataError("an axis map must be a 3 x 3 matrix of finite numbers")
    off = float(np.max(np.abs(m @ m.T - np.eye(3))))
    if off > ROTATION_TOLERANCE:
        raise DataError(f"not a rotation: its rows are not orthonormal (M M^T differs from I by {off:.3g})")
    if np.linalg.det(m) < 0:
        raise DataError("not a rotation but a mirror (determinant -1): one axis's sign is wrong")
    u, _, vt = np.linalg.svd(m)
    return u @ vt


def signed_axis(row: np.ndarray) -> tuple[int, float] | None:
    """``(IMU axis index, sign)`` when the map row ``row`` picks one IMU axis (a signed permutation),
    else None (the board axis mixes IMU axes)."""
    big = np.flatnonzero(np.abs(row) > 0.5)
    if big.size == 1 and abs(abs(row[big[0]]) - 1.0) < 1e-9:
        return int(big[0]), float(np.sign(row[big[0]]))
    return None


def map_text(matrix: np.ndarray) -> str:
    """The map as its string (``"-y,-x,-z"``) when it is a signed permutation, else its rows."""
    parts = []
    for row in matrix:
        picked = signed_axis(row)
        if picked is None:
            return "[" + ", ".join("[" + ", ".join(f"{v:.6g}" for v in r) + "]" for r in matrix) + "]"
        parts.append(("-" if picked[1] < 0 else "") + AXES[picked[0]])
    return ",".join(parts)
