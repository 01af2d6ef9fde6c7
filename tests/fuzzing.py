"""Shared by the fuzz tests: the in-process CLI runner that turns every warning into a failure and
every run longer than :data:`HANG_S` into a hang, hostile JSON documents (a valid document with one
part replaced by anything JSON can hold: booleans, huge or tiny numbers, NaN, deep nesting, ragged
lists, strings; or deleted; or behind a UTF-8 BOM), and :data:`OUTCOMES`, the tally of every case
run (ok, clean error, traceback, hang, data lost) that the reliability report quotes. Loaded as a
plugin it prints the tally after the run::

    PYTHONPATH=.:tests xvfb-run -a pytest -p fuzzing tests/gui/test_session_fuzz.py tests/*/test_fuzz_*.py
"""

from __future__ import annotations

import copy
import json
import os
import signal
import warnings
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from vgyro_gui.cli import main

#: VGYRO_FUZZ_SCALE=k runs k times the examples (a deeper sweep by hand; the suite runs 1)
SCALE = max(1, int(os.environ.get("VGYRO_FUZZ_SCALE", "1")))
#: the settings of every fuzz test (examples chosen per test to stay near 15 s)
FUZZ = settings(
    max_examples=20 * SCALE,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,
)


def fuzz_settings(examples: int) -> settings:
    """:data:`FUZZ` with ``examples`` examples (times :data:`SCALE`)."""
    return settings(FUZZ, max_examples=examples * SCALE)


#: every fuzz case's outcome: "ok", "clean error", "traceback", "hang", "data lost"
OUTCOMES: Counter[str] = Counter()
#: a case that runs longer than this is a hang, s (the slowest fuzz case takes about 2 s)
HANG_S = 60.0


class Hang(BaseException):
    """Raised in a case that ran longer than :data:`HANG_S` (a BaseException: no handler swallows it)."""


@contextmanager
def time_limit(seconds: float = HANG_S) -> Iterator[None]:
    """Raise :class:`Hang` in the block when it runs longer than ``seconds`` (SIGALRM, main thread)."""

    def expire(signum, frame):
        raise Hang(f"ran longer than {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@contextmanager
def tallied() -> Iterator[None]:
    """Count the block's outcome in :data:`OUTCOMES`: a DataError is a clean error, any other
    exception a traceback, :class:`Hang` a hang (all re-raised: the test fails)."""
    from vgyro_gui.errors import VgyroError

    try:
        with time_limit():
            yield
    except VgyroError:
        OUTCOMES["clean error"] += 1
        raise
    except Hang:
        OUTCOMES["hang"] += 1
        raise
    except Exception:
        OUTCOMES["traceback"] += 1
        raise
    OUTCOMES["ok"] += 1


def run_cli(args: list[str], capsys) -> int:
    """``vgyro`` in process: exit 0, or 2 with one ``error:`` line; any warning raises instead."""
    return run_cli_output(args, capsys)[0]


def run_cli_output(args: list[str], capsys) -> tuple[int, str]:
    """:func:`run_cli`'s exit code, and what it wrote to stderr."""
    try:
        with time_limit(), warnings.catch_warnings():
            warnings.simplefilter("error")
            with np.errstate(all="warn", under="ignore"):
                code = main(args)
    except Hang:
        OUTCOMES["hang"] += 1
        raise
    except BaseException:
        OUTCOMES["traceback"] += 1
        raise
    out, err = capsys.readouterr()
    clean = code == 0 or (code == 2 and err.startswith("error: ") and err.count("\n") == 1)
    OUTCOMES[("ok" if code == 0 else "clean error") if clean else "traceback"] += 1
    assert code in (0, 2), err
    if code == 2:
        assert err.startswith("error: ") and err.count("\n") == 1, err
    return code, err


#: numbers a hand-edited or corrupted file may hold where a small one belongs
ODD_NUMBERS = [0, -1, 1e-300, 5e-324, 2**31, 2**40, 2**62, 10**30, 1e300, 1e308, -1e308, 0.5, True, False]

json_values = st.recursive(
    st.one_of(
        st.none(),
        st.sampled_from(ODD_NUMBERS),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(),
        st.text(max_size=8),
    ),
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=12,
)


def _paths(document, prefix=()):
    """Every (path, value) in a JSON document, containers included."""
    yield prefix, document
    if isinstance(document, dict):
        for key, value in document.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(document, list):
        for index, value in enumerate(document):
            yield from _paths(value, (*prefix, index))


@st.composite
def hostile_text(draw, valid: dict) -> bytes:
    """The bytes of ``valid`` with one hostile change (or none)."""
    document = copy.deepcopy(valid)
    paths = [path for path, _ in _paths(document) if path]
    change = draw(st.sampled_from(["replace", "replace", "replace", "delete", "deep", "none", "bom"]))
    if change in ("replace", "delete"):
        path = draw(st.sampled_from(paths))
        parent = document
        for key in path[:-1]:
            parent = parent[key]
        if change == "delete":
            del parent[path[-1]]
        else:
            parent[path[-1]] = draw(json_values)
    text = json.dumps(document)  # NaN and Infinity appear as such: not JSON, must be refused
    if change == "deep":
        depth = draw(st.sampled_from([70, 1000, 100_000]))
        text = text[:-1] + ', "deep": ' + "[" * depth + "]" * depth + "}"
    data = text.encode("utf-8")
    return b"\xef\xbb\xbf" + data if change == "bom" else data


def pytest_terminal_summary(terminalreporter) -> None:
    """With ``-p fuzzing`` (the reliability sweep): print :data:`OUTCOMES` after the run."""
    if OUTCOMES:
        cases = sum(OUTCOMES.values())
        counts = ", ".join(
            f"{kind} {OUTCOMES[kind]}" for kind in ("ok", "clean error", "traceback", "hang", "data lost")
        )
        terminalreporter.write_line(f"fuzz cases run: {cases} ({counts})")
