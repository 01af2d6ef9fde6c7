"""Files: reading and validating recordings (bounded by :mod:`.files` and :mod:`.shape_limits`),
sessions and results; every file written goes through :mod:`.outputs`."""
