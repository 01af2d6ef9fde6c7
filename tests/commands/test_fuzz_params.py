"""Fuzzing ``vgyro fuse --params`` in process with hostile analysis documents: every run ends in a
result or one ``error:`` line (a DataError), never another exception or a numpy warning."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest
from fuzzing import FUZZ, hostile_text, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from vgyro_gui.cli import main
from vgyro_gui.io.writer import write_recording

ROWS = 300


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A small recording and the document of its own ``vgyro analyze --json`` (the one mutated)."""
    folder = tmp_path_factory.mktemp("params")
    rng = np.random.default_rng(5)
    path = write_recording(folder / "rec.csv", np.arange(ROWS) / 100.0, rng.standard_normal((ROWS, 3)) * 0.1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["analyze", str(path), "--json"]) == 0
    return path, json.loads(out.getvalue())


@settings(FUZZ, max_examples=20)
@given(data=st.data())
def test_fuse_with_hostile_params_ends_in_a_result_or_one_error_line(saved, tmp_path, capsys, data):
    recording, valid = saved
    params = tmp_path / "params.json"
    params.write_bytes(data.draw(hostile_text(valid)))
    run_cli(["fuse", str(recording), "--params", str(params)], capsys)
