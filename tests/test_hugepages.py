"""numpy's hugepage advice is turned off only where the kernel's THP defrag policy stalls on it."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from vgyro_gui.hugepages import STALLING_POLICIES, active_policy, avoid_compaction_stalls

SWITCH = np._core.multiarray._set_madvise_hugepage  # returns the previous setting


def policy_file(tmp_path, text):
    path = tmp_path / "defrag"
    path.write_text(text)
    return path


def test_the_active_policy_is_the_bracketed_word(tmp_path):
    assert active_policy(policy_file(tmp_path, "always defer defer+madvise [madvise] never\n")) == "madvise"
    assert active_policy(policy_file(tmp_path, "[defer+madvise] never")) == "defer+madvise"
    assert active_policy(tmp_path / "absent") is None


@pytest.mark.parametrize(("text", "turned_off"), [("always [madvise] never", True), ("[defer] never", False),
                                                  ("always defer [never]", False)])  # fmt: skip
def test_the_advice_goes_off_only_under_a_stalling_policy(tmp_path, monkeypatch, text, turned_off):
    monkeypatch.delenv("NUMPY_MADVISE_HUGEPAGE", raising=False)
    before = SWITCH(True)
    try:
        assert avoid_compaction_stalls(policy_file(tmp_path, text)) is turned_off
        assert SWITCH(True) is not turned_off  # the setting it left
    finally:
        SWITCH(before)


def test_numpys_own_switch_still_decides(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMPY_MADVISE_HUGEPAGE", "1")
    before = SWITCH(True)
    try:
        assert avoid_compaction_stalls(policy_file(tmp_path, "always [madvise] never")) is False
        assert SWITCH(True) is True
    finally:
        SWITCH(before)


def test_importing_vgyro_first_sets_numpys_variable_and_numpy_follows_it():
    code = (
        "import sys, vgyro_gui, os; assert 'numpy' not in sys.modules; import numpy; "
        "print(os.environ.get('NUMPY_MADVISE_HUGEPAGE'), numpy._core.multiarray._set_madvise_hugepage(True))"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMPY_MADVISE_HUGEPAGE"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    stalls = active_policy() in STALLING_POLICIES
    assert out.stdout.split() == (["0", "False"] if stalls else ["None", "True"])
