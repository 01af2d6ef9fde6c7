"""One module per ``vgyro`` subcommand, each with ``add_parser(subparsers)`` and ``run(args) -> int``.

No module here imports Qt at import time: ``vgyro gui`` imports the GUI inside its ``run``.
Helpers shared by or split from subcommands: ``wire_options``, ``data_quality``, ``accelerometers``
(``vgyro analyze``'s accelerometer channels, ``--channels`` and ``--vins``).
"""
