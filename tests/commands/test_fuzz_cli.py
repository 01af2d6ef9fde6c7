"""Fuzzing ``vgyro analyze`` and ``vgyro fuse`` in process with generated recordings.

Every run must end in a result (exit 0) or one ``error:`` line (exit 2, a DataError): never another
exception, never a numpy warning (warnings are errors here). The CSVs have random shapes, values over
the whole float range (NaN, infinities, subnormals, float32's largest), odd times and odd sequences.
"""

from __future__ import annotations

import numpy as np
from fuzzing import FUZZ, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

#: the fusion runs take about a second each
FUZZ_FUSE = settings(FUZZ, max_examples=12)

special_values = st.sampled_from(
    [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 3.4028234663852886e38, 5e-324, 0.0, 1e100]
)


FAULTS = ("none", "scale", "scale", "special", "time", "seq", "names", "cell", "comment", "rows")


@st.composite
def recordings(draw, rows: int) -> str:
    """The text of a CSV recording of ``rows`` rows with one fault at most: gyros scaled by 10^k for any
    k, special cells (NaN, infinities, subnormals, float32's largest), odd t (any rate, jitter,
    milliseconds, 1e300, random), odd seq (gaps, repeats, restarts, 2^62, 1e20, wrap-around),
    duplicate names in another case, bad cells, odd comments, or very few rows."""
    fault = draw(st.sampled_from(FAULTS))
    if fault == "rows":
        rows = draw(st.sampled_from([0, 1, 5, 99, 255]))
    n_gyros = draw(st.sampled_from([3, 2, 4, 1]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale = 10.0 ** draw(st.floats(-2, 2))
    if fault == "scale":
        scale = draw(st.sampled_from([1e-320, 1e-250, 1e-100, 1e-60, 1e-31, 1e7, 1e50, 1e90, 1e99]))
    gyros = rng.standard_normal((rows, n_gyros)) * scale
    if fault == "special" and rows:
        for _ in range(draw(st.integers(1, 3))):
            gyros[draw(st.integers(0, rows - 1)), draw(st.integers(0, n_gyros - 1))] = draw(special_values)
    columns: dict[str, np.ndarray] = {}
    rate = 100.0
    k = np.arange(rows)
    time_kind = "regular"
    if fault == "time":
        rate = draw(st.floats(-6, 9).map(lambda e: 10.0**e))
        time_kind = draw(st.sampled_from(["none", "regular", "jitter", "huge", "random", "ms"]))
    if time_kind != "none":
        columns["t"] = {
            "regular": k / rate,
            "jitter": (k + rng.uniform(-0.2, 0.2, rows)) / rate,
            "huge": 1e300 + k * 1e290,
            "random": np.sort(rng.uniform(-1.0, 1.0, rows)) * 1e308,
            "ms": k * 1000.0 / rate,
        }[time_kind]
    if fault == "seq":
        columns["seq"] = {
            "regular": k,
            "gaps": np.cumsum(rng.integers(1, 4, rows)),
            "repeat": k // 2,
            "restart": k % max(1, rows // 3),
            "2^62": k + 2**62,
            "1e20": k * 1.0 + 1e20,
            "wrap": (k + 65530) % 65536,
        }[draw(st.sampled_from(["regular", "gaps", "repeat", "restart", "2^62", "1e20", "wrap"]))]
    names = [f"g{i}" for i in range(n_gyros)]
    if fault == "names" and n_gyros > 1:
        names[1] = names[0].upper()  # a duplicate in another case
    header = ",".join([*columns, *names])
    cells = [_text(column) for column in columns.values()] + [_text(gyros[:, i]) for i in range(n_gyros)]
    lines = [",".join(row) for row in zip(*cells)]
    if fault == "cell" and lines:
        where = draw(st.integers(0, len(lines) - 1))
        lines[where] = draw(st.sampled_from(["１,２", "1,,2", "x", lines[where] + ",9", "1e999"]))
    comment = ""
    if fault == "comment":
        comment = draw(st.sampled_from(["# rate_hz: 100\n", "# units: rad/s\n", "# rate_hz: 1e300\n"]))
    return comment + header + "\n" + "\n".join(lines) + "\n"


def _text(column: np.ndarray) -> list[str]:
    """Cells as a writer would print them: whole numbers without a fraction, others by repr."""
    if column.dtype.kind in "iu":
        return [str(int(v)) for v in column]
    return [repr(float(v)) for v in column]


@FUZZ
@given(text=recordings(rows=120))
def test_analyze_ends_in_a_result_or_one_error_line(tmp_path, capsys, text):
    path = tmp_path / "fuzz.csv"
    path.write_text(text, encoding="utf-8")
    run_cli(["analyze", str(path), "--json"], capsys)


@FUZZ_FUSE
@given(text=recordings(rows=300))
def test_fuse_ends_in_a_result_or_one_error_line(tmp_path, capsys, text):
    path = tmp_path / "fuzz.csv"
    path.write_text(text, encoding="utf-8")
    run_cli(["fuse", str(path), "--json"], capsys)
