"""A long string in a JSON or TOML document costs its size, not 120 times it (the nesting check's
string pattern backtracked once per character: a 20 MB string in --params took 2.5 GB)."""

from __future__ import annotations

import json
import tracemalloc

from vgyro_gui.io.files import read_json, read_toml


def _peak_mb(read, path) -> tuple[object, float]:
    tracemalloc.start()
    try:
        document = read(path)
        return document, tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def test_a_20_mb_json_string_is_read_in_a_few_times_its_size(tmp_path):
    path = tmp_path / "long.json"
    path.write_text(json.dumps({"gyros": [{"name": "x" * 20_000_000, "nested": [[{"a": "]\\" + '"'}]]}]}))
    document, peak = _peak_mb(read_json, path)
    assert len(document["gyros"][0]["name"]) == 20_000_000
    assert peak < 200, f"{peak:.0f} MB"


def test_a_long_toml_string_and_brackets_inside_strings(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text('name = "' + "x" * 500_000 + '"\nnote = """a ] """\nfields = [["[", "\\"]"]]\n')
    document, peak = _peak_mb(read_toml, path)
    assert document["fields"] == [["[", '"]']] and document["note"] == "a ] "
    assert peak < 50, f"{peak:.0f} MB"
