"""Accelerometers of real IMUs, read in g by the loader: the velocity random walk lies on the Allan
curve's own -1/2 line. The MIMU4444 of ../shared/realdata (24 MPU-9150 axes, MIT licence, (c) 2021
Hakan Carlsson) and, when fetched, an ADIS16405 of SMAC-Group/imudata (3 axes)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import allantools
import numpy as np
import pytest
import yaml
from mimu4444 import MIMU_DIR, static_segments
from mimu_decode import DATA, independent_decode

from vgyro_gui.cli import main
from vgyro_gui.core.analysis import analyze_channels
from vgyro_gui.core.channel_kinds import ACCELEROMETER, STANDARD_GRAVITY
from vgyro_gui.io.loader import load_recording
from vgyro_gui.io.writer import write_recording

#: taus checked: where the joint model gives the velocity random walk at least this share of its
#: Allan variance (with its tones, without the filter tail), among the taus it was fitted on
VRW_SHARE = 0.9


def _on_minus_half_line(result) -> np.ndarray:
    """|z| of each checked tau: the curve's distance from the line N / (60 sqrt(tau)) (N the joint
    fit's VRW, m/s/h^0.5) in units of its 68 % interval (widened by the fit's sigma scale when the fit
    is rejected), less the share the other terms may add (1/sqrt(share) - 1)."""
    z = []
    for g in result.gyros:
        j, a = g.joint, g.allan
        contributions = j.contributions(a.tau)
        vrw = contributions["angle_random_walk"] ** 2
        others = [*contributions.values(), *j.tone_contributions(a.tau)]  # a tone is in the model too
        share = vrw / sum(c**2 for c in others)
        n = ACCELEROMETER.coefficients(j.terms)["velocity_random_walk"].value
        for k in np.flatnonzero(np.isin(a.tau, j.tau) & (share >= VRW_SHARE)):
            line = n / 60 / np.sqrt(a.tau[k])
            assert line == pytest.approx(np.sqrt(vrw[k]), rel=1e-9)  # N is the model's -1/2 term
            sigma = (a.hi[k] - a.adev[k] if line > a.adev[k] else a.adev[k] - a.lo[k]) * j.scale
            slack = (1 / np.sqrt(share[k]) - 1) * line
            z.append(max(0.0, abs(a.adev[k] - line) - slack) / sigma)
    return np.array(z)


def _check_line(z: np.ndarray) -> None:
    """Within 1 sigma at least 50 % (68 % expected), within 3 sigma at least 97 % (99.7 %)."""
    assert z.size >= 3
    assert np.mean(z <= 1) >= 0.5 and np.mean(z <= 3) >= 0.97, np.round(z, 2)


@pytest.mark.skipif(not DATA.exists(), reason=f"the MIMU4444 recording is not in {MIMU_DIR}")
def test_mimu4444_velocity_random_walk_on_its_own_minus_half_line(tmp_path):
    """The 24 accelerometers (1/2048 g per count) over the longest static stretch (26 s at 62.5 Hz),
    written as a CSV in g."""
    decoded = independent_decode(DATA.read_bytes())
    first, last = max(static_segments(), key=lambda s: s[1] - s[0])
    rows = slice(first, last + 1)
    acc = [f"acc{i // 3 + 1}_{'xyz'[i % 3]}" for i in range(24)]
    names = [f"gyro{i}" for i in range(1, 25)] + [f"{n} [g]" for n in acc]
    path = tmp_path / "static.csv"
    data = np.hstack([decoded["gyro"][rows], decoded["acc"][rows] / STANDARD_GRAVITY])
    write_recording(path, np.arange(data.shape[0]) / 62.5, data, names=names)
    recording = load_recording(path)
    np.testing.assert_allclose(recording.aux["acc1_x"], decoded["acc"][rows, 0], rtol=1e-6)
    result = analyze_channels(recording, acc)
    _check_line(_on_minus_half_line(result))
    for g in result.gyros[:3]:  # the Allan deviation in m/s^2, as allantools computes it
        _, adev, _, _ = allantools.oadev(recording.aux[g.name], rate=62.5, data_type="freq", taus=g.allan.tau)
        np.testing.assert_allclose(g.allan.adev, adev, rtol=1e-9)
    vrw = {g.name: ACCELEROMETER.coefficients(g.joint.terms)["velocity_random_walk"] for g in result.gyros}
    # the MPU-9150 datasheet's 400 ug/sqrt(Hz) is 0.235 m/s/h^0.5: every identified axis within a
    # factor 2 of it; acc4_x's curve rises from 16 to 32 ms (a disturbance the -1/2 line cannot
    # follow): its fit is rejected and says so, its VRW left as a bound
    found = {name: c.value for name, c in vrw.items() if c.identified}
    assert len(found) >= 22 and all(0.12 < v < 0.47 for v in found.values()), vrw
    for name in set(vrw) - set(found):
        assert any(note.startswith(f"{name}: poor fit") for note in result.notes)


ADIS_REPO = Path("/work/.mirror/SMAC-Group+imudata/repo")


@pytest.fixture(scope="module")
def adis(tmp_path_factory) -> Path:
    """The first 20 minutes of SMAC-Group/imudata's adis_16405_imu1 (University of Calgary; CC BY-NC-SA 4.0,
    (c) 2018 S. Guerrier, R. Molinari: read from the fetched mirror, never copied into the project):
    gyros in deg/s, accelerometers in g, 100 Hz."""
    rdata = pytest.importorskip("rdata")
    if not ADIS_REPO.exists():
        pytest.skip("SMAC-Group/imudata is not fetched (the fetch tool puts it in /work/.mirror)")
    blob = subprocess.run(
        ["git", f"--git-dir={ADIS_REPO}", "show", "HEAD:data/adis_16405_imu1.rda"],
        capture_output=True,
        check=True,
    ).stdout
    folder = tmp_path_factory.mktemp("adis")
    rda = folder / "adis.rda"
    rda.write_bytes(blob)
    with pytest.warns(UserWarning):  # rdata has no constructor for R's "imu" class: a plain matrix
        (table,) = rdata.conversion.convert(rdata.parser.parse_file(rda)).values()
    data = np.asarray(table)[:120_000]
    path = folder / "adis.csv"
    names = ["gyro_x", "gyro_y", "gyro_z", "acc_x [g]", "acc_y [g]", "acc_z [g]"]
    write_recording(path, np.arange(len(data)) / 100.0, data, names=names)
    return path


def test_adis16405_velocity_random_walk_on_its_line_and_in_kalibr(adis, tmp_path, capsys):
    """acc_z carries two tones (0.565 Hz, a line; 10.8 Hz, a 1.3 Hz wide hump): with their amplitudes
    weighed by the spectrum's measurement, the hump's column no longer buys N 3 % above the curve."""
    result = analyze_channels(load_recording(adis), ("acc_x", "acc_y", "acc_z"))
    _check_line(_on_minus_half_line(result))
    imu = tmp_path / "imu.yaml"
    assert main(["analyze", str(adis), "--kalibr", str(imu)]) == 0
    capsys.readouterr()
    kalibr = yaml.safe_load(imu.read_text())  # as Kalibr's ImuParameters reads it
    vrw = max(ACCELEROMETER.coefficients(g.joint.terms)["velocity_random_walk"].value for g in result.gyros)
    assert kalibr["accelerometer_noise_density"] == pytest.approx(vrw / 60, rel=1e-9)
