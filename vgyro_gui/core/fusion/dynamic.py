"""The dynamic check (beyond the paper): a turntable profile through the virtual gyroscopes.

The static 1-sigma alone rewards lag: a filter that barely lets omega move has a tiny static 1-sigma
and follows no real motion. Here the true rate of
:func:`~vgyro_gui.core.simulation.paper_array.turntable_profile`
is added to the very static noise that was fused (so the noise is real, not a model of it), the same
two filters run over it, and each output's RMS error against the true rate is reported, with the
first turntable cycle after the warm-up kept for plotting (:class:`DynamicTrace`).

Further outputs (the comparison at equal bandwidth) run through the same profile as channels
(:mod:`~vgyro_gui.core.fusion.channels`). A record longer than :data:`DYNAMIC_MAX_SAMPLES` is checked on
its first :data:`DYNAMIC_MAX_SAMPLES` samples (175 turntable cycles at 100 Hz): the RMS is a statistic
over cycles, and the check's cost stays bounded. Gaps (NaN) are left out of the RMS.

:func:`dynamic_check` runs the two filters over the turntable run itself; :func:`~.pipeline.fuse` instead
runs the run (:func:`turntable_run`) as a twin beside each filter's own pass
(:class:`~vgyro_gui.core.fusion.channels.Twin`: the gains depend on the model and the missing cells, not
on the data, so the twin costs the state recursion only) and builds the check from the twins' outputs
(:func:`dynamic_result`): the same numbers to the engine's rounding (tests/core/test_dynamic_twin.py).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from vgyro_gui.core.kalman.filter import LinearGaussianModel, run_filter
from vgyro_gui.core.progress import ProgressCallback, scaled
from vgyro_gui.core.simulation.paper_array import TURNTABLE_SEGMENT_S, TURNTABLE_SEGMENTS, turntable_profile

#: the dynamic check runs over at most this many samples from the start of a record
DYNAMIC_MAX_SAMPLES = 1 << 20


@dataclass(frozen=True, eq=False)
class DynamicTrace:
    """The first turntable cycle after the warm-up, for a plot. Rates in deg/s, t in s from the start.

    ``truth`` is the turntable's rate, ``mean`` the plain mean of the gyros, ``vg1`` and ``vg2`` the
    omega states, all from the run that :class:`DynamicCheck`'s RMS values come from.
    """

    t: np.ndarray
    truth: np.ndarray
    mean: np.ndarray
    vg1: np.ndarray
    vg2: np.ndarray


@dataclass(frozen=True)
class DynamicCheck:
    """RMS error against the true turntable rate, deg/s, after the warm-up.

    Attributes
    ----------
    names : gyro names, in the order of ``single_rms``.
    single_rms, mean_rms, vg1_rms, vg2_rms : RMS of (output - true rate) of each gyro, the plain
        mean, VG1's and VG2's omega state.
    profile : a one-line description of the turntable profile.
    samples, warmup_samples : length of the run and of the warm-up left out.
    trace : the first turntable cycle after the warm-up (not in :meth:`to_dict`).
    extra_rms : RMS error of further outputs (the comparison methods), by key.
    """

    names: tuple[str, ...]
    single_rms: tuple[float, ...]
    mean_rms: float
    vg1_rms: float
    vg2_rms: float
    profile: str
    samples: int
    warmup_samples: int
    trace: DynamicTrace
    extra_rms: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {
            "profile": self.profile,
            "samples": self.samples,
            "warmup_samples": self.warmup_samples,
            "single": [{"name": n, "rms": r} for n, r in zip(self.names, self.single_rms)],
            "mean": {"rms": self.mean_rms},
            "vg1": {"rms": self.vg1_rms},
            "vg2": {"rms": self.vg2_rms},
            **{key: {"rms": rms} for key, rms in self.extra_rms.items()},
        }


def profile_description() -> str:
    """The turntable profile in words."""
    parts = []
    for kind, amplitude, freq in TURNTABLE_SEGMENTS:
        if kind == "sine":
            parts.append(f"sine {amplitude:g} deg/s at {freq:g} Hz")
        elif kind == "step":
            parts.append(f"step to {amplitude:+g} deg/s")
        else:
            parts.append("rest")
    return f"{TURNTABLE_SEGMENT_S:g} s each, repeated: " + ", ".join(parts)


@dataclass(frozen=True, eq=False)
class TurntableRun:
    """The dynamic check's run: the true rate ``truth`` (T,) and what the gyros read ``z`` (T, n), the
    first :data:`DYNAMIC_MAX_SAMPLES` of the static data plus the turntable profile, deg/s."""

    truth: np.ndarray
    z: np.ndarray


def turntable_run(static: np.ndarray, rate_hz: float) -> TurntableRun:
    """The run of the dynamic check over the static data ``static`` (N, n) fused, deg/s."""
    static = static[:DYNAMIC_MAX_SAMPLES]
    truth = turntable_profile(static.shape[0], rate_hz)
    return TurntableRun(truth, static + truth[:, None])


def dynamic_check(
    static: np.ndarray,
    rate_hz: float,
    names: Sequence[str],
    vg1_model: LinearGaussianModel,
    vg2_model: LinearGaussianModel,
    warmup: int,
    progress: ProgressCallback | None = None,
    extra_rms: Mapping[str, float] | None = None,
) -> DynamicCheck:
    """Run both virtual gyroscopes over static noise plus the turntable profile.

    Parameters
    ----------
    static : (N, n) ndarray
        The static data that were fused, deg/s (their noise is the gyros' noise during the run).
    rate_hz : float
        Sample rate in Hz.
    names : sequence of str
        Gyro names.
    vg1_model, vg2_model : LinearGaussianModel
        The conventional and ARMA models; omega is the last state of both.
    warmup : int
        Leading samples left out of the RMS.
    progress : callable, optional
        Called with the fraction done; raise ``Cancelled`` from it to stop.
    extra_rms : mapping of str to float, optional
        The RMS of further outputs over the same run (:func:`twin_rms`), by key.
    """
    run = turntable_run(static, rate_hz)
    vg1 = _omega(run_filter(vg1_model, run.z, progress=scaled(progress, 0.0, 0.5)).x, run.z)
    vg2 = _omega(run_filter(vg2_model, run.z, progress=scaled(progress, 0.5, 1.0)).x, run.z)
    return dynamic_result(run, rate_hz, names, vg1, vg2, warmup, extra_rms)


def dynamic_result(
    run: TurntableRun,
    rate_hz: float,
    names: Sequence[str],
    vg1: np.ndarray,
    vg2: np.ndarray,
    warmup: int,
    extra_rms: Mapping[str, float] | None = None,
) -> DynamicCheck:
    """The dynamic check from VG1's and VG2's omega (T,) over ``run`` (NaN where no gyro was measured);
    the other parameters as for :func:`dynamic_check`."""
    z = run.z
    samples, n = z.shape
    mean = z.mean(axis=1)

    def rms(x: np.ndarray) -> float:
        return _rms(x, run.truth, warmup)

    cycle = int(round(len(TURNTABLE_SEGMENTS) * TURNTABLE_SEGMENT_S * rate_hz))
    shown = slice(warmup, min(samples, warmup + cycle))
    t = np.arange(samples) / rate_hz
    trace = DynamicTrace(*(x[shown].copy() for x in (t, run.truth, mean, vg1, vg2)))
    return DynamicCheck(
        names=tuple(names),
        single_rms=tuple(rms(z[:, i]) for i in range(n)),
        mean_rms=rms(mean),
        vg1_rms=rms(vg1),
        vg2_rms=rms(vg2),
        profile=profile_description(),
        samples=samples,
        warmup_samples=warmup,
        trace=trace,
        extra_rms=dict(extra_rms or {}),
    )


def twin_rms(run: TurntableRun, outputs: Mapping[str, np.ndarray], warmup: int) -> dict[str, float]:
    """The RMS error (deg/s) of further outputs over ``run`` (each (T,): a channel's
    :class:`~vgyro_gui.core.fusion.channels.Twin` output), by key."""
    return {key: _rms(x, run.truth, warmup) for key, x in outputs.items()}


def _rms(x: np.ndarray, truth: np.ndarray, warmup: int) -> float:
    """RMS of ``x - truth`` after ``warmup`` samples, over the finite differences."""
    error = x[warmup:] - truth[warmup:]
    return float(np.sqrt(np.mean(error[np.isfinite(error)] ** 2)))


def _omega(states: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The omega state, NaN where no gyro was measured."""
    omega = states[:, -1]
    omega[np.isnan(z).all(axis=1)] = np.nan
    return omega
