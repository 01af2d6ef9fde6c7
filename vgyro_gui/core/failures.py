"""Failures of the numerical code in the user's terms: one :class:`~vgyro_gui.errors.DataError` line.

The Kalman filter, the ARMA fit and the noise fits raise ``ValueError`` (a gain that does not
converge, a covariance that is not positive definite), NumPy's ``LinAlgError`` (a singular matrix)
or an ``ArithmeticError`` when the numbers they are given cannot be used. At the boundary of an
analysis or a fusion (:func:`computing`) these become one line naming what could not be computed,
the file, the reason as the numerical code gave it and what it usually means, so that neither the
CLI nor the GUI shows a traceback or an "internal error" for them. Running out of memory is said
the same way.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from vgyro_gui.errors import DataError

#: (words of the numerical code's message, what they usually mean for the user's data)
MEANINGS = (
    (
        "gain does not converge",
        "the noise terms give the filter no steady state: two gyros with the same or perfectly "
        "correlated noise (one sensor recorded twice?) or a term far outside the others",
    ),
    (
        "R must be positive definite",
        "the gyros' white-noise covariance is singular: two gyros with the same noise (a column "
        "repeated?) or a gyro without angle random walk",
    ),
    ("positive definite", "a covariance of the gyros is singular: two gyros with the same noise?"),
    ("singular matrix", "the gyros' noise cannot be told apart: a column repeated, or constant data?"),
    ("non-stationary", "the ARMA model found is not stationary on this data"),
)


def numerical_failure(what: str, exc: BaseException, source: object = None) -> DataError:
    """The one-line DataError for ``exc``, raised while computing ``what`` (e.g. "the fusion")."""
    where = f"{source}: " if source is not None else ""
    if isinstance(exc, MemoryError):
        return DataError(f"{where}{what} could not be computed: not enough memory for this recording")
    reason = " ".join(str(exc).split()) or type(exc).__name__
    meaning = next((text for words, text in MEANINGS if words in reason), None)
    tail = f"; {meaning}" if meaning else ""
    return DataError(f"{where}{what} could not be computed: {reason}{tail}")


@contextmanager
def computing(what: str, source: object = None) -> Iterator[None]:
    """Turn a numerical failure inside the block into :func:`numerical_failure`'s DataError.

    A :class:`~vgyro_gui.errors.VgyroError` (already meant for the user) and everything else pass
    through unchanged.
    """
    try:
        yield
    except (ValueError, ArithmeticError, MemoryError) as exc:  # LinAlgError is a ValueError
        raise numerical_failure(what, exc, source) from None
