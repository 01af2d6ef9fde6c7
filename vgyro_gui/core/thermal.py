"""A gyro's thermal sensitivity: the drift of its rate that follows a temperature channel.

Plain sensitivity
    The least-squares slope of the rate on the temperature over every sample both have [deg/h per
    degC]. Its 1-sigma, and the test of whether the drift follows temperature at all, come from the
    regression of the :data:`BLOCKS` block means of the rate on those of the temperature: block
    means average the white noise away, and their residual scatter holds the slow noise the slope
    must stand out from (the per-sample regression's sigma would treat correlated noise as white).
    ``correlation`` is Pearson's r of those block means.

Lagged sensitivity
    A gyro's die lags the sensor that measures its temperature: the rate follows the temperature
    through a first-order lag ``L`` [s] (``T_L' = (T - T_L) / L``). For each ``L`` of a log grid from
    one sample to a quarter of the span (and 0, the plain model) the rate's least-squares slope on
    ``T_L`` is fitted (on means of groups of samples, at most :data:`SEARCH_POINTS`); the ``L`` with
    the least residual sum of squares is kept, with its slope over every sample and the block-mean
    sigma. It is the thermal model ``--temp-compensate`` removes.

Follows
    The drift follows temperature when the block-mean slope differs from 0 at the program's
    rejection level (``quality.P_REJECT``, two-sided t-test with ``BLOCKS - 2`` dof).

Compensation
    The rate minus ``slope * (T_L - mean T_L)``: the drift the temperature explains goes, the mean
    rate stays. What it does to the noise terms: the thermal drift is slow, so it had been read as
    rate random walk (K) and rate ramp (R), and sometimes bias instability (B); those come out lower
    (down to the sensor's own) or not identified. Q and N, set by the short taus, do not change. A
    compensation fitted on the same record also removes the part of the sensor's own rate random
    walk that happens to look like the temperature: with few temperature cycles, K and R come out
    somewhat low.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np

from vgyro_gui.core.gridded import prepare
from vgyro_gui.core.noise.quality import P_REJECT
from vgyro_gui.core.noise.terms import Coefficient

#: block means used for the sigma, the correlation and the test
BLOCKS = 32
#: lags tried between one sample and a quarter of the span (plus 0)
LAGS = 40
#: the lag is searched on at most this many group means of the samples
SEARCH_POINTS = 20_000
SENSITIVITY_UNIT = "deg/h/degC"
#: what the compensation does, in a user's words (the GUI's checkboxes say it)
COMPENSATION_HINT = (
    "Remove each gyro's fitted thermal drift (its slope on the temperature channel, through the lag\n"
    "that fits best) before the analysis, for the gyros whose drift follows temperature:\n"
    "rate random walk K and rate ramp R then no longer carry the thermal drift (Q and N do not change)"
)
_HOUR = 3600.0


@dataclass(frozen=True)
class ThermalFit:
    """One gyro's thermal sensitivity (see the module docstring).

    Attributes
    ----------
    sensitivity : the plain least-squares slope [deg/h/degC] with its block-mean 1-sigma.
    correlation : Pearson's r of the block means of rate and temperature.
    p_value : of the block-mean slope (two-sided t-test).
    lag_s : the first-order lag [s] of the lagged model (0: none fitted better).
    lagged_sensitivity : the slope [deg/h/degC] on the lagged temperature, with its 1-sigma.
    follows : whether the drift follows temperature (``p_value < P_REJECT``).
    temperature_range_degc : ``(min, max)`` of the temperature.
    """

    sensitivity: Coefficient
    correlation: float
    p_value: float
    lag_s: float
    lagged_sensitivity: Coefficient
    follows: bool
    temperature_range_degc: tuple[float, float]

    def drift(self, temperature: np.ndarray, rate_hz: float) -> np.ndarray:
        """The thermal drift [deg/s] of the lagged model for ``temperature`` [degC] sampled at
        ``rate_hz`` [Hz] (mean zero over the samples present)."""
        lagged = lag(_filled(temperature), self.lag_s, rate_hz)
        slope = (self.lagged_sensitivity.value or 0.0) / _HOUR
        return slope * (lagged - np.nanmean(np.where(np.isnan(temperature), np.nan, lagged)))

    def note(self, name: str) -> str:
        """The note naming gyro ``name`` when its drift follows temperature."""
        s, lagged = self.sensitivity, self.lagged_sensitivity
        text = (
            f"{name}: the drift follows temperature: {s.value:.3g} ± {s.sigma:.2g} deg/h/degC "
            f"(r = {self.correlation:.2f} over {BLOCKS} block means, "
            f"{self.temperature_range_degc[0]:.3g} to {self.temperature_range_degc[1]:.3g} degC)"
        )
        if self.lag_s > 0:
            text += f"; with a lag of {self.lag_s:.3g} s: {lagged.value:.3g} ± {lagged.sigma:.2g} deg/h/degC"
        removed = "--temp-compensate, or the GUI's 'Temperature compensation'"
        return text + f"; it reads as K and R unless removed ({removed})"

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form (the gyro's ``temperature`` entry)."""
        return {
            "sensitivity": self.sensitivity.to_dict(),
            "correlation": self.correlation,
            "p_value": self.p_value,
            "follows": self.follows,
            "lagged": {"sensitivity": self.lagged_sensitivity.to_dict(), "lag_s": self.lag_s},
            "temperature_range_degc": list(self.temperature_range_degc),
            "blocks": BLOCKS,
        }


