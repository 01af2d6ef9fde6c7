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

#: subcommand name -> (module in vgyro_gui.commands, one-line help for ``vgyro --help``)
COMMANDS = {
    "gui": ("gui", "start the application window"),
    "simulate": ("simulate", "write a simulated gyro-array recording"),
    "analyze": ("analyze", "Allan deviation and IEEE Std 952 noise coefficients of a recording"),
    "fuse": ("fuse", "virtual gyroscopes VG1 and VG2 (Kalman fusion) of a static recording"),
    "record": ("record", "record a serial gyro array to CSV (headless)"),
    "serve-sim": ("serve_sim", "serve the simulated gyro array on a pseudo-terminal"),
}

EXIT_USAGE = 2
#: the end of ``vgyro --help``
EPILOG = """\
examples:
  vgyro gui --demo                       the window, on the built-in simulated array
  vgyro analyze rec.csv                  noise coefficients Q, N, B, K, R of each gyro
  vgyro fuse rec.csv --samples 90000     the virtual gyroscopes VG1 and VG2
  vgyro record --port /dev/ttyUSB0 --seconds 7200 -o overnight.csv

'vgyro COMMAND --help' lists a command's options. Errors are one line
'error: ...' on stderr, with exit status 2.
"""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one ``error: ...`` line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(EXIT_USAGE)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only ``command``'s module is imported (none when ``command`` is None).

    Importing one subcommand's module keeps start-up quick (``serve-sim`` and ``record`` need no
    Kalman filter) and lets each command run even if another one's dependencies are broken.
    """
    parser = _Parser(
        prog="vgyro",
        description="Analyse and fuse arrays of MEMS gyroscopes.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"vgyro {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (module, help_text) in COMMANDS.items():
        if command == name:
            importlib.import_module(f"vgyro_gui.commands.{module}").add_parser(sub, name)
        else:  # "vgyro --help" lists the commands: none of them is imported
            sub.add_parser(name, help=help_text)
    return parser


def _command_in(argv: list[str]) -> str | None:
    """The subcommand named in ``argv`` (its first word that is not an option), if any."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def main(argv: list[str] | None = None) -> int:
    """Run ``vgyro`` with ``argv`` (default: ``sys.argv[1:]``); returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_command_in(argv))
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
