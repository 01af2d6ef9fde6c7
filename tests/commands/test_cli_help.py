"""``vgyro --help`` and every ``vgyro COMMAND --help`` read as terminal text: no Sphinx markup, an
example, lines that fit a terminal."""

from __future__ import annotations

import re

import pytest

from vgyro_gui.cli import COMMANDS, main

#: reStructuredText that means nothing in a terminal: ``literal``, :role:`target`
MARKUP = re.compile(r"``|:(mod|func|data|class|meth|attr|ref):`")


def _help(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--help"])
    assert exit_info.value.code == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_help_is_written_for_a_terminal(capsys, command):
    text = _help(capsys, [] if command is None else [command])
    assert not MARKUP.search(text), MARKUP.search(text)
    assert "vgyro " in text and text.startswith("usage: vgyro")
    description = text.split("\n\n")[1]
    assert len(description) > 30  # says what the command does, not just the usage line
    assert max(len(line) for line in text.splitlines()) <= 100


def test_top_level_help_shows_examples_and_every_command(capsys):
    text = _help(capsys, [])
    assert "examples:" in text
    for name in COMMANDS:
        assert name in text
