"""The fast block parser (csv_parse.parse_block): the same numbers as the precise path, or none at all."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.errors import DataError
from vgyro_gui.io import csv_parse, csv_stream
from vgyro_gui.io.csv_parse import parse_block
from vgyro_gui.io.csv_stream import read_table


@pytest.fixture(autouse=True)
def _fast_on_small_files(monkeypatch):
    """The fast parser for these small files too (it starts at 32 MB: pandas's import would cost more)."""
    monkeypatch.setattr(csv_stream, "FAST_BLOCKS_MIN_BYTES", 0)


def _numbers(rows: int, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.standard_normal((rows, 3)) * 10.0 ** rng.integers(-12, 12, (rows, 3))


def _text(values: np.ndarray, delimiter: str = ",", style: str = "repr") -> str:
    cell = {
        "repr": repr,
        "short": lambda v: f"{v:.6g}",
        "exp": lambda v: f"{v:.17e}",
        "quoted": lambda v: f'"{v!r}"',
    }
    body = "".join(delimiter.join(cell[style](float(v)) for v in row) + "\n" for row in values)
    return f"a{delimiter}b{delimiter}c\n" + body


def _precise(path, monkeypatch):
    with monkeypatch.context() as patch:
        patch.setattr(csv_stream, "parse_block", lambda *args, **kwargs: None)
        return read_table(path)


@pytest.mark.parametrize("style", ["repr", "short", "exp", "quoted"])
@pytest.mark.parametrize("delimiter", [",", "\t", ";", " "])
def test_plain_blocks_give_the_precise_paths_numbers_to_the_bit(tmp_path, monkeypatch, style, delimiter):
    monkeypatch.setattr(csv_stream, "BLOCK_BYTES", 16 * 1024)  # many blocks
    path = tmp_path / "plain.csv"
    path.write_text(_text(_numbers(3000), delimiter, style))
    calls = []
    real = csv_stream.parse_block
    monkeypatch.setattr(
        csv_stream, "parse_block", lambda *args, **kwargs: calls.append(1) or real(*args, **kwargs)
    )
    fast = read_table(path)
    assert calls, "the fast parser was not used"
    slow = _precise(path, monkeypatch)
    assert np.array_equal(fast.values, slow.values)  # bit for bit
    assert [fast.lines[i] for i in (0, 1, 2999)] == [slow.lines[i] for i in (0, 1, 2999)] == [2, 3, 3001]


@pytest.mark.parametrize(
    "row, problem",
    [
        ("0.5,True,2", "'True' is not a number"),  # pandas would read a boolean
        ("0.5,2", "2 fields where the header has 3"),  # pandas would pad it with NaN
        ("0.5,1,2,3", "4 fields where the header has 3"),
        ("0.5,,2", "empty cell"),
        ("0.5,1.5.3,2", "'1.5.3' is not a number"),
        ("0.5,1_000,2", "'1_000' is not a number"),
    ],
)
def test_a_bad_row_in_a_plain_block_is_named_by_the_precise_path(tmp_path, monkeypatch, row, problem):
    monkeypatch.setattr(csv_stream, "BLOCK_BYTES", 16 * 1024)
    lines = [f"{k / 100},{k % 7},{k % 5}" for k in range(5000)]
    lines[3000] = row
    path = tmp_path / "bad.csv"
    path.write_text("t,g1,g2\n" + "\n".join(lines) + "\n")
    with pytest.raises(DataError, match=f"line 3002.*{problem}"):
        read_table(path)


def test_nan_and_inf_cells_are_read_as_the_precise_path_reads_them(tmp_path, monkeypatch):
    path = tmp_path / "nonfinite.csv"
    path.write_text("t,g\n0,1\n1,nan\n2,inf\n3,-Infinity\n")
    table = read_table(path)
    assert np.array_equal(table.values, _precise(path, monkeypatch).values, equal_nan=True)


def test_only_blocks_of_plain_bytes_reach_pandas():
    assert parse_block(b"1,2\n3,4\n", ",", 2, 2).tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert parse_block(b"1,2\n3,4\n", ",", 2, 3) is None  # not the rows expected
    assert parse_block(b"1,2\n3,nan\n", ",", 2, 2) is None  # a word: the precise path
    assert parse_block(b"1,2\n3\n", ",", 2, 2) is None  # a short row (pandas pads it with NaN)
    assert parse_block(b"1 2\n3  4\n", None, 2, 2).tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert csv_parse._PLAIN_BYTES.isascii()


def test_crlf_blocks_reach_the_fast_parser_with_the_same_numbers(tmp_path, monkeypatch):
    monkeypatch.setattr(csv_stream, "BLOCK_BYTES", 16 * 1024)
    path = tmp_path / "crlf.csv"
    path.write_bytes(_text(_numbers(2000)).replace("\n", "\r\n").encode("ascii"))
    calls = []
    real = csv_stream.parse_block
    monkeypatch.setattr(
        csv_stream, "parse_block", lambda *args, **kwargs: calls.append(1) or real(*args, **kwargs)
    )
    fast = read_table(path)
    assert len(calls) > 3
    assert np.array_equal(fast.values, _precise(path, monkeypatch).values)


@pytest.mark.parametrize("other", [";", "|"])
def test_a_screened_block_with_another_delimiter_takes_the_precise_path(other):
    block = f"1,2\n3{other}5,4\n".encode("ascii")
    assert csv_parse.screen(block, "f.csv", 1)  # plain bytes and delimiters only
    assert parse_block(block, ",", 2, 2, screened=True) is None
    assert parse_block(b"1,2\n3,4\n", ",", 2, 2, screened=True).tolist() == [[1.0, 2.0], [3.0, 4.0]]


def test_screen_names_the_line_of_a_control_byte_and_tells_plain_blocks():
    assert csv_parse.screen(b"1,2\n3\t4;5|6\n", "f.csv", 7)
    assert not csv_parse.screen(b"1,nan\n", "f.csv", 7)  # a word: not plain, but no binary
    assert not csv_parse.screen("1,\u00b0\n".encode(), "f.csv", 7)  # non-ASCII
    with pytest.raises(DataError, match=r"^f\.csv line 9: binary data \(byte 0x07\)"):
        csv_parse.screen(b"1,2\n3,4\n5,\x076\n", "f.csv", 7)


def test_line_counts_and_long_lines_match_a_plain_scan():
    rng = np.random.default_rng(5)
    limit = 64
    for _ in range(300):
        lengths = rng.integers(0, 3 * limit, rng.integers(1, 12))
        block = b"".join(b"x" * int(n) + b"\n" for n in lengths)
        if rng.random() < 0.3:
            block += b"y" * int(rng.integers(0, 2 * limit))  # no line end at the end
        lines = block.split(b"\n")
        assert csv_parse.count_lines(block) == block.count(b"\n")
        assert csv_parse.has_line_longer(block, limit) == (max(map(len, lines)) > limit)


def test_blocks_parsed_in_threads_keep_the_files_order_among_blocks_that_are_not_plain(tmp_path, monkeypatch):
    """Comments and a word every few blocks send those blocks line by line, after the plain blocks before
    them (parsed in the threads, csv_stream.PARSE_THREADS) and before those after."""
    monkeypatch.setattr(csv_stream, "BLOCK_BYTES", 4 * 1024)
    values = _numbers(20_000, seed=8)
    lines = [",".join(repr(float(v)) for v in row) for row in values]
    for k in range(700, 20_000, 1500):
        lines[k] = "# a comment"
        lines[k + 1] = "nan," + lines[k + 1].split(",", 1)[1]
    path = tmp_path / "mixed.csv"
    path.write_text("a,b,c\n" + "\n".join(lines) + "\n")
    threaded = read_table(path)
    slow = _precise(path, monkeypatch)
    assert np.array_equal(threaded.values, slow.values, equal_nan=True)
    assert [threaded.lines[i] for i in range(0, len(slow.values), 997)] == [
        slow.lines[i] for i in range(0, len(slow.values), 997)
    ]
    assert threaded.comments == slow.comments


def test_a_bad_row_is_named_before_a_binary_byte_in_a_later_block(tmp_path, monkeypatch):
    """The bad row's block may still be in a parsing thread when a later block is refused: the file's
    first problem is the one said."""
    monkeypatch.setattr(csv_stream, "BLOCK_BYTES", 4 * 1024)
    lines = [f"{k / 100},{k % 7},{k % 5}" for k in range(5000)]
    lines[1000] = "0.5,1.5.3,2"
    lines[1400] = "0.5,\x07,2"  # a block or two later
    path = tmp_path / "bad_then_binary.csv"
    path.write_text("t,g1,g2\n" + "\n".join(lines) + "\n")
    with pytest.raises(DataError, match="line 1002.*'1.5.3' is not a number"):
        read_table(path)
