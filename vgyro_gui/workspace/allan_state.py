"""The Allan tab's state: its settings, its fit view and ranges, the array board it summarises.

:class:`AllanSettings` declares every setting of the tab's controls once (name, type, default): the
session form (:meth:`AllanSettings.to_session` / :meth:`AllanSettings.from_session`), the analysis
request (:meth:`AllanSettings.request`) and the widgets (``gui.allan.controls``, which write each
edit here and show each change) all iterate :data:`SETTINGS`. :class:`AllanState` holds them with the
fit view (mode, gyro shown, every gyro's tau ranges as :class:`~vgyro_gui.core.noise.segments.TauRange`)
and the array board (``core.array.board.Board``) whose summary the tab shows: a run reads the state,
never a widget's text. The session's ``allan`` object (:mod:`vgyro_gui.io.session`) is
:meth:`AllanState.to_session`.

The analysis itself, its request and the terms published are the :class:`~.model.Workspace`'s (the
Fusion tab reads them too). Units: rate_hz Hz, sample_range s of the recording's t, taus s. No Qt here.

Sensor kind (``AllanSettings.kind``): the tab analyses the recording's gyros ("gyro") or its
accelerometer axes ("accelerometer", the ``acc*`` channels in m/s^2, :data:`AllanState.accelerometers`;
offered only when the recording has some). The kind is not part of the analysis request: the
workspace's analysis stays the gyros' (the Fusion tab's terms); the accelerometers' is the tab's own.
Each kind has its display units (:data:`KIND_UNITS`): ``units`` is always one of the kind's
(:meth:`AllanState.set_kind`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from vgyro_gui.core.array.board import Board
from vgyro_gui.core.channel_kinds import ACCELEROMETER, GYRO
from vgyro_gui.core.display_units import RATE_SCALE
from vgyro_gui.core.gridded import SEGMENTS
from vgyro_gui.core.noise.segments import TauRange
from vgyro_gui.io.column_roles import aux_channels
from vgyro_gui.workspace.board_source import board_of_recording
from vgyro_gui.workspace.events import Event
from vgyro_gui.workspace.markers import Marker, markers_of
from vgyro_gui.workspace.selection import AnalysisRequest

#: the fit modes whose terms the tab publishes: slope fits over ranges, or the joint fit
FIT_MODES = ("range", "joint")
#: the rate shown before a recording brings its own, Hz
DEFAULT_RATE_HZ = 100.0
#: every gyro's tau range per term: {gyro: {term: TauRange}}
Regions = dict[str, dict[str, TauRange]]
#: the sensor kinds the tab analyses (``core.channel_kinds`` names) and their display units, the
#: first each kind's default (an accelerometer's deviation in mg reads 0.01 to 1 for a MEMS part)
KIND_UNITS = {GYRO.name: tuple(RATE_SCALE), ACCELEROMETER.name: ("mg", "ug", "m/s^2")}


@dataclass(frozen=True)
class AllanSettings:
    """Every setting of the Allan tab's controls (the session's ``allan`` keys but the fit view's).

    Attributes
    ----------
    taus : tau grid, "octave", "decade" or "log:N" (N points per decade).
    detrend_order : polynomial removed first, ``None`` for none.
    rate_hz : sample rate analysed with, Hz (the recording's when it opens).
    units : display unit of the sigma axis and the drift plot, one of the kind's :data:`KIND_UNITS`
        ("deg/h", "deg/s", "rad/s"; an accelerometer's "mg", "ug", "m/s^2").
    sample_range : ``(t_start, t_stop)`` [s] analysed, ``None`` for the whole record.
    despike : spikes removed as missing samples.
    segment : "all" (every sample) or "static" (the static stretches only, motion left out).
    deviation : the deviation drawn beside the Allan deviation ("adev": none, "mdev", "hdev", "totdev").
    kind : the sensors analysed, "gyro" or "accelerometer" (a key of :data:`KIND_UNITS`).
    temp_compensate : each gyro's thermal model removed first (a recording with a temperature channel).
    """

    taus: str = "octave"
    detrend_order: int | None = None
    rate_hz: float = DEFAULT_RATE_HZ
    units: str = "deg/h"
    sample_range: tuple[float, float] | None = None
    despike: bool = False
    segment: str = "all"
    deviation: str = "adev"
    kind: str = GYRO.name
    temp_compensate: bool = False

    def request(self) -> AnalysisRequest:
        """The analysis these settings ask for."""
        start, stop = (None, None) if self.sample_range is None else self.sample_range
        return AnalysisRequest(
            self.taus,
            self.detrend_order,
            self.rate_hz,
            start,
            stop,
            self.despike,
            self.segment,
            self.temp_compensate,
        )

    def to_session(self) -> dict[str, Any]:
        """The settings as the session's ``allan`` keys (``sample_range`` as ``{t_start_s, t_stop_s}``)."""
        state = asdict(self)
        span = self.sample_range
        state["sample_range"] = None if span is None else {"t_start_s": span[0], "t_stop_s": span[1]}
        return state

    @classmethod
    def from_session(cls, state: Mapping[str, Any]) -> AllanSettings:
        """Settings from a session's ``allan`` object (a key absent in older sessions keeps its
        default; a segment this version lacks is "all"; an unknown kind is "gyro", units not of the
        kind its default)."""
        values = {name: state[name] for name in SETTINGS if name in state}
        span = values.get("sample_range")
        if span is not None:
            values["sample_range"] = (float(span["t_start_s"]), float(span["t_stop_s"]))
        if values.get("segment", "all") not in SEGMENTS:
            values["segment"] = "all"
        kind = values.get("kind", GYRO.name)
        values["kind"] = kind if kind in KIND_UNITS else GYRO.name
        if values.get("units", cls.units) not in KIND_UNITS[values["kind"]]:
            values["units"] = KIND_UNITS[values["kind"]][0]
        return cls(**values)


#: the settings' names, in order: what the session, restore and the widget binding iterate
SETTINGS: tuple[str, ...] = tuple(f.name for f in fields(AllanSettings))


class AllanState:
    """What the Allan tab shows and shares (see the module docstring).

    Attributes
    ----------
    settings : :class:`AllanSettings`.
    fit_mode : a key of :data:`FIT_MODES`: the terms published are the slope fits' or the joint fit's.
    active_gyro : the gyro whose ranges are shown, or None.
    regions : every gyro's tau ranges (:data:`Regions`).
    board : the array board of the recording (a frame description's ``[[imus]]`` or a description
        the user loaded), or None; ``board_source`` says where it came from.
    markers : the recording's operator markers (:mod:`.markers`); ``markers_note`` any problem reading them.
    follow_live : re-analyse the live recording (:class:`~.live_state.LiveState`) as it grows.
    terms_publisher : True once a view (the Allan tab) publishes the terms it shows after each
        analysis; until then the workspace publishes the analysis' seeded terms itself.
    requested : an analysis was asked for with these settings (a session has something to save).
    restored : a session's ``allan`` object, held until the recording it names opens.
    accelerometers : the open recording's accelerometer channels (``acc*``, m/s^2), () for none.

    Events: ``settings_changed(AllanSettings)``, ``board_changed(Board | None)``.
    """

    def __init__(self) -> None:
        self.settings = AllanSettings()
        self.fit_mode = "range"
        self.active_gyro: str | None = None
        self.regions: Regions = {}
        self.board: Board | None = None
        self.board_source = ""
        self.markers: tuple[Marker, ...] = ()
        self.markers_note: str | None = None
        self.follow_live = False
        self.terms_publisher = False
        self.requested = False
        self.restored: dict[str, Any] | None = None
        self.accelerometers: tuple[str, ...] = ()
        self.settings_changed = Event("settings_changed")
        self.board_changed = Event("board_changed")

    def set(self, **changes: Any) -> None:
        """Change settings by name (a name not in :data:`SETTINGS` is a TypeError)."""
        settings = replace(self.settings, **changes)
        if settings != self.settings:
            self.settings = settings
            self.settings_changed.emit(settings)

    def set_kind(self, kind: str) -> None:
        """Analyse ``kind`` ("gyro", or "accelerometer" when the recording has some, else "gyro"),
        its display units kept when they are the kind's, else its default."""
        if kind not in KIND_UNITS:
            raise ValueError(f"unknown sensor kind {kind!r}: use {' or '.join(KIND_UNITS)}")
        if kind == ACCELEROMETER.name and not self.accelerometers:
            kind = GYRO.name
        units = self.settings.units
        self.set(kind=kind, units=units if units in KIND_UNITS[kind] else KIND_UNITS[kind][0])

    def set_fit_view(self, mode: str, active_gyro: str | None, regions: Regions) -> None:
        """The fit panel's mode, gyro shown and ranges (copied)."""
        self.fit_mode, self.active_gyro = mode, active_gyro
        self.regions = {g: dict(r) for g, r in regions.items()}

    def set_board(self, board: Board | None, source: str = "") -> None:
        """The array board to summarise (None: none)."""
        self.board, self.board_source = board, source if board is not None else ""
        self.board_changed.emit(board)

    def clear_recording(self, recording) -> None:
        """A new ``recording`` (None: closed): the whole record at its own rate, its markers, no
        ranges, the board of the frame description it was recorded with (:mod:`.board_source`) or
        none; the grid, detrend, units and choices stay (the kind too, while it has accelerometers)."""
        self.requested = False
        self.accelerometers = () if recording is None else aux_channels(recording.aux, ACCELEROMETER.unit)
        self.active_gyro, self.regions = None, {}
        self.markers, self.markers_note = markers_of(recording) if recording is not None else ((), None)
        rate_hz = self.settings.rate_hz if recording is None else float(recording.rate_hz)
        self.set(rate_hz=rate_hz, sample_range=None)
        self.set_kind(self.settings.kind)
        board, source = board_of_recording(recording) if recording is not None else (None, "")
        if board is not None or self.board is not None:
            self.set_board(board, source)

    def take_restored(self) -> dict[str, Any] | None:
        """The session's settings to apply to the recording opening (once), or None; its settings and
        fit mode are applied here, its ranges are the caller's to apply to the analysis."""
        restored, self.restored = self.restored, None
        if restored is not None:
            self.fit_mode = restored.get("mode", self.fit_mode)
            self.set(**asdict(AllanSettings.from_session(restored)))
            self.set_kind(self.settings.kind)  # a session's accelerometers, if this recording has some
        return restored

    def to_session(self) -> dict[str, Any] | None:
        """The session's ``allan`` object, or None before an analysis was asked for."""
        if not self.requested:
            return None
        return {
            **self.settings.to_session(),
            "mode": self.fit_mode,
            "active_gyro": self.active_gyro,
            "regions": {
                g: {
                    t: {"tau_min": r.tau_min, "tau_max": r.tau_max, "enabled": r.enabled}
                    for t, r in ranges.items()
                }
                for g, ranges in self.regions.items()
            },
        }
