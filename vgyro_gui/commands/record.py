"""``vgyro record``: placeholder until its issue lands (replace this whole module)."""

from __future__ import annotations

import argparse

from vgyro_gui.errors import VgyroError


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    p = sub.add_parser(name, help="(not available yet)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    raise VgyroError("vgyro record is not available yet")
