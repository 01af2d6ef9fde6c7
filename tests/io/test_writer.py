"""Writing whole recordings: CSV, TSV and .npz round trips through the loader."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording


def sample(n: int = 500, gyros: int = 3, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 100.0
    return t, rng.normal(0.0, 0.01, (n, gyros)) + rng.normal(0.0, 1.0, gyros)


@pytest.mark.parametrize("suffix", [".csv", ".tsv", ".npz"])
def test_round_trip(tmp_path, suffix):
    t, gyros = sample()
    host_t = 1000.0 + t + 0.0004
    seq = np.arange(len(t)) + 65000
    path = write_recording(
        tmp_path / f"rec{suffix}",
        t,
        gyros,
        names=["x", "y", "z"],
        comments=["bench 3, 21 C", "two\nlines"],
        rate_hz=100.0,
        host_t=host_t,
        seq=seq,
    )
    recording = load_recording(path)
    exact = suffix == ".npz"
    assert recording.names == ("x", "y", "z")
    assert recording.units == "deg/s" and recording.data_type == "rate" and recording.rate_hz == 100.0
    np.testing.assert_allclose(recording.gyros, gyros, rtol=0 if exact else 1e-11, atol=0)
    np.testing.assert_allclose(recording.t, t, rtol=0, atol=0 if exact else 1e-9)
    np.testing.assert_allclose(recording.host_t, host_t, rtol=0, atol=0 if exact else 1e-6)
    np.testing.assert_array_equal(recording.seq, seq)
    assert recording.gaps == () and recording.warnings == ()
    assert "bench 3, 21 C" in recording.comments and "lines" in recording.comments
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_tsv_uses_tabs_and_csv_commas(tmp_path):
    t, gyros = sample(5, 2)
    assert "t\tgyro1\tgyro2" in write_recording(tmp_path / "a.tsv", t, gyros).read_text()
    assert "t,gyro1,gyro2" in write_recording(tmp_path / "a.csv", t, gyros).read_text()


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_units_and_data_type_are_declared_and_converted_on_reading(tmp_path, suffix):
    rate_hz = 100.0
    _, rates = sample(300, 2, seed=4)
    delta_rad = np.radians(rates) / rate_hz
    path = write_recording(
        tmp_path / f"d{suffix}", None, delta_rad, units="rad/s", data_type="delta-angle", rate_hz=rate_hz
    )
    recording = load_recording(path)
    assert recording.units == "rad/s" and recording.data_type == "delta-angle"
    np.testing.assert_allclose(recording.gyros, rates, rtol=1e-10)
    np.testing.assert_allclose(recording.t, np.arange(300) / rate_hz)
    assert recording.warnings == ()


def test_angle_recording_round_trip_gives_rates(tmp_path):
    _, rates = sample(200, 1, seed=9)
    angle = np.r_[0.0, np.cumsum(rates[:, 0] / 100.0)]
    path = write_recording(tmp_path / "angle.csv", np.arange(201) / 100.0, angle, data_type="angle")
    recording = load_recording(path)
    assert recording.samples == 200 and recording.n_gyros == 1
    np.testing.assert_allclose(recording.gyro(0), rates[:, 0], atol=1e-8)


def test_sidecar_is_written_beside_the_file(tmp_path):
    t, gyros = sample(10, 1)
    write_recording(tmp_path / "s.csv", t, gyros, sidecar={"operator": "kim", "gaps": []})
    expected = {"vgyro_sidecar": 1, "operator": "kim", "gaps": []}
    assert json.loads((tmp_path / "s.csv.json").read_text()) == expected
    assert load_recording(tmp_path / "s.csv").warnings == ()


def test_existing_file_is_replaced(tmp_path):
    t, gyros = sample(10, 1)
    path = tmp_path / "r.csv"
    write_recording(path, t, gyros)
    write_recording(path, t[:4], gyros[:4])
    assert load_recording(path).samples == 4


def test_unknown_extension_and_unwritable_place(tmp_path):
    t, gyros = sample(10, 1)
    with pytest.raises(DataError, match=r"unknown recording format '\.xlsx'"):
        write_recording(tmp_path / "r.xlsx", t, gyros)
    with pytest.raises(DataError, match=r"missing[/\\]r\.csv: cannot write the recording"):
        write_recording(tmp_path / "missing" / "r.csv", t, gyros)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"names": ["a"]}, "1 names for 2 gyro columns"),
        ({"names": ["t", "b"]}, "unusable gyro column name 't'"),
        ({"names": ["a,b", "c"]}, "unusable gyro column name 'a,b'"),
        ({"names": ["a", "a"]}, "names repeat"),
        ({"seq": np.arange(3)}, r"seq has shape \(3,\), expected \(10,\)"),
        ({"host_t": np.full(10, np.nan)}, "host_t holds NaN or infinite values"),
        ({"t": np.zeros(10)}, "t must increase strictly"),
    ],
)
def test_inconsistent_arguments(tmp_path, kwargs, message):
    t, gyros = sample(10, 2)
    arguments = {"t": t, **kwargs}
    with pytest.raises(ValueError, match=message):
        write_recording(tmp_path / "r.csv", gyros=gyros, **arguments)


def test_bad_units_are_refused(tmp_path):
    t, gyros = sample(10, 1)
    with pytest.raises(DataError, match="unknown units 'mph'"):
        write_recording(tmp_path / "r.csv", t, gyros, units="mph")
