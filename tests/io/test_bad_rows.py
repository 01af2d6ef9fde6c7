"""--skip-bad-rows (io.bad_rows): a bad row is skipped and listed instead of refusing the file."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.cli import main
from vgyro_gui.errors import DataError
from vgyro_gui.io.bad_rows import SHOWN
from vgyro_gui.io.loader import load_recording

ROWS = 600


def _rows(seed: int = 1) -> list[str]:
    rng = np.random.default_rng(seed)
    return [f"{i / 100:.2f},{rng.normal():.6f},{rng.normal():.6f}" for i in range(ROWS)]


def _write(tmp_path, rows, header="t,gyro1,gyro2", comments=()):
    path = tmp_path / "rec.csv"
    path.write_text("\n".join([*comments, header, *rows]) + "\n")
    return path


def test_each_kind_of_bad_row_is_skipped_and_named_with_its_line(tmp_path):
    rows = _rows()
    rows[100] = "1.00,abc,0.1"  # line 102: not a number
    rows[200] = "2.00,nan,0.1"  # line 202: not finite
    rows[300] = "2.50,0.1,0.2"  # line 302: t goes back
    rows[400] = "4.00,0.1"  # line 402: ragged
    rows[500] = rows[499]  # line 502: a row written twice
    path = _write(tmp_path, rows)
    with pytest.raises(DataError, match="line 102"):
        load_recording(path)
    rec = load_recording(path, skip_bad_rows=True)
    assert len(rec.t) == ROWS - 5
    assert not np.isin(np.round(rec.t, 2), [1.0, 2.0, 4.0, 5.0]).any() and np.all(np.diff(rec.t) > 0)
    note = next(w for w in rec.warnings if "bad rows skipped" in w)
    asked = "(--skip-bad-rows, or the GUI's 'Skip bad rows')"
    assert note.startswith(f"{path}: 5 bad rows skipped {asked}: line 102 (column 'gyro1': 'abc'")
    for line in ("line 202 (column 'gyro1': nan", "line 302 (t = 2.5 is not after", "line 402 (2 fields"):
        assert line in note
    assert "line 502 (t = 4.99" in note and "more" not in note
    assert np.allclose(rec.gyros[:100], load_recording(_write(tmp_path, _rows()[:100])).gyros)


def test_many_bad_rows_are_counted_and_the_first_ones_named(tmp_path):
    rows = _rows()
    for k in range(10, 400, 20):  # 20 bad rows across the parser's and the loader's checks
        rows[k] = f"{k / 100:.2f},inf,0.1" if k % 40 else f"{k / 100:.2f},x,0.1"
    rec = load_recording(_write(tmp_path, rows), skip_bad_rows=True)
    note = next(w for w in rec.warnings if "bad rows" in w)
    assert "20 bad rows skipped" in note and f"and {20 - SHOWN} more" in note
    assert note.count("line ") == SHOWN and "line 12 (" in note and "line 32 (" in note
    assert len(rec.t) == ROWS - 20


def test_declared_missing_cells_stay_and_rows_without_any_gyro_go(tmp_path):
    rows = _rows()
    rows[50] = "0.50,nan,0.3"  # a value not measured: kept
    rows[60] = "0.60,nan,nan"  # no gyro at all: bad
    rec = load_recording(_write(tmp_path, rows, comments=("# missing: nan",)), skip_bad_rows=True)
    assert len(rec.t) == ROWS - 1 and np.isnan(rec.gyros[50, 0]) and rec.gyros[50, 1] == 0.3
    assert any("1 bad row skipped" in w and "line 63" in w for w in rec.warnings)


def test_a_clean_file_reads_the_same_and_without_a_note(tmp_path):
    path = _write(tmp_path, _rows())
    plain, skipping = load_recording(path), load_recording(path, skip_bad_rows=True)
    assert np.array_equal(plain.gyros, skipping.gyros) and plain.warnings == skipping.warnings


def test_analyze_and_fuse_take_skip_bad_rows(tmp_path, capsys):
    rows = _rows() * 1
    rows[100] = "1.00,--,0.1"
    path = _write(tmp_path, rows)
    assert main(["analyze", str(path)]) == 2
    assert "line 102" in capsys.readouterr().err
    assert main(["analyze", str(path), "--skip-bad-rows"]) == 0
    assert (
        "1 bad row skipped (--skip-bad-rows, or the GUI's 'Skip bad rows'): line 102"
        in capsys.readouterr().err
    )
    assert main(["fuse", str(path), "--skip-bad-rows", "--json"]) == 0
    assert "line 102" in capsys.readouterr().err
