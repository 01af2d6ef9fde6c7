"""Frame descriptions: reading them, every malformed one a DataError naming the file and the key, the
built-in formats re-expressed as descriptions, and ASCII descriptions with channels and clocks."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vgyro_gui.acquisition.frame_spec import load_frame_spec, parse_frame_spec, shipped_descriptions
from vgyro_gui.acquisition.protocol import (
    AsciiFormat,
    BinaryFormat,
    Frame,
    SpecFormat,
    builtin_description,
    format_from_spec,
    make_parser,
)
from vgyro_gui.errors import DataError

GOOD = """
name = "test board"
header = "A5 5A"
[[fields]]
name = "n"
type = "uint16"
role = "seq"
[[fields]]
name = "gx"
type = "int16"
role = "gyro"
scale = "1/131"
[[fields]]
name = "crc"
type = "uint16"
role = "checksum"
algorithm = "crc-16/ccitt-false"
"""


def write(tmp_path, text: str, name: str = "board.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_good_description_and_its_json_twin_read_the_same(tmp_path):
    toml_spec = load_frame_spec(write(tmp_path, GOOD))
    import tomllib

    json_path = write(tmp_path, json.dumps(tomllib.loads(GOOD)), "board.json")
    assert load_frame_spec(json_path).fields == toml_spec.fields
    assert toml_spec.size == 2 + 2 + 2 + 2 and toml_spec.checksum.first == 0 and toml_spec.checksum.last == 5
    fmt = SpecFormat(toml_spec)
    (got,) = make_parser(fmt).feed(b"\x00" + fmt.encode(Frame(9, (0.5,))))
    assert got.seq == 9 and got.rates == (round(0.5 * 131) * (1 / 131),)


MALFORMED = [
    ("name = 'x'\n[[fields]]\nname = 'g'\ntype = 'int16'\nrole = 'gyro'\n", "header"),
    (GOOD.replace('type = "int16"', 'type = "int24"'), "fields[1].type"),
    (GOOD.replace('role = "gyro"\nscale = "1/131"', 'role = "ignore"'), "fields: no field has role"),
    (GOOD.replace('algorithm = "crc-16/ccitt-false"', 'algorithm = "crc-16/ccitt-false"\nover = [0, 40]'),
     "fields[2].over"),
    (GOOD.replace('algorithm = "crc-16/ccitt-false"', 'algorithm = "crc-16/ccitt-false"\nover = [0, 7]'),
     "fields[2].over: bytes 0..7 include the checksum"),
    (GOOD.replace('algorithm = "crc-16/ccitt-false"', 'algorithm = "crc-32"'), "fields[2].type"),
    (GOOD.replace('algorithm = "crc-16/ccitt-false"', 'algorithm = "md5"'), "fields[2].algorithm"),
    (GOOD.replace('scale = "1/131"', 'scale = "1/0"'), "fields[1].scale"),
    (GOOD.replace('scale = "1/131"', 'scale = "fast"'), "fields[1].scale"),
    (GOOD.replace('name = "gx"', 'name = "n"'), "fields[1].name: 'n' names two fields"),
    (GOOD.replace('name = "gx"', 'name = "acc_x"'), "fields[1].name"),
    (GOOD.replace('name = "test board"', 'name = "x"\nsize = 6'), "fields[2]: 'crc' ends at byte 8"),
    (GOOD.replace('role = "seq"', 'role = "seq"\nwrap = 70000'), "fields[0].wrap"),
    (GOOD.replace('type = "uint16"\nrole = "seq"', 'type = "float32"\nrole = "seq"'), "fields[0].type"),
    (GOOD.replace('name = "test board"', 'name = "x"\nkind = "morse"'), "kind"),
    (GOOD.replace('name = "test board"', 'name = "x"\nrate = 100'), "rate: unknown key"),
    (GOOD.replace('scale = "1/131"', 'scale = 1\nunits = "rpm"'), "fields[1].units"),
    (GOOD.replace('scale = "1/131"', 'scale = 1\ntick_hz = 5'), "fields[1].tick_hz: not a key"),
    (GOOD.replace('header = "A5 5A"', 'header = "zz"'), "header"),
    ("[[fields]]\nrepeat = 0\nfields = []\n", "fields[0].repeat"),
    ("kind = 'ascii'\nheader = 'AA'\n[[fields]]\nname = 'g'\nrole = 'gyro'\n", "header: a binary key"),
    ("kind = 'ascii'\n[[fields]]\nname = 'g'\ntype = 'int16'\nrole = 'gyro'\n", "fields[0].type"),
    ("kind = 'ascii'\ndelimiter = '.'\n[[fields]]\nname = 'g'\nrole = 'gyro'\n", "delimiter"),
    ("fields = 3\n", "fields"),
    ("this is not = = toml", "not a valid toml"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "key"), MALFORMED)
def test_a_malformed_description_is_a_data_error_naming_the_file_and_the_key(tmp_path, text, key):
    path = write(tmp_path, text)
    with pytest.raises(DataError) as info:
        format_from_spec(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and key.lower() in message.lower(), message
    assert "\n" not in message


def test_unreadable_and_json_errors_name_the_file(tmp_path):
    with pytest.raises(DataError, match="missing.toml: no such file"):
        load_frame_spec(tmp_path / "missing.toml")
    with pytest.raises(DataError, match=r"bad.json line 1 column 2: not JSON"):
        load_frame_spec(write(tmp_path, "{", "bad.json"))
    with pytest.raises(DataError, match=r"list.json: a frame description is a table"):
        load_frame_spec(write(tmp_path, "[]", "list.json"))


def test_the_shipped_descriptions_all_load():
    paths = shipped_descriptions()
    assert "mimu4444.toml" in [p.name for p in paths]
    for path in paths:
        assert SpecFormat.from_file(path).n_gyros >= 1


BUILT_IN = [
    AsciiFormat(),
    AsciiFormat(checksum=True),
    AsciiFormat(device_time=True, time_units="ms", units="rad/s"),
    AsciiFormat(columns=("seq", None, "g1", "g2", "g3"), delimiter=";"),
    BinaryFormat(),
    BinaryFormat(encoding="int16", scale=0.001),
    BinaryFormat(n_gyros=5, encoding="int32", scale=1e-4),
]
rates = st.floats(-500.0, 500.0, allow_nan=False, allow_subnormal=False)
stream_items = st.lists(
    st.tuples(st.binary(max_size=30), st.integers(0, 65535), st.lists(rates, min_size=5, max_size=5),
              st.floats(0, 1e5, allow_nan=False), st.booleans()),
    max_size=25,
)  # fmt: skip


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(BUILT_IN), stream_items, st.lists(st.integers(0, 10**5), max_size=10))
def test_each_built_in_format_as_a_description_reads_the_same_frames_and_counters(fmt, items, cuts):
    """Junk between frames, some frames cut short: the same frames and counters from both."""
    described = SpecFormat(parse_frame_spec(builtin_description(fmt), "<built-in>"))
    assert described.n_gyros == fmt.n_gyros
    stream = b""
    for junk, seq, values, t, cut in items:
        data = fmt.encode(Frame(seq, tuple(values[: fmt.n_gyros]), t))
        stream += junk + (data[: len(data) // 2] if cut else data)
    ours, theirs = make_parser(described), make_parser(fmt)
    points = sorted({c % (len(stream) + 1) for c in cuts})
    for a, b in zip([0, *points], [*points, len(stream)]):
        assert ours.feed(stream[a:b]) == theirs.feed(stream[a:b])
    assert ours.stats == theirs.stats and ours.pending == theirs.pending


def test_an_ascii_description_with_channels_scales_and_a_wrapping_millis_clock():
    mapping = {
        "kind": "ascii", "delimiter": ";", "checksum": "*hh",
        "fields": [
            {"name": "ms", "role": "time", "tick_hz": 1000, "wrap": 65536},
            {"name": "n", "role": "seq", "wrap": 1000},
            {"name": "yaw", "role": "gyro", "scale": "1/100"},
            {"name": "die", "role": "temp", "scale": 0.5, "offset": 20},
            {"role": "ignore"},
            {"name": "x", "role": "mag", "units": "gauss"},
        ],
    }  # fmt: skip
    fmt = SpecFormat(parse_frame_spec(mapping, "<test>"))
    assert fmt.gyro_names == ("yaw",) and fmt.aux_names == ("temp_die", "mag_x") and fmt.seq_modulus == 1000
    lines = b""
    for n, ms in ((998, 65000), (999, 65500), (0, 464)):  # the millis clock wraps at 65536
        body = b"%d;%d;150;10;7;0.25" % (ms, n)
        lines += body + b"*%02X\r\n" % __import__("functools").reduce(int.__xor__, body, 0)
    frames = make_parser(fmt).feed(lines)
    assert [f.seq for f in frames] == [998, 999, 0]
    assert [round(f.device_t, 6) for f in frames] == [65.0, 65.5, 66.0]
    assert frames[0].rates == (1.5,) and frames[0].aux == (25.0, 25.0)
    again = make_parser(fmt).feed(fmt.encode(frames[0]))
    assert again[0].rates == frames[0].rates and again[0].aux == frames[0].aux
