"""Entry point of the frozen build: the same front door as the ``vgyro`` console script."""

import sys

from vgyro_gui.cli import main

if __name__ == "__main__":
    sys.exit(main())
