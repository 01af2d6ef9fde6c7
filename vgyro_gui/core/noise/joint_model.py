"""The joint fit's model and result: the five IEEE Std 952 terms plus the sensor's output-filter tail.

The Allan variance model is ``sum_k c_k basis_k(tau)`` over the five :data:`TERMS` (see
:mod:`vgyro_gui.core.noise.terms`) and a sixth column, ``-F / tau^2``: white noise through a filter of
time constant Tc has, well past Tc, the Allan variance ``N^2/tau - 3 N^2 Tc / (2 tau^2)`` (IEEE Std
952's exponentially correlated term, expanded), so ``F = 3 N^2 Tc / 2``. Each tone found in the
spectrum (:mod:`vgyro_gui.core.tones`) adds a column after those six, IEEE Std 952's sinusoidal term
at its frequency (its squared amplitude ``Omega0^2`` the coefficient). :class:`JointFit` is what
:func:`~vgyro_gui.core.noise.fit.fit_joint` returns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vgyro_gui.core.noise.quality import P_REJECT, Z_BAND, BandwidthCut, longest_run
from vgyro_gui.core.noise.resolved import B_EVIDENCE_CHI2, RIVAL_CHI2
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS, Coefficient, NoiseTerms

#: the sensor's output filter: white noise through a filter of time constant Tc has, well past Tc,
#: the Allan variance N^2/tau - F/tau^2 with F = 3 N^2 Tc / 2 (IEEE's Markov term expanded); the
#: sixth column of the fit, after the five TERMS, entering only with N and never with Q (the same
#: tau^-2 with the other sign: only their difference shows)
FILTER_COLUMN = len(TERMS)
N_COLUMNS = len(TERMS) + 1
#: the key and unit of the filter's time constant among the coefficients
FILTER_KEY, FILTER_UNIT = "output_filter_time_constant", "s"


#: the key and unit of a tone's amplitude among the coefficients
SINUSOID_KEY, SINUSOID_UNIT = "sinusoid", "deg/s"


def design(tau: np.ndarray, tones: tuple = (), rate_hz: float = 0.0) -> np.ndarray:
    """Allan variance basis of the five terms, the filter's tail and each of ``tones`` (sampled at
    ``rate_hz`` [Hz]) with unit coefficients, shape (len(tau), 6 + len(tones))."""
    return np.column_stack(
        [
            *(TERM_INFO[name].avar_basis(tau) for name in TERMS),
            -(np.asarray(tau) ** -2.0),
            *(tone.avar_basis(tau, rate_hz) for tone in tones),
        ]
    )


@dataclass(frozen=True)
class JointFit:
    """Result of :func:`fit_joint`.

    Attributes
    ----------
    terms : the coefficients in customary units, with 1-sigma or upper bounds.
    coef2 : fitted squared coefficients in second units (:data:`TERMS` order; 0 for a term left out).
    coef2_sigma : 1-sigma of ``coef2``; for a term left out, its sigma were it freed alongside the
        chosen ones (NaN where the data give none).
    tau : taus [s] used by the fit; ``rate_hz`` the sampling rate [Hz].
    chi2, dof : generalised chi-square of the log residuals and its degrees of freedom (points -
        chosen terms).
    p_value : upper-tail probability of ``chi2``; ``rejected`` when below ``quality.P_REJECT``.
    scale : factor the sigmas were multiplied by (``sqrt(chi2 / dof)`` when rejected, else 1).
    residual_z : log residual of each point at ``tau`` against the model, in its sigmas.
    log_sigma : sigma of the log Allan variance of each point (under the model's noise mix).
    in_band : whether each point lies within the curve's 99.9 % band of the model.
    cut : the short taus left out for the sensor's bandwidth (None: nothing cut).
    tau_range : the range set by hand [s] (None: automatic).
    dropped : terms left out because their contribution rose above the curve.
    output_filter : the sensor's output-filter time constant [s] (``-3 N^2 Tc / (2 tau^2)`` in the
        Allan variance), value and sigma when identified, else its upper bound.
    tones : the :class:`~vgyro_gui.core.tones.Tone` s in the model (found in the spectrum).
    unresolved : terms the fit chose but the record does not hold enough of the slope of (shown not
        identified with their 2-sigma bound; see :mod:`vgyro_gui.core.noise.resolved`).
    b_evidence : ``-2 ln`` likelihood ratio of the chosen model against it without bias instability
        (white noise kept), over the dispersion (NaN when B is not chosen); ``b_rival_gain``: how much
        better the best model with B is than the best without it; ``floor_rival_gain``: how much worse
        the best model with B and without K and R is than the best without B (see
        :mod:`vgyro_gui.core.noise.resolved`).
    sinusoids : each tone's fitted amplitude ``Omega0`` [deg/s] with its 1-sigma (value None when the
        fit puts it at zero), in the order of ``tones``.
    """

    terms: NoiseTerms
    coef2: np.ndarray
    coef2_sigma: np.ndarray
    tau: np.ndarray
    rate_hz: float
    chi2: float
    dof: int
    p_value: float = float("nan")
    scale: float = 1.0
    residual_z: np.ndarray | None = None
    in_band: np.ndarray | None = None
    cut: BandwidthCut | None = None
    tau_range: tuple[float, float] | None = None
    dropped: tuple[str, ...] = ()
    output_filter: Coefficient = Coefficient(None, None, None, FILTER_UNIT)
    log_sigma: np.ndarray | None = None
    tones: tuple = ()
    sinusoids: tuple[Coefficient, ...] = ()
    unresolved: tuple[str, ...] = ()
    b_evidence: float = float("nan")
    b_rival_gain: float = float("nan")
    floor_rival_gain: float = float("nan")

    def curve_band(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` Allan deviation [deg/s] of the measured curve's 99.9 % band at :attr:`tau`
        (the bias-corrected points, each with the sigma of its log under the model's noise mix)."""
        sigma = self.log_sigma
        assert sigma is not None  # every fit sets it
        ln_var = np.log(self.model_adev(self.tau) ** 2) + self.residual_z * sigma
        return np.exp((ln_var - Z_BAND * sigma) / 2), np.exp((ln_var + Z_BAND * sigma) / 2)

    @property
    def rejected(self) -> bool:
        """Whether the model is rejected (p-value below ``quality.P_REJECT``)."""
        return bool(np.isfinite(self.p_value) and self.p_value < P_REJECT)

    @property
    def claimed_tau(self) -> tuple[float, float]:
        """The tau range [s] over which the model stays within the curve's band: the longest run of
        fitted points inside it (the whole fitted range for a model that describes the data)."""
        if self.in_band is None:
            return float(self.tau[0]), float(self.tau[-1])
        run = longest_run(self.in_band)
        if run is None:
            return float("nan"), float("nan")
        return float(self.tau[run[0]]), float(self.tau[run[1]])

    def quality_note(self, name: str) -> str | None:
        """The "poor fit" note naming gyro ``name`` when the model is rejected or misses the curve."""
        outside = self.tau[~self.in_band] if self.in_band is not None else np.empty(0)
        if not self.rejected and outside.size == 0:
            return None
        parts = []
        if self.rejected:
            p_text = "p < 1e-300" if self.p_value == 0 else f"p = {self.p_value:.2g}"
            parts.append(
                f"{name}: poor fit: the noise model is rejected (chi2 = {self.chi2:.4g} for {self.dof} dof, "
                f"{p_text} < {P_REJECT:g}); the uncertainties are scaled by {self.scale:.3g}"
            )
        else:
            parts.append(f"{name}: poor fit: the model leaves the curve's 99.9 % band")
        if self.dropped:
            parts.append(
                "left out because alone they rise above the curve: "
                + ", ".join(TERM_INFO[n].symbol for n in self.dropped)
            )
        if outside.size:
            lo, hi = self.claimed_tau
            parts.append(
                "the model leaves the curve's 99.9 % band at tau = "
                + ", ".join(f"{t:.3g}" for t in outside)
                + " s"
                + (f"; it describes the curve only from {lo:.3g} to {hi:.3g} s" if np.isfinite(lo) else "")
            )
        return "; ".join(parts)

    def contributions(self, tau: np.ndarray) -> dict[str, np.ndarray]:
        """Allan deviation [deg/s] of each fitted term alone at ``tau`` [s]."""
        tau = np.asarray(tau, dtype=float)
        return {n: np.sqrt(self.coef2[i] * TERM_INFO[n].avar_basis(tau)) for i, n in enumerate(TERMS)}

    def tone_contributions(self, tau: np.ndarray) -> list[np.ndarray]:
        """Allan deviation [deg/s] of each tone alone at ``tau`` [s], in the order of :attr:`tones`."""
        tau = np.asarray(tau, dtype=float)
        return [
            np.sqrt(self.coef2[N_COLUMNS + i] * tone.avar_basis(tau, self.rate_hz))
            for i, tone in enumerate(self.tones)
        ]

    def unresolved_notes(self, name: str) -> list[str]:
        """One note per term the record is too short to hold, and one when B is identified but a rise
        describes the curve about as well, naming gyro ``name``."""
        notes = [
            f"{name}: {TERM_INFO[term].symbol} not identified: white noise in its place describes the curve "
            f"up to tau = {self.tau[-1]:.3g} s within chi2 = {self.b_evidence:.2g} (a floor needs "
            f"{B_EVIDENCE_CHI2:.3g}), so the record does not reach its floor (the fitted value kept as a "
            f"bound: < {self.terms[term].upper_bound:.3g} {self.terms[term].unit})"
            for term in self.unresolved
        ]
        b = self.terms.bias_instability
        if b.identified and self.b_rival_gain < RIVAL_CHI2:
            notes.append(
                f"{name}: B = {b.value:.3g} {b.unit} is identified, but a model with rate random walk or "
                f"rate ramp in its place describes the curve within chi2 = {self.b_rival_gain:.2g}: the "
                "record does not tell a floor from a slow rise (a longer record would)"
            )
        rises = [t for t in ("rate_random_walk", "rate_ramp") if self.terms[t].identified]
        if rises and not b.identified and self.floor_rival_gain < RIVAL_CHI2:
            said = ", ".join(
                f"{TERM_INFO[t].symbol} = {self.terms[t].value:.3g} {self.terms[t].unit}" for t in rises
            )
            notes.append(
                f"{name}: {said} is identified, but a model with bias instability in its place describes "
                f"the curve within chi2 = {self.floor_rival_gain:.2g}: the record does not tell a slow rise "
                "from a floor (a longer record would)"
            )
        return notes

    def tone_notes(self, name: str, unit: str = "deg/s") -> list[str]:
        """One note per tone in the model, naming gyro ``name`` (its amplitude in ``unit``)."""
        return [
            f"{name}: a tone at {tone.frequency_hz:.3g} Hz ({c.value:.2g} {unit}) is part of the model "
            "(IEEE Std 952's sinusoidal term)"
            if c.identified
            else f"{name}: a tone at {tone.frequency_hz:.3g} Hz is in the spectrum; its amplitude in the "
            "Allan variance is not resolved"
            for tone, c in zip(self.tones, self.sinusoids)
        ]

    def filter_reduction(self, tau: np.ndarray) -> np.ndarray:
        """The Allan variance [(deg/s)^2] the output filter removes at ``tau`` [s] (0 when not fitted)."""
        return self.coef2[FILTER_COLUMN] * np.asarray(tau, dtype=float) ** -2.0

    def model_adev(self, tau: np.ndarray) -> np.ndarray:
        """Allan deviation [deg/s] of the fitted model at ``tau`` [s]; NaN where the output filter's
        tail (an expansion valid past the taus fitted) would make the variance non-positive."""
        avar = design(np.atleast_1d(np.asarray(tau, dtype=float)), self.tones, self.rate_hz) @ self.coef2
        return np.sqrt(np.where(avar > 0, avar, np.nan))
