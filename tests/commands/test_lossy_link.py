"""10 s recorded with ``vgyro record`` from ``vgyro serve-sim --corrupt/--drop 0.05`` (real processes,
a real pseudo-terminal): ``vgyro analyze`` uses every sample the link delivered."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.core.fusion.recording_input import fusion_input
from vgyro_gui.io.loader import load_recording


def _record_through(tmp_path, fault: str):
    server = subprocess.Popen(
        [sys.executable, "-m", "vgyro_gui", "serve-sim", "--seed", "3", fault, "0.05"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        port = server.stdout.readline().strip()
        assert port, server.stderr.read()
        out = tmp_path / f"lossy{fault}.csv"
        record = subprocess.run(
            [sys.executable, "-m", "vgyro_gui", "record", "--port", port, "-o", str(out), "--seconds", "10"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert record.returncode == 0, record.stderr
    finally:
        server.send_signal(signal.SIGTERM)
        server.communicate(timeout=30)
    return out


@pytest.mark.parametrize("fault", ["--corrupt", "--drop"])
def test_a_lossy_link_recording_is_analysed_with_all_its_samples(tmp_path, capsys, fault):
    path = _record_through(tmp_path, fault)
    recording = load_recording(path)
    assert 850 < recording.samples < 990 and recording.gaps  # ~5 % of ~1000 frames lost
    assert main(["analyze", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["samples"] == recording.samples  # all of them, not the longest gap-free piece
    quality = doc["data_quality"]
    assert quality["gaps"] == len(recording.gaps) and quality["missing_samples"] == recording.missing
    assert quality["span_samples"] == recording.samples + recording.missing
    # fusion gets them all too, as a NaN grid (fuse() accepting NaN is issue 18's part)
    given = fusion_input(recording)
    assert np.count_nonzero(~np.isnan(given.data).any(axis=1)) == recording.samples
