"""``python -m vgyro_gui`` is the ``vgyro`` command."""

from vgyro_gui.cli import main

if __name__ == "__main__":  # not when a worker process (multiprocessing's spawn) imports this module
    raise SystemExit(main())
