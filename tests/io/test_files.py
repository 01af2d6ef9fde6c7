"""io.files: only regular files read, bounded; JSON with limits and a BOM; outputs never over an input
or an existing file without force; every replacement written to a temporary file and renamed."""

from __future__ import annotations

import os

import numpy as np
import pytest

from vgyro_gui.core.noise.terms import TERMS, Coefficient, NoiseTerms, term
from vgyro_gui.errors import DataError
from vgyro_gui.io.files import read_bounded, read_json
from vgyro_gui.io.outputs import check_output, write_output
from vgyro_gui.io.results import CoefficientExport, write_coefficients_csv, write_coefficients_json
from vgyro_gui.io.writer import write_recording


def test_only_regular_files_are_read(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for path, kind in ((fifo, "a FIFO"), ("/dev/zero", "a character device"), (tmp_path, "a directory")):
        with pytest.raises(DataError, match=f"is {kind}"):
            read_bounded(path, 100)


def test_a_file_larger_than_the_limit_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "big.csv"
    path.write_bytes(b"x" * 1001)
    with pytest.raises(DataError, match="1.001 MB|0.001001 MB"):
        read_bounded(path, 1000, "recording")
    assert read_bounded(path, 1001) == b"x" * 1001


def test_json_accepts_a_bom_and_refuses_nan_deep_nesting_and_size(tmp_path):
    path = tmp_path / "doc.json"
    path.write_bytes(b'\xef\xbb\xbf{"a": [1, {"b": "[[[["}]}')
    assert read_json(path) == {"a": [1, {"b": "[[[["}]}
    path.write_text('{"a": NaN}')
    with pytest.raises(DataError, match="NaN is not a JSON number"):
        read_json(path)
    path.write_text("[" * 65 + "]" * 65)
    with pytest.raises(DataError, match="nested more than 64 levels deep"):
        read_json(path)
    path.write_text("[" * 64 + "]" * 64)
    assert read_json(path) is not None
    with pytest.raises(DataError, match="more than the"):
        read_json(path, max_bytes=10)


def test_an_output_is_never_an_input_nor_an_existing_file_without_force(tmp_path):
    source = tmp_path / "rec.csv"
    source.write_text("data\n")
    with pytest.raises(DataError, match="is this command's input"):
        check_output(tmp_path / "." / "rec.csv", force=True, inputs=(source,))
    link = tmp_path / "link.csv"
    link.symlink_to(source)
    with pytest.raises(DataError, match="is this command's input"):
        check_output(link, force=True, inputs=(source,))
    with pytest.raises(DataError, match="the file exists"):
        check_output(source)
    with pytest.raises(DataError, match="is a directory"):
        check_output(tmp_path, force=True)
    assert check_output(tmp_path / "new.csv") == tmp_path / "new.csv"


def test_a_failed_replacement_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old\n")

    def half_then_fail(stream):
        stream.write("half")
        raise OSError(28, "No space left on device")

    with pytest.raises(DataError, match="out.json: cannot write the export: No space left on device"):
        write_output(target, half_then_fail, what="export")
    assert target.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_write_recording_replaces_atomically(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("old\n")
    inode = path.stat().st_ino
    write_recording(path, np.arange(3) / 10.0, np.zeros((3, 1)))
    assert path.read_text().startswith("# vgyro recording") and path.stat().st_ino != inode


def export_of(source: str) -> CoefficientExport:
    empty = NoiseTerms(**{t: Coefficient(None, None, None, term(t).unit) for t in TERMS})
    return CoefficientExport(
        gyros=(("gyro1", empty),), mode="joint", rate_hz=100.0, samples=10, source=source
    )


@pytest.mark.parametrize("writer", [write_coefficients_csv, write_coefficients_json])
def test_coefficient_exports_never_replace_their_recording(tmp_path, writer):
    recording = tmp_path / "rec.csv"
    recording.write_text("precious\n")
    with pytest.raises(DataError, match="is this command's input"):
        writer(recording, export_of(str(recording)))
    assert recording.read_text() == "precious\n"
    out = tmp_path / "coefficients.out"
    out.write_text("old\n")
    writer(out, export_of(str(recording)))  # the dialog asked before replacing: written and renamed
    assert out.read_text() != "old\n" and not list(tmp_path.glob(".*.tmp"))


def test_the_coefficient_csv_carries_the_analysis_notes_as_comments(tmp_path):
    from dataclasses import replace

    export = replace(
        export_of("rec.csv"), notes=("gyro1: poor fit: the noise model is rejected\n(chi2 = 9)",)
    )
    out = tmp_path / "c.csv"
    write_coefficients_csv(out, export)
    lines = out.read_text().splitlines()
    assert "# note: gyro1: poor fit: the noise model is rejected (chi2 = 9)" in lines
    assert next(line for line in lines if not line.startswith("#")).startswith("gyro,term,symbol")