def lag(temperature: np.ndarray, lag_s: float, rate_hz: float) -> np.ndarray:
    """``temperature`` through a first-order lag of ``lag_s`` [s], started settled (0: unchanged)."""
    if lag_s <= 0:
        return np.asarray(temperature, dtype=float)
    import scipy.signal

    a = float(np.exp(-1.0 / (lag_s * rate_hz)))
    x = np.asarray(temperature, dtype=float)
    out, _ = scipy.signal.lfilter([1.0 - a], [1.0, -a], x, zi=[a * x[0]])
    return out


def _filled(x: np.ndarray) -> np.ndarray:
    """``x`` with its NaN linearly interpolated (ends held)."""
    x = np.asarray(x, dtype=float)
    bad = np.isnan(x)
    if not bad.any():
        return x
    k = np.arange(x.size)
    return np.interp(k, k[~bad], x[~bad])


def block_means(x: np.ndarray) -> np.ndarray:
    """Means of :data:`BLOCKS` equal blocks (NaN skipped; a block without a sample is NaN): with
    :func:`block_means` of the temperature, the points of a rate-against-temperature plot."""
    usable = x.size // BLOCKS * BLOCKS
    with warnings.catch_warnings():  # an all-NaN block (a gap) is NaN, said by the caller
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(x[:usable].reshape(BLOCKS, -1), axis=1)


def _slope(x: np.ndarray, temp: np.ndarray, keep: np.ndarray) -> tuple[float, float, float, float]:
    """Least-squares slope [deg/s/degC] of ``x`` on ``temp`` over ``keep``, its block-mean sigma,
    the block means' r and the slope's p-value."""
    import scipy.stats

    xs, ts = x[keep], temp[keep]
    dt = ts - ts.mean()
    denom = float(dt @ dt)
    slope = float(dt @ (xs - xs.mean()) / denom) if denom > 0 else float("nan")
    xb, tb = block_means(np.where(keep, x, np.nan)), block_means(np.where(keep, temp, np.nan))
    ok = np.isfinite(xb) & np.isfinite(tb)
    xb, tb = xb[ok], tb[ok]
    if xb.size < 4 or not np.ptp(tb) > 0:
        return slope, float("nan"), float("nan"), float("nan")
    fit = scipy.stats.linregress(tb, xb)
    return slope, float(fit.stderr), float(fit.rvalue), float(fit.pvalue)


