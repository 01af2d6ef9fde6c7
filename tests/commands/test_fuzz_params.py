"""Fuzzing ``vgyro fuse --params`` in process with hostile analysis documents: every run ends in a
result or one ``error:`` line (a DataError), never another exception or a numpy warning."""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math

import numpy as np
import pytest
from fuzzing import FUZZ, hostile_text, run_cli, run_cli_output
from hypothesis import example, given, settings
from hypothesis import strategies as st

from vgyro_gui.cli import main
from vgyro_gui.core.noise.terms import TERMS
from vgyro_gui.io.results import MAX_COEFFICIENT, MIN_ANGLE_RANDOM_WALK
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


#: what a coefficient's value, sigma or upper bound may be replaced with: both sides of every bound
COEFFICIENT_VALUES = st.one_of(
    st.sampled_from(
        [0, 0.0, -0.0, 1e12, 1e12 * (1 + 1e-15), 1e13, 2**62, 10**30, 1e300, 1.7e308, -1, -1e-300]
        + [MIN_ANGLE_RANDOM_WALK, MIN_ANGLE_RANDOM_WALK * 0.999, 1e-300, 5e-324, True, False, None]
        + [math.inf, -math.inf, math.nan, "1.0", [1.0], {"value": 1.0}]
    ),
    st.floats(min_value=1e12, max_value=1.7e308, exclude_min=True),
    st.floats(min_value=-1e308, max_value=0, exclude_max=True),
)


def refused_why(name: str, key: str, value: object) -> str | None:
    """Why the reader must refuse ``value`` as a coefficient's ``key`` (None: it may be accepted)."""
    if value is None:
        return None
    if isinstance(value, float) and not math.isfinite(value):
        return "not JSON"  # json.dumps writes NaN / Infinity, which the JSON reader refuses
    if isinstance(value, bool) or not isinstance(value, int | float):
        return "not a number"
    if not 0 <= value <= MAX_COEFFICIENT:
        return "out of range"
    if name == "angle_random_walk" and key != "sigma" and value < MIN_ANGLE_RANDOM_WALK:
        return "N below the smallest white noise"
    return None


@settings(FUZZ, max_examples=30)
@given(
    index=st.integers(0, 2),
    name=st.sampled_from(TERMS),
    key=st.sampled_from(["value", "sigma", "upper_bound"]),
    value=COEFFICIENT_VALUES,
)
# one case of every kind of bound, always run (each would otherwise come up in a few % of the runs):
@example(index=0, name="bias_instability", key="value", value=1e13)  # beyond 1e12
@example(index=1, name="rate_random_walk", key="sigma", value=-1.0)  # negative
@example(index=2, name="quantization", key="upper_bound", value=True)  # a JSON boolean
@example(index=0, name="rate_ramp", key="value", value=math.nan)  # not finite
@example(index=1, name="angle_random_walk", key="value", value=0.0)  # N = 0
@example(index=2, name="angle_random_walk", key="upper_bound", value=MIN_ANGLE_RANDOM_WALK * 0.999)
@example(index=0, name="rate_random_walk", key="value", value="1.0")  # a string
def test_every_coefficient_outside_its_bounds_is_refused_by_name(
    saved, tmp_path, capsys, index, name, key, value
):
    """One coefficient field set to a value on either side of its bounds: beyond them the run ends in
    an error naming that field (so removing any bound of the reader fails this test), within them
    in a result or an error line."""
    recording, valid = saved
    document = copy.deepcopy(valid)
    document["gyros"][index]["coefficients"][name][key] = value
    params = tmp_path / "params.json"
    params.write_text(json.dumps(document))
    code, err = run_cli_output(["fuse", str(recording), "--params", str(params)], capsys)
    why = refused_why(name, key, value)
    if why is not None:
        assert code == 2, f"{name}.{key} = {value!r} accepted ({why})"
        named = "is not a JSON number" if why == "not JSON" else f"'gyros[{index}].coefficients.{name}.{key}'"
        assert named in err, err
