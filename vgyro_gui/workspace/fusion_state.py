"""The Fusion tab's state: its settings, the noise terms it fuses with and the edited correlation.

:class:`FusionSettings` declares every fusion setting once (name, type, default): the session form
(:meth:`FusionSettings.to_session` / :meth:`FusionSettings.from_session`), the core's options
(:meth:`FusionSettings.options`) and the widgets (``gui.fusion.params``'s binding table, keyed by
these names) all iterate :data:`SETTINGS`. :class:`FusionState` holds the settings and the numbers a
run uses (terms per gyro as :class:`~vgyro_gui.core.fusion.terms.GyroTermsUsed`, the correlation as
edited): the widgets show them and write the user's edits into it; a run reads it, never a widget's
text. Units: omega_std deg/s, bandwidth_hz Hz, warmup_percent %, terms in their customary units
(N deg/h^0.5, K deg/h^1.5, Q deg). No Qt here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np

from vgyro_gui.core.array.board import Board
from vgyro_gui.core.fusion.options import FusionOptions
from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.errors import DataError
from vgyro_gui.workspace.events import Event

_CORE = FusionOptions()

#: the terms a user may edit: field of GyroTermsUsed -> key of its ``sources``
TERM_FIELDS = {"N_deg_rh": "N", "K_deg_h15": "K", "Q_deg": "Q"}
#: a term's source when it is only the 2-sigma upper bound (``core.fusion.terms.resolve_terms``), and
#: when the user chose to leave such a term out
BOUND, LEFT_OUT = "upper bound", "bound left out"


@dataclass(frozen=True)
class FusionSettings:
    """Every setting of the Fusion tab (the session's ``fusion`` keys but ``terms`` and ``correlation``).

    Attributes
    ----------
    omega_std : omega's per-step random walk, deg/s; ``None``: the core's default (K_min sqrt(T)).
    arma_selection : "fixed", "aic" or "bic"; arma_p, arma_q : the fixed ARMA order.
    arma_method : "ls" or "mle".
    samples : samples fused from the start, ``None`` for all of them.
    warmup_percent : share of the run left out of the 1-sigma, %.
    detrend_order : polynomial removed before fusing, ``None`` for none.
    quantization_in_r : add 2Q^2/T^2 to R. dynamic : also run the turntable check.
    bandwidth_hz : the bandwidth each VG is tuned to, Hz; ``None``: the omega step rules.
    segment : which samples are fused (``core.gridded.SEGMENTS``): "all", or "static" (the static
        stretches only, each with its own mean removed, joined as gaps).
    bounds : what a term that only has its 2-sigma upper bound becomes: "use" (the bound, as the core
        does) or "leave out" (K 0: no rate random walk for that gyro; an N always needs a value).
    temp_compensate : each gyro's thermal model (a temperature channel's, ``core.thermal``) removed
        from the samples before fusing (``vgyro fuse --temp-compensate``).
    """

    omega_std: float | None = _CORE.omega_std
    arma_selection: str = _CORE.arma_selection
    arma_p: int = _CORE.arma_order[0]
    arma_q: int = _CORE.arma_order[1]
    arma_method: str = _CORE.arma_method
    samples: int | None = None
    warmup_percent: int = round(100 * _CORE.warmup_fraction)
    detrend_order: int | None = _CORE.detrend_order
    quantization_in_r: bool = _CORE.quantization_in_r
    dynamic: bool = _CORE.dynamic
    bandwidth_hz: float | None = _CORE.bandwidth_hz
    segment: str = "all"
    bounds: str = "use"
    temp_compensate: bool = False

    def options(self) -> FusionOptions:
        """The core's options for these settings (the same names; the ARMA order and warm-up joined)."""
        same = {k: v for k, v in asdict(self).items() if k in _OPTION_NAMES}
        tuned = self.bandwidth_hz is not None  # a bandwidth sets the omega step: never both
        return FusionOptions(
            **{**same, "omega_std": None if tuned else self.omega_std},
            arma_order=(self.arma_p, self.arma_q),
            warmup_fraction=self.warmup_percent / 100.0,
        )

    def to_session(self) -> dict[str, Any]:
        """The settings as the session's ``fusion`` keys."""
        return asdict(self)

    @classmethod
    def from_session(cls, state: Mapping[str, Any]) -> FusionSettings:
        """Settings from a session's ``fusion`` object (a key absent in older sessions keeps its default)."""
        return cls(**{name: state[name] for name in SETTINGS if name in state})


