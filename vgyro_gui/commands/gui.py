"""``vgyro gui [FILE] [--port PATH | --demo] [--tab ...] [--array DESC] [--screenshot PNG] [--geometry WxH]
[--quit-after S]``.

``--array DESC`` (an array board's ``[[imus]]``) is read before the window opens (a bad one is the
usual ``error:`` line); the Fusion tab then fuses a recording of that board per board axis."""

from __future__ import annotations

import argparse
import os
import sys

from vgyro_gui.errors import VgyroError

TABS = ("acquisition", "allan", "fusion")


#: ``vgyro gui --help``, written for a terminal
GUI_HELP = """\
Start the application window: the Acquisition, Allan and Fusion tabs.

  vgyro gui recording.csv
  vgyro gui --port /dev/ttyUSB0
  vgyro gui --demo --tab fusion

The user guide is in the window's Help menu (F1).
"""


def add_parser(sub: argparse._SubParsersAction, name: str) -> None:
    p = sub.add_parser(
        name,
        help="start the application window",
        description=GUI_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", nargs="?", help="a recording, a ROS bag (or a .vgyro session) to open")
    p.add_argument(
        "--topic", action="append", metavar="TOPIC", help="ROS bag: the Imu topic(s) to open (default: ask)"
    )
    source = p.add_mutually_exclusive_group()
    source.add_argument("--port", metavar="PATH", help="connect the Acquisition tab to this serial port")
    source.add_argument(
        "--demo",
        action="store_true",
        help="connect to the built-in simulated array and analyse the bundled sample recording",
    )
    p.add_argument("--tab", choices=TABS, default=None, help="tab to show first")
    p.add_argument(
        "--array",
        metavar="DESC",
        help="an array board's [[imus]] (a frame description or a TOML/JSON file): fuse per board axis",
    )
    p.add_argument("--screenshot", metavar="PNG", help="save the main window to PNG before quitting")
    p.add_argument(
        "--geometry",
        type=window_size,
        metavar="WxH",
        help="the window's size in pixels, e.g. 1024x600 (default: as last closed; --screenshot: 1280x800)",
    )
    p.add_argument(
        "--quit-after",
        type=float,
        metavar="S",
        help="quit with status 0 this many seconds after the window is shown",
    )
    p.set_defaults(run=run)


def window_size(text: str) -> tuple[int, int]:
    """``"1024x600"`` -> (1024, 600): ``--geometry``'s width and height in pixels (each at least 1)."""
    width, sep, height = text.lower().partition("x")
    if not (sep and width.isdigit() and height.isdigit() and int(width) > 0 and int(height) > 0):
        raise argparse.ArgumentTypeError(f"'{text}' is not WIDTHxHEIGHT in pixels, e.g. 1024x600")
    return int(width), int(height)


def _check_display() -> None:
    """On Linux, say plainly when there is no display instead of letting Qt abort."""
    if not sys.platform.startswith("linux") or os.environ.get("QT_QPA_PLATFORM"):
        return
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise VgyroError(
            "no display (DISPLAY is not set): run vgyro gui on a desktop, or headless with "
            "xvfb-run -a vgyro gui ... or QT_QPA_PLATFORM=offscreen"
        )


def run(args: argparse.Namespace) -> int:
    _check_display()
    if args.array is not None:
        from vgyro_gui.io.array_description import read_array_description

        args.board = read_array_description(args.array)
    from vgyro_gui.gui.app import run_app  # Qt is imported only here

    return run_app(args)
