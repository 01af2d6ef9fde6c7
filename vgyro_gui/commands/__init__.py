"""One module per ``vgyro`` subcommand, each with ``add_parser(subparsers)`` and ``run(args) -> int``.

No module here imports Qt at import time: ``vgyro gui`` imports the GUI inside its ``run``. Helpers
of several subcommands: ``data_quality``, ``wire_options``, ``fusion_text`` (the text of ``vgyro fuse``),
``array_fuse`` and ``array_analyze`` (the ``--array`` of ``fuse`` and ``analyze``), ``accelerometers``
(``vgyro analyze``'s accelerometer channels, ``--channels`` and ``--vins``),
``analyze_batch`` (``analyze``'s several FILEs, ``--summary`` and ``--report``).
"""
