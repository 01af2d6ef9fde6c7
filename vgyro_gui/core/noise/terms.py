"""The five IEEE Std 952 noise terms: their Allan variance, log-log slope, units and reading points.

The Allan variance of each term (the paper's Table 1), with sigma in deg/s and tau in s:

==================== ========= ======= ============================== ==============
term                 symbol    slope   Allan variance                 unit
==================== ========= ======= ============================== ==============
quantization         Q         -1      3 Q^2 / tau^2                  deg
angle_random_walk    N         -1/2    N^2 / tau                      deg/h^0.5
bias_instability     B         0       (2 ln 2 / pi) B^2              deg/h
rate_random_walk     K         +1/2    K^2 tau / 3                    deg/h^1.5
rate_ramp            R         +1      R^2 tau^2 / 2                  deg/h^2
==================== ========= ======= ============================== ==============

Inside the fits the coefficients are in "second" units (deg, deg/s^0.5, deg/s, deg/s^1.5, deg/s^2);
:attr:`Term.to_customary` converts them to the customary units above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TERMS = ("quantization", "angle_random_walk", "bias_instability", "rate_random_walk", "rate_ramp")

#: sigma of flicker FM over the bias-instability coefficient: sqrt(2 ln 2 / pi), about 0.664
FLICKER_FACTOR = math.sqrt(2.0 * math.log(2.0) / math.pi)


@dataclass(frozen=True)
class Term:
    """One IEEE Std 952 noise term.

    Attributes
    ----------
    name, symbol : the term's name (one of :data:`TERMS`) and its usual letter.
    slope : slope of the Allan deviation in log-log (-1, -1/2, 0, 1/2, 1).
    unit : customary unit of the coefficient.
    to_customary : multiply a coefficient in second units (deg/s^(slope+1/2)...) by this to get ``unit``.
    alpha : the power-law exponent of the rate PSD this term produces (Stable32's alpha); ``None`` for
        the rate ramp, which is deterministic.
    avar_scale : the Allan variance is ``avar_scale * coefficient^2 * tau^(2 * slope)`` (second units).
    read_tau_s : where the IEEE reading of a fitted line is made: the coefficient is
        ``adev(read_tau_s) * read_factor`` (for B, the flat level divided by 0.664).
    read_factor : see ``read_tau_s``.
    """

    name: str
    symbol: str
    slope: float
    unit: str
    to_customary: float
    alpha: int | None
    avar_scale: float
    read_tau_s: float
    read_factor: float

    def avar_basis(self, tau: np.ndarray) -> np.ndarray:
        """Allan variance at ``tau`` [s] of this term with a unit coefficient (second units)."""
        return self.avar_scale * np.asarray(tau, dtype=float) ** (2.0 * self.slope)

    def coefficient_from_line(self, level: float) -> float:
        """Coefficient in customary units of the line ``adev = level * tau^slope`` (adev in deg/s)."""
        return level * self.read_tau_s**self.slope * self.read_factor * self.to_customary


_HOUR = 3600.0
TERM_INFO: dict[str, Term] = {
    t.name: t
    for t in (
        Term("quantization", "Q", -1.0, "deg", 1.0, 2, 3.0, math.sqrt(3.0), 1.0),
        Term("angle_random_walk", "N", -0.5, "deg/h^0.5", math.sqrt(_HOUR), 0, 1.0, 1.0, 1.0),
        Term("bias_instability", "B", 0.0, "deg/h", _HOUR, -1, FLICKER_FACTOR**2, 1.0, 1.0 / FLICKER_FACTOR),
        Term("rate_random_walk", "K", 0.5, "deg/h^1.5", _HOUR**1.5, -2, 1.0 / 3.0, 3.0, 1.0),
        Term("rate_ramp", "R", 1.0, "deg/h^2", _HOUR**2, None, 0.5, math.sqrt(2.0), 1.0),
    )
}
TERM_BY_SLOPE: dict[float, Term] = {t.slope: t for t in TERM_INFO.values()}


@dataclass(frozen=True)
class Coefficient:
    """A fitted noise coefficient in its customary unit.

    ``value`` and ``sigma`` (1-sigma) are ``None`` when the data do not resolve the term ("not
    identified"); ``upper_bound`` is then the 2-sigma upper limit when the data give one (else ``None``).
    For an identified term ``upper_bound`` is ``None``.
    """

    value: float | None
    sigma: float | None
    upper_bound: float | None
    unit: str

    @property
    def identified(self) -> bool:
        """Whether the data resolve this term."""
        return self.value is not None

    def to_dict(self) -> dict[str, float | str | None]:
        """JSON-ready form: ``{"value", "sigma", "upper_bound", "unit"}``, ``None`` for null."""
        return {"value": self.value, "sigma": self.sigma, "upper_bound": self.upper_bound, "unit": self.unit}


@dataclass(frozen=True)
class NoiseTerms:
    """The five coefficients of one gyro, each a :class:`Coefficient` in its customary unit."""

    quantization: Coefficient
    angle_random_walk: Coefficient
    bias_instability: Coefficient
    rate_random_walk: Coefficient
    rate_ramp: Coefficient

    def __getitem__(self, name: str) -> Coefficient:
        if name not in TERMS:
            raise KeyError(name)
        return getattr(self, name)

    def to_dict(self) -> dict[str, dict[str, float | str | None]]:
        """JSON-ready form keyed by term name."""
        return {name: self[name].to_dict() for name in TERMS}


def term(name: str) -> Term:
    """The :class:`Term` called ``name``; a ``KeyError`` naming the valid terms otherwise."""
    try:
        return TERM_INFO[name]
    except KeyError:
        raise KeyError(f"unknown noise term {name!r}; expected one of {', '.join(TERMS)}") from None
