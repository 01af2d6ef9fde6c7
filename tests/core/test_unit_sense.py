"""core.unit_sense and the loader's note: a file without units whose levels are implausible for
deg/s is told which --units would make them a MEMS gyro's."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.simulation.gyro_array import PAPER_PRESET, GyroNoise, simulate_array
from vgyro_gui.core.unit_sense import MEMS_ARW_DEG_RH, suggested_units, units_note, white_level
from vgyro_gui.io.loader import load_recording

RATE = 100.0


@pytest.fixture(scope="module")
def paper():
    return simulate_array(PAPER_PRESET, 20_000, RATE, seed=3)


def test_the_level_is_the_white_noise_read_at_one_second():
    white = simulate_array([GyroNoise(N=0.5)] * 2, 60_000, RATE, seed=1)
    assert white_level(white, RATE) == pytest.approx([0.5, 0.5], rel=0.1)  # 600 means: 3 sigma
    assert np.isnan(white_level(white[:150], RATE)).all()  # one 1 s mean: nothing to read


def test_rad_s_and_deg_h_read_as_deg_s_are_named_and_deg_s_is_not(paper):
    names = ("g1", "g2", "g3")
    assert units_note(paper, RATE, names, "f.csv") == ""
    rad = units_note(np.radians(paper), RATE, names, "f.csv")
    assert rad.startswith("f.csv: no units declared") and rad.endswith("say --units rad/s")
    assert all(name in rad for name in names) and "0.0" in rad
    per_hour = units_note(paper * 3600, RATE, names, "f.csv")
    assert per_hour.endswith("say --units deg/h") and "rad/s" not in per_hour


def test_a_navigation_grade_level_that_no_unit_explains_gets_no_note():
    fog = simulate_array([GyroNoise(N=0.0001)], 20_000, RATE, seed=2)  # x 57.3 still below any MEMS
    assert white_level(fog, RATE)[0] * 57.3 < MEMS_ARW_DEG_RH[0]
    assert units_note(fog, RATE, ("fog",), "f.csv") == ""


def test_the_loader_notes_it_only_when_nothing_declares_the_units(tmp_path, paper):
    t = np.arange(len(paper)) / RATE
    bare, declared = tmp_path / "bare.csv", tmp_path / "declared.csv"
    table = np.column_stack([t, np.radians(paper)])
    np.savetxt(bare, table, delimiter=",", header="t,g1,g2,g3", comments="")
    np.savetxt(declared, table, delimiter=",", header="# units: rad/s\nt,g1,g2,g3", comments="")
    assert any("--units rad/s" in w for w in load_recording(bare).warnings)
    assert not any("--units" in w for w in load_recording(bare, units="rad/s").warnings)
    assert not any("--units" in w for w in load_recording(declared).warnings)


def test_the_suggested_units_are_read_back_from_the_warnings(paper):
    names = ("g1", "g2", "g3")
    rad = units_note(np.radians(paper), RATE, names, "f.csv")
    per_hour = units_note(paper * 3600, RATE, names, "f.csv")
    assert suggested_units(["f.csv: 2 bad rows skipped", rad]) == ("rad/s",)
    assert suggested_units([per_hour]) == ("deg/h",)
    assert suggested_units([rad + " " + per_hour]) == ("rad/s", "deg/h")  # one gyro each way
    assert suggested_units([units_note(paper, RATE, names, "f.csv")]) == ()
    assert suggested_units(["f.csv: the header says --units rad/s"]) == ()  # not the note
