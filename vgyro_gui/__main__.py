"""``python -m vgyro_gui`` is the ``vgyro`` command."""

from vgyro_gui.cli import main

raise SystemExit(main())
