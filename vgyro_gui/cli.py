"""The ``vgyro`` command line: gui, simulate, analyze, fuse, record, serve-sim.

Each subcommand lives in :mod:`vgyro_gui.commands`. Errors meant for users (:class:`VgyroError`,
bad arguments, unreadable or unwritable files) are printed as one line ``error: ...`` on stderr with
exit status 2, never as a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from vgyro_gui import __version__
from vgyro_gui.errors import VgyroError

#: subcommand name -> module in vgyro_gui.commands
COMMANDS = {
    "gui": "gui",
    "simulate": "simulate",
    "analyze": "analyze",
    "fuse": "fuse",
    "record": "record",
    "serve-sim": "serve_sim",
}

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one ``error: ...`` line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(EXIT_USAGE)


def build_parser() -> argparse.ArgumentParser:
    """The full parser, every subcommand registered by its module."""
    parser = _Parser(prog="vgyro", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"vgyro {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module in COMMANDS.items():
        importlib.import_module(f"vgyro_gui.commands.{module}").add_parser(sub, name)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``vgyro`` with ``argv`` (default: ``sys.argv[1:]``); returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.run(args) or 0)
    except VgyroError as exc:
        sys.stderr.write(f"error: {exc}\n")
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        sys.stderr.write(f"error: {where}{exc.strerror or exc}\n")
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        return 130
    return EXIT_USAGE
