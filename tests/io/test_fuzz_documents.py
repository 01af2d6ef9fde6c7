"""Fuzzing the readers of frame descriptions (TOML and JSON), sessions and analysis results: every
document is read or refused with one DataError line naming the file, never a traceback or a hang;
the sizes, nesting and repeat counts reach past every limit (:mod:`vgyro_gui.io.files`,
:data:`vgyro_gui.acquisition.frame_spec.MAX_FIELDS`)."""

from __future__ import annotations

import json

from fuzzing import FUZZ, ODD_NUMBERS, fuzz_settings, hostile_text, tallied
from hypothesis import given
from hypothesis import strategies as st

from vgyro_gui.acquisition.frame_spec import load_frame_spec
from vgyro_gui.errors import DataError
from vgyro_gui.io.results import read_analysis
from vgyro_gui.io.session import load_session

FUZZ_DOCS = fuzz_settings(40)

VALID_JSON = {
    "name": "board",
    "header": "A5 5A",
    "rate_hz": 100,
    "fields": [
        {"name": "seq", "role": "seq", "type": "uint16"},
        {"repeat": 3, "fields": [{"name": "g{i}", "role": "gyro", "type": "int16", "scale": "1/131"}]},
        {"name": "temp", "role": "temp", "type": "int16", "scale": 0.01},
    ],
}

values = st.one_of(
    st.sampled_from(ODD_NUMBERS), st.sampled_from(['"x"', '"uint8"', '"1/0"', "[]", "{}", "nan"])
)


@st.composite
def toml_descriptions(draw) -> str:
    """A binary or ASCII TOML description with odd counts, wraps, types, nested repeats or brackets."""
    kind = draw(st.sampled_from(["binary", "ascii"]))
    lines = [f'kind = "{kind}"'] + (['header = "A5 5A"'] if kind == "binary" else [])
    wrap = draw(st.sampled_from([None, 0, 1, 2, 3, 255, 2**16, 2**64, -1, 1.5]))
    typed = kind == "binary"
    lines += ["[[fields]]", 'name = "s"', 'role = "seq"'] + (['type = "uint8"'] if typed else [])
    if wrap is not None:
        lines.append(f"wrap = {wrap}")
    depth = draw(st.integers(0, 4))
    prefix = "fields"
    for _ in range(depth):
        lines += [f"[[{prefix}]]", f"repeat = {draw(st.sampled_from([1, 2, 1000, 1024, 10**9, 0, -3]))}"]
        prefix += ".fields"
    lines += [f"[[{prefix}]]", 'name = "g{i}"', 'role = "gyro"'] + (['type = "int16"'] if typed else [])
    key = draw(st.sampled_from(["scale", "offset", "units", "tick_hz", "byte_order", "nonsense"]))
    lines.append(f"{key} = {draw(values)}")
    if draw(st.booleans()):
        nest = draw(st.sampled_from([10, 70, 5000]))
        lines.insert(1, "deep = " + "[" * nest + "]" * nest)
    return "\n".join(lines) + "\n"


def outcome(reader, path) -> None:
    """``reader(path)`` returns, or raises one DataError line naming ``path``; tallied."""
    try:
        with tallied():
            reader(path)
    except DataError as exc:
        assert "\n" not in str(exc) and str(exc).startswith(str(path)), str(exc)


@FUZZ_DOCS
@given(text=toml_descriptions())
def test_toml_descriptions_read_or_refused_in_one_line(tmp_path, text):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    outcome(load_frame_spec, path)


@FUZZ  # 20: a third of them parse 100,000 brackets
@given(data=hostile_text(VALID_JSON))
def test_json_descriptions_read_or_refused_in_one_line(tmp_path, data):
    path = tmp_path / "spec.json"
    path.write_bytes(data)
    outcome(load_frame_spec, path)


ANALYSIS = {
    "file": "rec.csv",
    "rate_hz": 100.0,
    "samples": 1000,
    "gyros": [
        {"name": "gyro1", "coefficients": {"N": {"value": 0.1, "lo": 0.09, "hi": 0.11, "unit": "deg/h^0.5"}}}
    ],
}
SESSION = {"vgyro_session": 1, "recording": {"path": "rec.csv"}, "allan": {"taus": "octave"}, "fusion": {}}


@FUZZ_DOCS
@given(
    data=st.one_of(hostile_text(ANALYSIS), hostile_text(SESSION)),
    reader=st.sampled_from([read_analysis, load_session]),
)
def test_results_and_sessions_read_or_refused_in_one_line(tmp_path, data, reader):
    path = tmp_path / "doc.json"
    path.write_bytes(data)
    outcome(reader, path)


def test_the_valid_documents_are_valid(tmp_path):
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(VALID_JSON))
    assert [f.name for f in load_frame_spec(path).gyros] == ["g1", "g2", "g3"]