#: the settings' names, in order: what the session, restore and the widget binding iterate
SETTINGS: tuple[str, ...] = tuple(f.name for f in fields(FusionSettings))
_OPTION_NAMES = {f.name for f in fields(FusionOptions)} & set(SETTINGS)


def parse_term(text: str, name: str, key: str) -> float | None:
    """A terms table cell's text as a number (``DataError`` naming the gyro and term): N > 0, K and
    Q >= 0; an empty Q is ``None`` (left out of R)."""
    cleaned = text.strip().replace(",", ".")
    if cleaned in ("", "—") and key == "Q":
        return None
    try:
        value = float(cleaned)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value < 0 or (key == "N" and value <= 0):
        bound = "> 0" if key == "N" else ">= 0"
        raise DataError(f"{name} {key}: {text.strip()!r} must be a number {bound}")
    return value


class FusionState:
    """The Fusion tab's settings and the numbers a run uses (see the module docstring).

    Events: ``settings_changed(FusionSettings)``, ``board_changed(Board | None)``,
    ``terms_changed(tuple[GyroTermsUsed, ...])``,
    ``correlation_changed(ndarray | None)`` (the edited correlation; ``None``: the computed one stands).
    """

    def __init__(self) -> None:
        self.settings = FusionSettings()
        #: the terms as given (resolved from the Allan tab's) and the line saying where from
        self.given: tuple[GyroTermsUsed, ...] = ()
        self.source = "no recording"
        #: the terms the run uses: the given ones with the user's edits (sources "edited")
        self.terms: tuple[GyroTermsUsed, ...] = ()
        self.correlation: np.ndarray | None = None
        #: a session's edited terms and correlation, applied to the terms and shape that arrive next
        self.pending_terms: list[dict[str, Any]] | None = None
        self.pending_correlation: list[list[float]] | None = None
        #: the array board (``core.array.board.Board``) the gyros belong to, or None. It describes the
        #: hardware, not a recording: a new recording keeps it (fused per board axis when its
        #: channels are there)
        self.board: Board | None = None
        self.settings_changed = Event("settings_changed")
        self.board_changed = Event("board_changed")
        self.terms_changed = Event("terms_changed")
        self.correlation_changed = Event("correlation_changed")

    # ------------------------------------------------------------ settings
    def set(self, **changes: Any) -> None:
        """Change settings by name (a name not in :data:`SETTINGS` is a TypeError)."""
        settings = replace(self.settings, **changes)
        if settings != self.settings:
            bounds_changed = settings.bounds != self.settings.bounds
            self.settings = settings
            self.settings_changed.emit(settings)
            if bounds_changed and self.terms:
                self.terms = self._bounded(self.terms)
                self.terms_changed.emit(self.terms)

    def set_board(self, board: Board | None) -> None:
        """The array board whose IMUs are fused per board axis (None: the gyros as given)."""
        if board is not self.board:
            self.board = board
            self.board_changed.emit(board)

    # --------------------------------------------------------------- terms
    def set_terms(self, given: Sequence[GyroTermsUsed], source: str) -> None:
        """New terms (this discards edits, but for a session's pending ones, applied by gyro name); a
        bound K is left out when the settings say so (:attr:`FusionSettings.bounds`)."""
        self.given, self.source = tuple(given), source
        terms = self._bounded(self.given)
        pending, self.pending_terms = self.pending_terms, None
        if pending:
            saved = {t["name"]: t for t in pending}
            terms = tuple(_with_edits(t, saved.get(t.name)) for t in terms)
        self.terms = terms
        self.terms_changed.emit(self.terms)

    def edit_term(self, row: int, field_name: str, value: float | None) -> None:
        """The user set ``field_name`` (a key of :data:`TERM_FIELDS`) of gyro ``row`` to ``value``."""
        old = self.terms[row]
        if getattr(old, field_name) == value:
            return
        key = TERM_FIELDS[field_name]
        sources = {**old.sources, key: "edited"}
        terms = list(self.terms)
        changes: dict[str, Any] = {field_name: value, "sources": sources}
        terms[row] = replace(old, **changes)
        self.terms = tuple(terms)
        self.terms_changed.emit(self.terms)

    def reset_terms(self) -> None:
        """Back to the terms given (edits discarded; the bounds as the settings say)."""
        self.terms = self._bounded(self.given)
        self.terms_changed.emit(self.terms)

    def _bounded(self, terms: Sequence[GyroTermsUsed]) -> tuple[GyroTermsUsed, ...]:
        """``terms`` with each K that is a 2-sigma bound used, or left out (0), as the settings say; a
        term the user edited stays as it is."""
        leave = self.settings.bounds == "leave out"
        out = []
        for t in terms:
            k = t.sources.get("K")
            if leave and k == BOUND:
                t = replace(t, K_deg_h15=0.0, sources={**t.sources, "K": LEFT_OUT})
            elif not leave and k == LEFT_OUT:
                given = next((g for g in self.given if g.name == t.name), None)
                if given is not None:
                    t = replace(t, K_deg_h15=given.K_deg_h15, sources={**t.sources, "K": BOUND})
            out.append(t)
        return tuple(out)

    # --------------------------------------------------------- correlation
    def set_correlation(self, rho: np.ndarray | None) -> None:
        """The user's correlation (``None``: the computed one stands)."""
        self.correlation = None if rho is None else np.array(rho, dtype=float)
        self.correlation_changed.emit(self.correlation)

    def take_pending_correlation(self, n: int) -> np.ndarray | None:
        """A session's edited correlation if it is ``n`` x ``n`` (it is used once, then forgotten)."""
        pending, self.pending_correlation = self.pending_correlation, None
        rho = None if pending is None else np.asarray(pending, dtype=float)
        return rho if rho is not None and rho.shape == (n, n) else None

    # ------------------------------------------------------------- lifecycle
    def clear_recording(self) -> None:
        """A new recording: its terms and correlation are not known yet (the settings stay)."""
        self.given, self.terms, self.source = (), (), "waiting for this recording's noise terms"
        self.correlation = None
        self.terms_changed.emit(self.terms)
        self.correlation_changed.emit(None)

    def to_session(self) -> dict[str, Any]:
        """The session's ``fusion`` object: the terms as the run uses them, the edited correlation, the
        settings."""
        return {
            "terms": [
                {k: v for k, v in asdict(t).items() if k in ("name", *TERM_FIELDS, "sources")}
                for t in self.terms
            ],
            "correlation": None if self.correlation is None else self.correlation.tolist(),
            **self.settings.to_session(),
        }

    def restore(self, state: Mapping[str, Any]) -> None:
        """A session's ``fusion`` object: settings now, its edited terms and correlation when the
        recording's terms and shape arrive."""
        self.pending_terms = [t for t in state["terms"] if "edited" in t["sources"].values()] or None
        self.pending_correlation = state["correlation"]
        settings = FusionSettings.from_session(state)
        if settings != self.settings:
            self.settings = settings
            self.settings_changed.emit(settings)


def _with_edits(terms: GyroTermsUsed, saved: Mapping[str, Any] | None) -> GyroTermsUsed:
    """``terms`` with the values a session marked "edited"."""
    if saved is None:
        return terms
    edited = {f: saved[f] for f, key in TERM_FIELDS.items() if saved["sources"].get(key) == "edited"}
    if not edited:
        return terms
    sources = {**terms.sources, **{TERM_FIELDS[f]: "edited" for f in edited}}
    return replace(terms, **edited, sources=sources)
