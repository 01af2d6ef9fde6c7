"""Sessions: what the window showed, saved as JSON (``.vgyro``) and opened again.

A session names its recording (absolute path, and the path relative to the session file, so a folder
moved with both in it still opens), the Allan tab's settings and fit regions, the Fusion tab's
parameters, and the results shown (coefficients, fusion metrics) as a record of what was seen. The
document, version :data:`SESSION_VERSION`::

    {"vgyro_session": 2, "vgyro_version": "...", "saved": "ISO time",
     "recording": {"path": ABSOLUTE, "relative_path": FROM THE SESSION'S FOLDER | null,
                   "units": "deg/s" | "rad/s" | "deg/h" | "deg" | "rad", "data_type": "rate" | "angle" |
                   "delta-angle",
                   "topics": [ROS TOPIC, ...]},   # units, data_type: optional (read as the file declares
                                                   # when absent); topics: a ROS bag's Imu topics read
     "allan": {"taus", "detrend_order", "rate_hz", "units", "sample_range": {"t_start_s", "t_stop_s"} | null,
               "mode", "active_gyro", "regions": {gyro: {term: {"tau_min", "tau_max", "enabled"}}},
               "despike", "deviation": "adev" | "mdev" | "hdev" | "totdev",
               "segment": "all" | "static",
               "kind": "gyro" | "accelerometer"},   # the last four optional (segment: "all", kind:
                                                    # "gyro" when absent; units: mg, ug, m/s^2 with
                                                    # "accelerometer")
     "fusion": {"terms": [{"name", "N_deg_rh", "K_deg_h15", "Q_deg", "sources"}], "correlation": n x n | null,
                "omega_std", "arma_selection", "arma_p", "arma_q", "arma_method", "samples",
                "warmup_percent", "detrend_order", "quantization_in_r", "dynamic",
                "bandwidth_hz": HZ | null,   # optional (sessions before it: the omega step rules)
                "segment": "all" | "static", "bounds": "use" | "leave out"},   # optional: defaults
     "results": {...},
     "comparison": [{"path": ABSOLUTE, "relative_path": ..., "units", "data_type", "topics",
                     "allan": {"taus", "detrend_order", "rate_hz", "units", "sample_range",
                               "despike", "deviation", "segment"}}]}   # optional (the Allan tab's
                                                                        # comparison set, #34)

``vgyro_session`` is the document's version. Version 2 (the workspace's per-tab states serialised:
``workspace.fusion_state.FusionState.to_session``, the Allan tab's settings) has every key above;
version 1 sessions lack the keys marked optional, which were added to it later, and still open (the
tabs take their defaults). :data:`READABLE_VERSIONS` lists what opens.

Times in s, taus in s, rates in Hz, bandwidth_hz in Hz, omega_std in deg/s, terms in customary units
(N deg/h^0.5, K deg/h^1.5, Q deg). :func:`load_session` checks every key the tabs read (type and
presence) and raises :class:`~vgyro_gui.errors.DataError` with a one-line message naming the file and
the problem. No Qt here.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from vgyro_gui import __version__
from vgyro_gui.core.allan.deviation import GRIDS
from vgyro_gui.core.allan.deviations import DEVIATIONS
from vgyro_gui.core.channel_kinds import ACCELERATION_SCALE
from vgyro_gui.core.display_units import DISPLAY_UNITS
from vgyro_gui.core.fusion.arma import METHODS as ARMA_METHODS
from vgyro_gui.core.fusion.options import ARMA_SELECTIONS
from vgyro_gui.core.gridded import SEGMENTS
from vgyro_gui.core.preprocess import ANGLE_UNITS, DATA_TYPES, RATE_UNITS
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import read_json
from vgyro_gui.io.outputs import check_output, write_output
from vgyro_gui.io.readers import MAX_RATE_DEG_S, MAX_TIME, RATE_RANGE_HZ
from vgyro_gui.io.results import MAX_COEFFICIENT
from vgyro_gui.io.rosbag import is_bag

SESSION_VERSION = 2
#: the versions :func:`load_session` opens (version 1: the optional keys may be absent)
READABLE_VERSIONS = (1, 2)
#: keys optional in version 1 that version 2 always writes (dotted paths)
REQUIRED_SINCE_2 = ("allan.despike", "allan.deviation", "fusion.bandwidth_hz")
SESSION_SUFFIX = ".vgyro"
#: the Allan tab's fit modes (``workspace.allan_state.FIT_MODES``: a higher layer, so named again here)
FIT_MODES = ("range", "joint")
#: the longest fit range kept, s (300 years: beyond any recording at the slowest 1e-3 Hz)
MAX_TAU_S = 1e10
#: the highest ARMA order p or q read (as ``vgyro fuse --arma``)
MAX_ARMA_ORDER = 10
#: the most samples a session may ask the fusion to use (a 32-bit count, as the window's controls)
MAX_SAMPLES = 2**31 - 1
#: the highest VG bandwidth read, Hz (the highest sample rate read, :data:`RATE_RANGE_HZ`)
MAX_BANDWIDTH_HZ = RATE_RANGE_HZ[1]
#: the largest omega step read, deg/s (rates beyond 1e6 deg/s are outside physical sense)
MAX_OMEGA_STD = MAX_RATE_DEG_S


class _Invalid(Exception):
    """A key of the document is missing or has the wrong type (``where`` is its dotted path)."""

    def __init__(self, where: str, problem: str) -> None:
        super().__init__(f"key '{where}' {problem}")


Check = Callable[[Any, str], None]


def _describe(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"the string {value[:40]!r}"
    if isinstance(value, (int, float)):
        return f"{value:g}"
    return "a list" if isinstance(value, list) else "an object"


def _value(kind: str, nullable: bool = False) -> Check:
    """A check of a scalar: ``kind`` "string", "integer", "number", "positive" (number > 0) or "bool"."""
    accepts = {
        "string": lambda v: isinstance(v, str),
        "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v),
        "positive": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v < math.inf,
        "bool": lambda v: isinstance(v, bool),
    }[kind]
    wanted = {"positive": "a number > 0", "bool": "true or false", "integer": "an integer"}.get(
        kind, f"a {kind}"
    )

    def check(value: Any, where: str) -> None:
        if not (accepts(value) or (nullable and value is None)):
            raise _Invalid(
                where, f"should be {wanted}{' or null' if nullable else ''}, not {_describe(value)}"
            )

    return check


def _ranged(kind: str, low: float, high: float, nullable: bool = False, low_open: bool = False) -> Check:
    """A check of an "integer" or "number" from ``low`` to ``high`` (above ``low`` when ``low_open``)."""
    positive = kind == "number" and (low > 0 or (low == 0 and low_open))
    scalar = _value("positive" if positive else kind, nullable)

    def check(value: Any, where: str) -> None:
        scalar(value, where)
        if value is None:
            return
        if not ((low < value) if low_open else (low <= value)) or value > high:
            bound = f"above {low:g}" if low_open else f"from {low:g}"
            raise _Invalid(where, f"should be {bound} up to {high:g}, not {_describe(value)}")

    return check


def _one_of(options: tuple[str, ...]) -> Check:
    """A check of a string that must be one of ``options``."""

    def check(value: Any, where: str) -> None:
        if value not in options:
            raise _Invalid(where, f"should be one of {', '.join(options)}, not {_describe(value)}")

    return check


def _tau_grid(value: Any, where: str) -> None:
    """A check of a named tau grid (``octave``, ``decade``, ``all``, ``log`` or ``log:N``)."""
    _value("string")(value, where)
    if value not in GRIDS and re.fullmatch(r"log:[1-9]\d{0,5}", value) is None:
        raise _Invalid(where, f"should be one of {', '.join(GRIDS)} or log:N, not {_describe(value)}")


def _fields(
    spec: Mapping[str, Check], nullable: bool = False, optional: Mapping[str, Check] | None = None
) -> Check:
    """A check of an object holding (at least) the keys of ``spec``, and the keys of ``optional``
    when it has them (keys added in later versions, which older sessions lack)."""

    def check(value: Any, where: str) -> None:
        if nullable and value is None:
            return
        if not isinstance(value, dict):
            raise _Invalid(where, f"should be an object, not {_describe(value)}")
        for key, item in spec.items():
            inner = f"{where}.{key}" if where else key
            if key not in value:
                raise _Invalid(inner, "is missing")
            item(value[key], inner)
        for key, item in (optional or {}).items():
            if key in value:
                item(value[key], f"{where}.{key}" if where else key)

    return check


def _each(item: Check, nullable: bool = False) -> Check:
    """A check of a list whose elements pass ``item``."""

    def check(value: Any, where: str) -> None:
        if nullable and value is None:
            return
        if not isinstance(value, list):
            raise _Invalid(where, f"should be a list, not {_describe(value)}")
        for k, element in enumerate(value):
            item(element, f"{where}[{k}]")

    return check


def _keyed(item: Check) -> Check:
    """A check of an object of any keys whose values pass ``item``."""

    def check(value: Any, where: str) -> None:
        if not isinstance(value, dict):
            raise _Invalid(where, f"should be an object, not {_describe(value)}")
        for key, element in value.items():
            item(element, f"{where}.{key}")

    return check


_TAU_RANGE = _fields(
    {
        "tau_min": _ranged("number", 0.0, MAX_TAU_S, low_open=True),
        "tau_max": _ranged("number", 0.0, MAX_TAU_S, low_open=True),
        "enabled": _value("bool"),
    }
)
_DETREND = _ranged("integer", 0, 5, nullable=True)
_TIME = _ranged("number", -MAX_TIME, MAX_TIME)
#: the Allan tab's settings (``workspace.allan_state.AllanSettings``): the primary's and each
#: comparison member's
_ALLAN_SETTINGS = {
    "taus": _tau_grid,
    "detrend_order": _DETREND,
    "rate_hz": _ranged("number", *RATE_RANGE_HZ),
    "units": _one_of(DISPLAY_UNITS + tuple(ACCELERATION_SCALE)),  # a gyro's or an accelerometer's
    "sample_range": _fields({"t_start_s": _TIME, "t_stop_s": _TIME}, nullable=True),
}
_ALLAN_OPTIONAL = {
    "despike": _value("bool"),
    "deviation": _one_of(DEVIATIONS),
    "segment": _one_of(SEGMENTS),
    "kind": _value("string"),  # an unknown kind reads as "gyro" (workspace.allan_state)
    "temp_compensate": _value("bool"),  # since the temperature issue (#26)
}
_ALLAN = _fields(
    {
        **_ALLAN_SETTINGS,
        "mode": _one_of(FIT_MODES),
        "active_gyro": _value("string", nullable=True),
        "regions": _keyed(_keyed(_TAU_RANGE)),
    },
    optional=_ALLAN_OPTIONAL,
)
#: how a recording was read: its units and data type (absent: as the file declares), a bag's topics
_READ_AS = {
    "units": _one_of(RATE_UNITS + ANGLE_UNITS),
    "data_type": _one_of(DATA_TYPES),
    "topics": _each(_value("string")),
    "skip_bad_rows": _value("bool"),  # opened with its bad rows skipped (#33): read so again
}
#: one recording of the Allan tab's comparison (``workspace.comparison``)
_MEMBER = _fields(
    {
        "path": _value("string"),
        "relative_path": _value("string", nullable=True),
        "allan": _fields(_ALLAN_SETTINGS, optional=_ALLAN_OPTIONAL),
    },
    optional=_READ_AS,
)
_COEFFICIENT = _ranged("number", 0.0, MAX_COEFFICIENT)
_GYRO_TERMS = _fields(
    {
        "name": _value("string"),
        "N_deg_rh": _COEFFICIENT,
        "K_deg_h15": _COEFFICIENT,
        "Q_deg": _ranged("number", 0.0, MAX_COEFFICIENT, nullable=True),
        "sources": _keyed(_value("string")),
    }
)
_FUSION = _fields(
    {
        "terms": _each(_GYRO_TERMS),
        "correlation": _each(_each(_ranged("number", -1.0, 1.0)), nullable=True),
        "omega_std": _ranged("number", 0.0, MAX_OMEGA_STD, nullable=True, low_open=True),
        "arma_selection": _one_of(ARMA_SELECTIONS),
        "arma_p": _ranged("integer", 0, MAX_ARMA_ORDER),
        "arma_q": _ranged("integer", 0, MAX_ARMA_ORDER),
        "arma_method": _one_of(ARMA_METHODS),
        "samples": _ranged("integer", 0, MAX_SAMPLES, nullable=True),
        "warmup_percent": _ranged("integer", 0, 89),
        "detrend_order": _DETREND,
        "quantization_in_r": _value("bool"),
        "dynamic": _value("bool"),
    },
    optional={
        "bandwidth_hz": _ranged("number", 0.0, MAX_BANDWIDTH_HZ, nullable=True, low_open=True),
        # since the motion issue (#27) and the bounds on screen (#33): older sessions get the defaults
        "segment": _one_of(("all", "static")),
        "bounds": _one_of(("use", "leave out")),
        "temp_compensate": _value("bool"),  # since the temperature issue (#26)
    },
)


def _has_keys(document: Mapping[str, Any], paths: tuple[str, ...]) -> None:
    """Each dotted path of ``paths`` is in ``document`` (its type was checked with the schema)."""
    for path in paths:
        section, key = path.split(".")
        if key not in document[section]:
            raise _Invalid(path, "is missing")


def _consistent(document: Mapping[str, Any]) -> None:
    """Checks across keys: a square correlation table, ranges in order."""
    fusion, allan = document["fusion"], document["allan"]
    rho = fusion["correlation"]
    if rho is not None:
        size = len(rho)
        if any(len(row) != size for row in rho):
            lengths = ", ".join(str(len(row)) for row in rho[:10])
            raise _Invalid(
                "fusion.correlation", f"should be {size} x {size} (one row per gyro), not rows of {lengths}"
            )
    spans = [("allan", allan)] + [
        (f"comparison[{k}].allan", m["allan"]) for k, m in enumerate(document.get("comparison", ()))
    ]
    for where, settings in spans:
        span = settings["sample_range"]
        if span is not None and not span["t_start_s"] < span["t_stop_s"]:
            raise _Invalid(f"{where}.sample_range", "should start before it stops")
    for gyro, ranges in allan["regions"].items():
        for term, tau in ranges.items():
            if not tau["tau_min"] < tau["tau_max"]:
                raise _Invalid(f"allan.regions.{gyro}.{term}", "should have tau_min below tau_max")


_DOCUMENT = _fields(
    {
        "recording": _fields(
            {"path": _value("string"), "relative_path": _value("string", nullable=True)}, optional=_READ_AS
        ),
        "allan": _ALLAN,
        "fusion": _FUSION,
        "results": _fields({}),
    },
    optional={"comparison": _each(_MEMBER)},  # since the comparison (#34): older sessions have none
)


def _jsonable(value: Any) -> Any:
    """``value`` with tuples as lists, NumPy scalars and arrays as Python numbers, NaN and inf as None."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if hasattr(value, "tolist"):  # NumPy arrays and scalars, without importing NumPy here
        return _jsonable(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def relative_recording_path(recording: Path, session: Path) -> str | None:
    """``recording`` relative to ``session``'s folder (POSIX separators), or None (another drive)."""
    try:
        return Path(os.path.relpath(recording.resolve(), session.resolve().parent)).as_posix()
    except ValueError:
        return None


def save_session(path: str | os.PathLike[str], state: Mapping[str, Any]) -> Path:
    """Write ``state`` (the keys of the module's document except the version, the time and the
    relative path, which are added here) to ``path``, atomically (a temporary file renamed).

    Returns the path written. Raises DataError if the state lacks a key :func:`load_session` needs
    (so whatever is saved opens again) or the file cannot be written.
    """
    target = Path(path)
    recording = Path(state["recording"]["path"]).resolve()
    members = tuple(Path(m["path"]).resolve() for m in state.get("comparison", ()))
    document = {
        "vgyro_session": SESSION_VERSION,
        "vgyro_version": __version__,
        "saved": datetime.now(UTC).isoformat(timespec="seconds"),
        **_jsonable(state),
    }
    document["recording"] = _located(document["recording"], target)
    if "comparison" in document:
        document["comparison"] = [_located(m, target) for m in document["comparison"]]
    try:
        _DOCUMENT(document, "")
        _has_keys(document, REQUIRED_SINCE_2)
    except _Invalid as exc:
        raise DataError(f"{target}: cannot save the session: {exc}") from None
    text = json.dumps(document, indent=1, allow_nan=False) + "\n"
    check_output(target, force=True, inputs=(recording, *members), option="session file")
    return write_output(target, lambda stream: stream.write(text), what="session")


def _located(recording: Mapping[str, Any], session: Path) -> dict[str, Any]:
    """A ``recording`` object (or a comparison member) with its absolute path and its path from the
    ``session`` file's folder."""
    path = Path(str(recording["path"])).resolve()
    return {**recording, "path": str(path), "relative_path": relative_recording_path(path, session)}


def load_session(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and check a session file; the result has the module's document keys.

    ``result["recording"]["resolved_path"]`` is the recording found: the relative path from the
    session's folder when that file exists (a folder moved as a whole), else the absolute path.
    ``result["comparison"]`` is the list of comparison members ([] for a session without one), each
    with its ``resolved_path`` found the same way, or None and a ``problem`` line when it is missing
    (the session still opens).

    Raises
    ------
    DataError
        One line naming the file and the problem: unreadable, not JSON (with line and column), not a
        session, a version this program does not read, a missing key or a wrong type (with the key's
        dotted path), or a recording found at neither path (both are named).
    """
    source = Path(path)
    document = read_json(source, "vgyro session")
    if not isinstance(document, dict) or "vgyro_session" not in document:
        raise DataError(f"{source}: not a vgyro session (no 'vgyro_session' key at the top)")
    version = document["vgyro_session"]
    if version not in READABLE_VERSIONS or isinstance(version, bool):
        readable = ", ".join(str(v) for v in READABLE_VERSIONS)
        raise DataError(
            f"{source}: session version {_describe(version)} is not readable by vgyro {__version__} "
            f"(it reads versions {readable})"
        )
    try:
        _DOCUMENT(document, "")
        if version >= 2:
            _has_keys(document, REQUIRED_SINCE_2)
        _consistent(document)
    except _Invalid as exc:
        raise DataError(f"{source}: {exc}") from None
    document["recording"]["resolved_path"] = str(_find_recording(source, document["recording"]))
    for member in document.setdefault("comparison", []):
        try:
            member["resolved_path"] = str(_find_recording(source, member))
        except DataError as exc:  # the session opens; the window says which recording is missing
            member["resolved_path"], member["problem"] = None, str(exc)
    return document


def _is_recording(path: Path) -> bool:
    """Whether ``path`` is there to be read: a file, or a ROS 2 bag's folder."""
    return path.is_file() or (path.is_dir() and is_bag(path))


def _find_recording(session: Path, recording: Mapping[str, str | None]) -> Path:
    tried = []
    relative = recording["relative_path"]
    if relative is not None:
        candidate = (session.resolve().parent / relative).resolve()
        tried.append(str(candidate))
        if _is_recording(candidate):
            return candidate
    absolute = Path(str(recording["path"]))
    if str(absolute) not in tried:
        tried.append(str(absolute))
    if _is_recording(absolute):
        return absolute
    raise DataError(f"{session}: the recording it names is missing: tried {' and '.join(tried)}")