def _best_lag(x: np.ndarray, filled: np.ndarray, keep: np.ndarray, rate_hz: float) -> float:
    """The lag [s] of the grid (0, then :data:`LAGS` from one group to a quarter of the span) whose
    lagged temperature leaves the least residual sum of squares; searched on means of groups of
    samples (at most :data:`SEARCH_POINTS` of them: the drift is slow, and a lag shorter than a
    group is as good as none)."""
    group = max(1, x.size // SEARCH_POINTS)
    usable = x.size // group * group
    with warnings.catch_warnings():  # a group without a sample is NaN, left out
        warnings.simplefilter("ignore", RuntimeWarning)
        xs = np.nanmean(np.where(keep, x, np.nan)[:usable].reshape(-1, group), axis=1)
    ts = filled[:usable].reshape(-1, group).mean(axis=1)
    ok = np.isfinite(xs)
    rate_s = rate_hz / group
    best, best_lag = np.inf, 0.0
    for lag_s in (0.0, *np.geomspace(1.0 / rate_s, usable / rate_hz / 4.0, LAGS)):
        lagged = lag(ts, lag_s, rate_s)[ok]
        dt, dx = lagged - lagged.mean(), xs[ok] - xs[ok].mean()
        denom = float(dt @ dt)
        if not denom > 0:
            continue
        resid = dx - float(dt @ dx) / denom * dt
        if (sse := float(resid @ resid)) < best:
            best, best_lag = sse, float(lag_s)
    return best_lag


def fit_thermal(rate: np.ndarray, temperature: np.ndarray, rate_hz: float) -> ThermalFit | None:
    """The thermal sensitivity of ``rate`` [deg/s] on ``temperature`` [degC], both at ``rate_hz``
    [Hz] on the same grid (NaN: missing); None when the temperature does not change or fewer than
    ``BLOCKS`` samples have both."""
    x = np.asarray(rate, dtype=float)
    temp = np.asarray(temperature, dtype=float)
    keep = np.isfinite(x) & np.isfinite(temp)
    if keep.sum() < BLOCKS * 2 or not np.ptp(temp[keep]) > 0:
        return None
    slope, sigma, r, p = _slope(x, temp, keep)
    filled = _filled(temp)
    lag_s = _best_lag(x, filled, keep, rate_hz)
    b, sb, _, _ = _slope(x, lag(filled, lag_s, rate_hz), keep) if lag_s > 0 else (slope, sigma, r, p)

    def coefficient(value: float, sd: float) -> Coefficient:
        return Coefficient(
            value * _HOUR if np.isfinite(value) else None,
            sd * _HOUR if np.isfinite(sd) else None,
            None,
            SENSITIVITY_UNIT,
        )

    return ThermalFit(
        coefficient(slope, sigma),
        r,
        p,
        lag_s,
        coefficient(b, sb),
        bool(np.isfinite(p) and p < P_REJECT),
        (float(np.min(temp[keep])), float(np.max(temp[keep]))),
    )


def compensate(rate: np.ndarray, temperature: np.ndarray, fit: ThermalFit, rate_hz: float) -> np.ndarray:
    """``rate`` [deg/s] with the thermal drift of ``fit`` removed (see the module docstring)."""
    return np.asarray(rate, dtype=float) - fit.drift(temperature, rate_hz)


@dataclass(frozen=True)
class ThermalAnalysis:
    """The thermal fits of a recording's gyros: ``channel`` the temperature column used, ``fits``
    one :class:`ThermalFit` (or None) per gyro, ``data`` the gyros (M, n) [deg/s], compensated when
    asked, ``temperature`` (M,) [degC] on the same grid (NaN where missing), ``notes`` for the user."""

    channel: str
    fits: tuple[ThermalFit | None, ...]
    data: np.ndarray
    notes: tuple[str, ...]
    temperature: np.ndarray


def temperature_channel(recording) -> str | None:
    """The first auxiliary column of ``recording`` whose name starts with ``temp`` (degC), or None."""
    return next((name for name in recording.aux if name.strip().lower().startswith("temp")), None)


def thermal_analysis(prepared, names, compensate_drift: bool = False) -> ThermalAnalysis | None:
    """Each gyro's :func:`fit_thermal` on the temperature channel of a ``core.gridded.Prepared``
    recording (None without one); with ``compensate_drift`` the gyros whose drift follows it come
    back with the lagged model removed (see the module docstring)."""
    recording = prepared.recording
    channel = temperature_channel(recording)
    if channel is None:
        return None
    rate_hz = float(recording.rate_hz)
    _, _, present = recording.on_grid()
    temp = np.full(present.size, np.nan)
    temp[present] = np.asarray(recording.aux[channel], dtype=float)
    data = np.array(prepared.data, dtype=float)
    fits = tuple(fit_thermal(data[:, i], temp, rate_hz) for i in range(data.shape[1]))
    notes = [fit.note(name) for name, fit in zip(names, fits) if fit is not None and fit.follows]
    if compensate_drift:
        done = []
        for i, fit in enumerate(fits):
            if fit is not None and fit.follows:
                data[:, i] = compensate(data[:, i], temp, fit, rate_hz)
                done.append(names[i])
        notes.append(
            f"--temp-compensate: the thermal model (slope on {channel}, lagged) removed before the Allan "
            f"analysis from {', '.join(done)}: K and R no longer carry the thermal drift"
            if done
            else f"--temp-compensate: no gyro's drift follows {channel}: nothing removed"
        )
    return ThermalAnalysis(channel, fits, data, tuple(notes), temp)


def compensated_input(given, recording, segment: str = "all", despike: bool = False):
    """``(given, notes)``: a fusion input ``given`` (``core.fusion.recording_input.FusionInput``, cut
    from every gyro of ``recording`` with ``segment`` and ``despike``) with each gyro's thermal model
    removed, and the notes saying what was done; ``given`` unchanged and no note without a temperature
    channel. The one compensation of ``vgyro fuse --temp-compensate`` and the Fusion tab's checkbox."""
    thermal = thermal_analysis(prepare(recording, segment, despike), recording.names, True)
    if thermal is None:
        return given, ()
    return replace(given, data=thermal.data[: given.samples]), thermal.notes
