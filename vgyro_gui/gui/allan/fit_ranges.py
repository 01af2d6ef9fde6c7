"""The worker job fitting the slope-fit ranges (where ranges start: :mod:`vgyro_gui.core.noise.seeding`)."""

from __future__ import annotations

from vgyro_gui.core.noise.fit import RangeFit, fit_range
from vgyro_gui.errors import DataError


def fit_jobs(jobs: list[tuple[str, str, float, float, object]]):
    """A worker job: ``fit_range`` over each ``(gyro, term, tau_min, tau_max, allan)``."""

    def run(progress) -> list[tuple[str, str, RangeFit | str]]:
        results = []
        for k, (gyro, term, lo, hi, allan) in enumerate(jobs):
            try:
                results.append((gyro, term, fit_range(allan, term, lo, hi)))
            except DataError as exc:
                results.append((gyro, term, str(exc)))
            progress((k + 1) / len(jobs))
        return results

    return run
