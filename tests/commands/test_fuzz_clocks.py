"""Fuzzing hostile clocks and shapes through ``vgyro analyze`` and ``vgyro fuse`` in process: time
columns that jump (a clock synced to the Unix epoch mid-file, 2e6 s, backwards), sequence counters
that jump by up to 2^62, and files wider than the gyro limit. Each run ends in a result or one
``error:`` line within the fuzz harness's hang limit; a grid past the limit is refused by name."""

from __future__ import annotations

import numpy as np
from fuzzing import fuzz_settings, run_cli_output
from hypothesis import given
from hypothesis import strategies as st

from vgyro_gui.io.shape_limits import MAX_GYROS

FUZZ_CLOCKS = fuzz_settings(8)  # analyses of about a second each
JUMPS = [1.7e9, 2e6, 3000.0, 0.5, -5.0, 1e300]
SEQ_JUMPS = [2**8, 2**16, 2**32 - 1, 2**40, 2**52, 2**62]


@st.composite
def clocks(draw) -> tuple[str, str]:
    """(fault, CSV text) of 800 rows at 100 Hz with one hostile jump, or a file too wide."""
    fault = draw(st.sampled_from(["t", "seq", "both", "wide"]))
    rows = 800
    at = draw(st.integers(1, rows - 1))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    width = MAX_GYROS + draw(st.integers(1, 50)) if fault == "wide" else draw(st.integers(1, 3))
    gyros = rng.standard_normal((rows, width)) * 0.01
    t = np.arange(rows) / 100.0
    seq = np.arange(rows, dtype=np.int64)
    if fault in ("t", "both"):
        t[at:] += draw(st.sampled_from(JUMPS))
    if fault in ("seq", "both"):
        seq[at:] += draw(st.sampled_from(SEQ_JUMPS))
    columns = {"t": t} if fault != "seq" else {}
    if fault in ("seq", "both"):
        columns["seq"] = seq
    header = ",".join([*columns, *(f"gyro{i + 1}" for i in range(width))])
    cells = [*(np.char.mod("%.17g" if k == "t" else "%d", v) for k, v in columns.items())]
    cells += [np.char.mod("%.6g", gyros[:, i]) for i in range(width)]
    body = "\n".join(",".join(row) for row in zip(*cells))
    return fault, header + "\n" + body + "\n"


@FUZZ_CLOCKS
@given(case=clocks(), command=st.sampled_from(["analyze", "fuse"]))
def test_hostile_clocks_end_in_a_result_or_one_line(tmp_path, capsys, case, command):
    fault, text = case
    path = tmp_path / "clock.csv"
    path.write_text(text)
    code, err = run_cli_output([command, str(path)], capsys)
    if fault == "wide":
        assert code == 2 and "gyro columns, more than the" in err
    if "regular grid would have" in err:
        assert " line " in err and "the time jumps from" in err
