"""Bad rows skipped instead of refusing the file (``--skip-bad-rows``; the GUI's choice in the error
dialog): one corrupt line should not cost a 24 h recording.

A bad row is one that does not parse (wrong field count, an empty or non-numeric cell, a non-ASCII
character), one with a cell that is not a finite number within physical sense (NaN, inf, beyond
``io.readers.MAX_CELL``; NaN gyro cells stay values not measured in a file that declares
``missing: nan``, unless the row has no gyro value at all), or one whose time is not after the
latest time before it (a row written twice, a stamp from the past). Every other check stays a
refusal. The rows skipped become missing samples: with a time column they show as a gap (or
nothing, for a repeated row), without one the rows after them move up by one period each.

:class:`BadRows` collects them; its :meth:`~BadRows.note` says how many and where (the first
:data:`SHOWN` lines with their problem) and is added to the recording's warnings. CSV and other
text files only (an ``.npz`` has no rows to name).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from vgyro_gui.io.csv_parse import RowError, Table, parse_row

#: bad rows named in the note (the rest are counted)
SHOWN = 5


@dataclass
class BadRows:
    """The rows skipped so far: ``found`` (line, problem) in file order (the first :data:`SHOWN`
    only) and their ``count``."""

    found: list[tuple[int, str]] = field(default_factory=list)
    count: int = 0

    def add(self, line: int, problem: str) -> None:
        """Count one bad row at file ``line`` (1-based)."""
        self.count += 1
        self.found = sorted([*self.found, (line, problem)])[:SHOWN]

    def parseable(
        self, rows: list[str], lines: Sequence[int], delimiter: str | None, names: tuple[str, ...]
    ) -> tuple[list[str], list[int]]:
        """The rows (and their lines) that parse, the others counted; blank rows are left out
        unnamed, as the parser leaves them."""
        kept_rows, kept_lines = [], []
        for row, line in zip(rows, lines):
            if not row.strip():
                continue
            try:
                if not row.isascii():
                    raise RowError("a non-ASCII character in a data cell")
                parse_row(row, delimiter, names)
            except RowError as exc:
                self.add(line, exc.problem if exc.column is None else f"column '{exc.column}': {exc.problem}")
                continue
            kept_rows.append(row)
            kept_lines.append(line)
        return kept_rows, kept_lines

    def drop_unusable(
        self,
        table: Table,
        columns: Sequence[int],
        time: int | None,
        missing_ok: Sequence[int],
        limit: float,
    ) -> Table:
        """``table`` without its rows with a cell of ``columns`` beyond ``limit`` or not finite (NaN
        allowed in ``missing_ok`` while the row has a value there), or a time (column ``time``) not
        after every time before it."""
        values = table.values
        names = table.names
        cells = values[:, list(columns)]
        bad_cell = ~(np.abs(cells) <= limit)
        if missing_ok:
            ok = [list(columns).index(c) for c in missing_ok if c in columns]
            nan = np.isnan(cells[:, ok])
            bad_cell[:, ok] &= ~nan
            bad_cell[:, ok[0]] |= nan.all(axis=1)
        bad = np.asarray(bad_cell.any(axis=1))
        late = np.zeros(len(values), dtype=bool)
        if time is not None:
            t = np.where(bad, -np.inf, values[:, time])
            before = np.maximum.accumulate(np.concatenate(([-np.inf], t[:-1])))
            late = ~bad & (t <= before)
        drop = bad | late
        if not drop.any():
            return table
        dropped = np.flatnonzero(drop)
        self.count += len(dropped) - min(SHOWN, len(dropped))
        for row in dropped[:SHOWN]:
            if bad[row]:
                col = int(np.flatnonzero(bad_cell[row])[0])
                name = names[columns[col]]
                self.add(
                    table.lines[row], f"column '{name}': {cells[row, col]:g} is not a finite number in range"
                )
            else:  # a late row: only with a time column
                assert time is not None
                self.add(
                    table.lines[row], f"{names[time]} = {values[row, time]:g} is not after the rows before"
                )
        keep = np.flatnonzero(~drop)
        return replace(table, values=values[keep], lines=table.lines.take(keep))

    def note(self, name: str) -> str:
        """``"FILE: 3 bad rows skipped (--skip-bad-rows, ...): line 12 ('x' is not a number), ..."``; ""
        when none was."""
        if not self.count:
            return ""
        shown = ", ".join(f"line {line} ({problem})" for line, problem in self.found)
        more = f", and {self.count - len(self.found):,} more" if self.count > len(self.found) else ""
        rows = "row" if self.count == 1 else "rows"
        asked = "--skip-bad-rows, or the GUI's 'Skip bad rows'"
        return f"{name}: {self.count:,} bad {rows} skipped ({asked}): {shown}{more}"
