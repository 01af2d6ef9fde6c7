"""Entry point of the frozen build: the ``vgyro`` command line, opening the window by default.

A frozen application is also started from a file manager, a menu or the macOS Finder, with no
arguments or with a recording as the only one; both mean ``vgyro gui [FILE]`` here (the console script
of a wheel install keeps printing the help instead).
"""

import multiprocessing
import sys
from pathlib import Path

from vgyro_gui.cli import main


def frozen_argv(argv: list[str]) -> list[str]:
    """The command line to run for the frozen executable's arguments ``argv`` (without argv[0]).

    Drops the ``-psn_...`` process serial number older macOS Finders pass; an empty command line, or one
    that starts with an existing file (a recording or session opened with the app), gets ``gui`` in front.
    """
    argv = [word for word in argv if not word.startswith("-psn_")]
    if not argv or Path(argv[0]).is_file():
        return ["gui", *argv]
    return argv


if __name__ == "__main__":
    # a real port is drained by a child process (acquisition.port_drain, multiprocessing's spawn): in a
    # frozen build that child is this executable again, which must run the child's code, not the window
    multiprocessing.freeze_support()
    sys.exit(main(frozen_argv(sys.argv[1:])))
