"""``vgyro simulate`` end to end: real files written, read back by the project's loader."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.io.loader import load_recording

PROJECT = Path(__file__).resolve().parents[2]
SAMPLE = PROJECT / "resources" / "sample_recording.csv"


def simulate(*argv: str) -> int:
    return main(["simulate", *argv])


TEXT_RTOL = 1e-11  # the writer prints 12 significant digits


@pytest.mark.parametrize(("name", "rtol"), [("sim.csv", TEXT_RTOL), ("sim.npz", 0.0)])
def test_paper_preset_is_written_and_read_back(tmp_path, capsys, name, rtol):
    path = tmp_path / name
    assert (
        simulate("--preset", "paper", "--samples", "2000", "--rate", "100", "--seed", "7", "-o", str(path))
        == 0
    )
    assert "2000 samples x 3 gyros" in capsys.readouterr().out
    rec = load_recording(path)
    assert rec.gyros.shape == (2000, 3) and rec.rate_hz == pytest.approx(100.0)
    np.testing.assert_allclose(rec.t, np.arange(2000) / 100.0, atol=1e-9)
    np.testing.assert_allclose(
        rec.gyros, simulate_array(PAPER_PRESET, 2000, 100.0, seed=7), rtol=rtol, atol=0
    )


def test_comments_give_preset_seed_and_coefficients(tmp_path):
    path = tmp_path / "sim.csv"
    simulate("--samples", "100", "--seed", "7", "-o", str(path))
    comments = load_recording(path).comments
    assert "preset: paper" in comments and "seed: 7" in comments
    gyro_lines = [c.split(": ")[1] for c in comments if c.startswith("gyro")]
    written = [dict(pair.split("=") for pair in line.split()) for line in gyro_lines]
    assert [GyroNoise(**{k: float(v) for k, v in gyro.items()}) for gyro in written] == list(PAPER_PRESET)


def test_without_a_seed_the_written_seed_reproduces_the_file(tmp_path, capsys):
    first, second = tmp_path / "a.csv", tmp_path / "b.csv"
    simulate("--samples", "500", "-o", str(first))
    seed = re.search(r"seed (\d+)", capsys.readouterr().out).group(1)
    assert f"seed: {seed}" in load_recording(first).comments
    simulate("--samples", "500", "--seed", seed, "-o", str(second))
    np.testing.assert_array_equal(load_recording(first).gyros, load_recording(second).gyros)


def test_seconds_and_default_length(tmp_path):
    simulate("--seconds", "2.5", "--rate", "200", "--seed", "1", "-o", str(tmp_path / "a.csv"))
    assert load_recording(tmp_path / "a.csv").samples == 500
    simulate("--rate", "10", "--seed", "1", "-o", str(tmp_path / "b.npz"))  # the paper's 450 s
    assert load_recording(tmp_path / "b.npz").samples == 4500


@pytest.mark.parametrize(("units", "per_deg_s"), [("rad/s", np.pi / 180), ("deg/h", 3600.0)])
def test_units_are_converted_and_declared(tmp_path, units, per_deg_s):
    simulate("--samples", "300", "--seed", "3", "--units", units, "-o", str(tmp_path / "u.csv"))
    simulate("--samples", "300", "--seed", "3", "-o", str(tmp_path / "d.csv"))
    in_units = load_recording(tmp_path / "u.csv", units="deg/s").gyros  # the numbers as written
    np.testing.assert_allclose(in_units, load_recording(tmp_path / "d.csv").gyros * per_deg_s, rtol=TEXT_RTOL)
    rec = load_recording(tmp_path / "u.csv")  # the file says its unit: read back in deg/s
    assert rec.units == units
    np.testing.assert_allclose(rec.gyros, load_recording(tmp_path / "d.csv").gyros, rtol=TEXT_RTOL)


def test_digits_round_the_written_rates(tmp_path):
    path = tmp_path / "r.csv"
    simulate("--samples", "1000", "--seed", "5", "--digits", "6", "-o", str(path))
    rates = simulate_array(PAPER_PRESET, 1000, 100.0, seed=5)
    np.testing.assert_allclose(load_recording(path).gyros, rates, rtol=5e-6, atol=0)
    cells = [line.split(",")[1:] for line in path.read_text().splitlines() if line[:1].isdigit()]
    digits = [len(re.sub(r"e.*|[-.]", "", c).lstrip("0")) for row in cells for c in row]
    assert len(digits) == 3000 and max(digits) <= 6


def test_an_existing_file_is_kept_unless_forced(tmp_path, capsys):
    path = tmp_path / "x.csv"
    path.write_text("precious\n")
    assert simulate("--samples", "10", "-o", str(path)) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "exists" in err and "--force" in err and err.count("\n") == 1
    assert path.read_text() == "precious\n"
    assert simulate("--samples", "10", "--seed", "1", "-o", str(path), "--force") == 0
    assert load_recording(path).samples == 10


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--samples", "0"], "at least one sample"),
        (["--seconds", "-1"], "positive number of seconds"),
        (["--rate", "0"], "positive number of Hz"),
        (["--digits", "0"], "significant digits"),
        (["--seed", "-3"], "seed"),
    ],
)
def test_bad_parameters_are_one_line_errors(tmp_path, capsys, argv, message):
    assert simulate(*argv, "-o", str(tmp_path / "x.csv")) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "x.csv").exists()


def test_unknown_extension_and_unwritable_place_are_clean_errors(tmp_path):
    bad = [(tmp_path / "x.dat", "unknown recording format"), (tmp_path / "no" / "x.csv", "cannot write")]
    for target, message in bad:
        run = subprocess.run(
            [sys.executable, "-m", "vgyro_gui", "simulate", "--samples", "10", "-o", str(target)],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert run.returncode == 2 and run.stderr.startswith("error: ") and message in run.stderr
        assert "Traceback" not in run.stderr and run.stderr.count("\n") == 1


def test_the_bundled_sample_is_what_the_script_makes(tmp_path):
    script = PROJECT / "scripts" / "make_sample_recording.py"
    remade = tmp_path / "sample.csv"
    run = subprocess.run(
        [sys.executable, str(script), str(remade)], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    assert remade.read_bytes() == SAMPLE.read_bytes()
    rec = load_recording(SAMPLE)
    assert rec.gyros.shape == (18_000, 3) and rec.rate_hz == pytest.approx(100.0) and not rec.gaps
    assert SAMPLE.stat().st_size < 1_000_000
