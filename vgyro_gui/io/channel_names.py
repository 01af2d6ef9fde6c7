"""Channel names that survive the files vgyro writes.

A name enters vgyro from a CSV header, a frame description, an ``.npz``'s ``names``, a saved analysis
(``--params``, ``simulate --params``), and leaves it in every recording, ``fuse --output`` and export.
The rule here is the round trip: a gyro's name is accepted where it enters only if a file vgyro
writes, read back by vgyro, holds it as the same gyro under the same name. So a name is refused when

- it would break the text of the file: blank, a delimiter vgyro writes (``,`` or a tab), a line break
  or other control character, a quote, a leading ``#`` (a comment line), or spaces around it (the
  reader strips them);
- the header would give it another role (:func:`~vgyro_gui.io.column_roles.assign_roles` decides, as
  for every file read): ``t``, ``host_t``, a frame counter (``seq``, ``counter``), a time (``time``,
  ``stamp``, ``Zeit [s]``), an accelerometer, temperature or magnetometer (``acc*``, ``temp*``,
  ``mag*``, ``a_x``), a magnitude or a clipping counter (left out);
- it declares a unit (``gx [rad/s]``, ``gx_dps``): the file's ``units`` line says the unit, and a
  reader would take the name's instead;
- it repeats another name ignoring case (a header compares names that way).

No file access here: names in, the reason out (None when the name is fine).
"""

from __future__ import annotations

from collections.abc import Iterable

from vgyro_gui.errors import DataError
from vgyro_gui.io.column_roles import assign_roles

#: what a channel name may not hold: it would break the text files vgyro writes (a header cell)
_NAME_BREAKERS = {",": "a comma", "\t": "a tab", '"': "a quote", "'": "a quote"}


def column_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a column of the text files vgyro writes (blank, a delimiter, a quote,
    a control character such as a line break, a leading ``#``, spaces around it), or None."""
    if not name.strip():
        return "a channel name must not be blank"
    if any(ord(char) < 32 or ord(char) == 127 for char in name if char != "\t"):
        return "a channel name must not hold a line break or another control character"
    for char, what in _NAME_BREAKERS.items():
        if char in name:
            return f"a channel name must not hold {what} (it would break the CSV header)"
    if name != name.strip():
        return "a channel name must not begin or end with a space (the reader strips it)"
    if name.startswith("#"):
        return "a channel name must not begin with '#' (the line would read as a comment)"
    return None


def gyro_name_problem(name: str) -> str | None:
    """Why ``name`` cannot name a gyro in the files vgyro writes and reads back (see the module's
    rule), or None. Repeats are :func:`repeated_name`'s."""
    if (problem := column_name_problem(name)) is not None:
        return problem
    roles = assign_roles(["t", name])
    what = None
    if name.lower() == "t" or 1 in (roles.host_time, roles.seq, roles.time):
        what = "a time or frame-counter column (t, host_t, seq, counter)"
    elif 1 in roles.aux:
        what = "an accelerometer, temperature or magnetometer channel (acc*, temp*, mag*, a_x)"
    elif roles.gyros != [1]:
        left_out = next(note for note in roles.notes if "left out" in note)
        why = left_out.split("(", 1)[-1].rstrip(")").split(";")[0]
        what = f"a column left out ({why})"
    if what is not None:
        return f"a gyro named {name!r} would be read back as {what}; rename it"
    if roles.gyro_units != [None]:
        return (
            f"a gyro name must not declare a unit ({name!r} says {roles.gyro_units[0]}): the file's "
            "units line says it, and a reader would take the name's"
        )
    return None


def repeated_name(names: Iterable[str]) -> str | None:
    """The first of ``names`` that repeats an earlier one ignoring case, or None."""
    seen: set[str] = set()
    for name in names:
        if name.lower() in seen:
            return name
        seen.add(name.lower())
    return None


def check_gyro_names(names: Iterable[str], where: str) -> None:
    """Raise DataError ``"{where}: ..."`` naming the first gyro name that would not survive a file
    vgyro writes (:func:`gyro_name_problem`) or that repeats another ignoring case."""
    names = list(names)
    for name in names:
        if (problem := gyro_name_problem(name)) is not None:
            raise DataError(f"{where}: gyro {name!r}: {problem}")
    if (again := repeated_name(names)) is not None:
        raise DataError(f"{where}: the gyro name {again!r} repeats another (case is ignored)")


def writable_gyro_names(
    names: Iterable[str], taken: Iterable[str] = ()
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names under which the gyros ``names`` can be written to a file vgyro reads back as the same
    gyros, and a note for each one renamed: a name that would not survive (:func:`gyro_name_problem`,
    e.g. PX4's ``gyro_rad[0]``, whose ``_rad`` a reader takes for a unit after the rates were
    converted) or that repeats a name of ``taken`` or an earlier one (ignoring case) becomes
    ``gyro{i}`` (1-based position; ``_2``, ``_3`` ... appended while that is taken too)."""
    names = list(names)
    used = {name.lower() for name in taken}
    kept: list[str | None] = []
    for name in names:  # first the names that survive as they are
        if gyro_name_problem(name) is None and name.lower() not in used:
            kept.append(name)
            used.add(name.lower())
        else:
            kept.append(None)
    written: list[str] = []
    notes: list[str] = []
    for i, (name, keep) in enumerate(zip(names, kept, strict=True), start=1):
        if keep is None:
            keep, k = f"gyro{i}", 1
            while keep.lower() in used:
                k += 1
                keep = f"gyro{i}_{k}"
            used.add(keep.lower())
            notes.append(f"column {keep} is the input's gyro {name!r} (renamed so that the file reads back)")
        written.append(keep)
    return tuple(written), tuple(notes)
