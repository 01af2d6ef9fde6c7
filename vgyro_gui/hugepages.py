"""Keep numpy's fresh large arrays from stalling on transparent-hugepage compaction.

numpy asks the kernel for transparent huge pages (``madvise(MADV_HUGEPAGE)``) on every array of
4 MB or more. Where the kernel's THP ``defrag`` policy is synchronous for such regions (``always``,
``madvise`` or ``defer+madvise`` in ``/sys/kernel/mm/transparent_hugepage/defrag``), each first touch of
a 2 MB page may wait for the kernel to compact memory. vgyro's analyses stream through many short-lived
arrays of tens of MB (filter blocks, Allan phases, outputs), so those stalls add up: on this project's
2-core VM (defrag ``madvise``) the fusion of an 8 h x 3 recording took 13.6-22.3 s with numpy's default
and 10.1-10.7 s without the advice, with the same user time and sys time down from 2.4 s to 0.24 s
(``tests/benchmarks/bench_hugepages.py``).

:func:`avoid_compaction_stalls` turns the advice off in such cases, at the import of :mod:`vgyro_gui`,
without importing numpy (``vgyro --help`` stays light): before numpy's import it sets numpy's own
switch, the ``NUMPY_MADVISE_HUGEPAGE`` environment variable (so processes started from this one follow
too); after it, it calls the setter numpy reads that variable into. A variable the user set decides.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

#: the kernel's THP defrag policy (the bracketed word is the active one)
DEFRAG_POLICY = Path("/sys/kernel/mm/transparent_hugepage/defrag")
#: the policies under which a fault in an madvised region compacts memory synchronously
STALLING_POLICIES = frozenset({"always", "madvise", "defer+madvise"})


def active_policy(path: Path = DEFRAG_POLICY) -> str | None:
    """The bracketed (active) word of the kernel's THP defrag policy file, None where there is none."""
    try:
        text = path.read_text(encoding="ascii")
    except (OSError, UnicodeDecodeError):
        return None
    for word in text.split():
        if word.startswith("[") and word.endswith("]"):
            return word[1:-1]
    return None


def avoid_compaction_stalls(path: Path = DEFRAG_POLICY) -> bool:
    """Turn numpy's hugepage advice off where the kernel would compact synchronously for it.

    Returns whether the advice was turned off (or will be, at numpy's import). Nothing changes when
    ``NUMPY_MADVISE_HUGEPAGE`` is set, when the policy cannot be read (not Linux), or when this numpy
    has no switch for it.
    """
    if "NUMPY_MADVISE_HUGEPAGE" in os.environ or active_policy(path) not in STALLING_POLICIES:
        return False
    np = sys.modules.get("numpy")
    if np is None:  # numpy reads the variable when it is imported
        os.environ["NUMPY_MADVISE_HUGEPAGE"] = "0"
        return True
    core = getattr(np, "_core", None) or getattr(np, "core", None)
    switch = getattr(getattr(core, "multiarray", None), "_set_madvise_hugepage", None)
    if switch is None:
        return False
    switch(False)
    return True
