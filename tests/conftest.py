"""Shared fixtures. GUI tests run under Xvfb (make test); the reference data lives in ../shared."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

PROJECT_ROOT = Path(__file__).resolve().parent.parent
REFERENCE_DIR = PROJECT_ROOT.parent / "shared" / "reference"


@pytest.fixture
def reference_dir() -> Path:
    """``../shared/reference`` (Stable32 results); the test skips where it is absent."""
    if not REFERENCE_DIR.is_dir():
        pytest.skip(f"reference data not found at {REFERENCE_DIR}")
    return REFERENCE_DIR


@pytest.fixture(autouse=True)
def _isolated_settings(tmp_path_factory, monkeypatch):
    """Keep QSettings and other per-user state of tests out of the real home directory."""
    home = tmp_path_factory.mktemp("home")
    monkeypatch.setenv("XDG_CONFIG_HOME", str(home / "config"))
    monkeypatch.setenv("HOME", str(home))
    os.environ.setdefault("QT_QPA_PLATFORM", "xcb")


@pytest.fixture
def small_filesystem(tmp_path):
    """A 64 kB tmpfs at ``tmp_path / 'disk'``, unmounted afterwards; the test is skipped with the reason
    where mounting is not allowed (it needs root or CAP_SYS_ADMIN)."""
    folder = tmp_path / "disk"
    folder.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)], capture_output=True, text=True
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {mounted.stderr.strip() or 'mount failed'}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=False)
        if subprocess.run(["mountpoint", "-q", str(folder)]).returncode == 0:
            subprocess.run(["umount", "-l", str(folder)], check=False)


@pytest.fixture
def full_filesystem(small_filesystem):
    """:func:`small_filesystem` filled to the last byte: every write there fails with ENOSPC (a real
    full disk, not the machine's own ``/dev/full``)."""
    try:
        with open(small_filesystem / "filler", "wb") as filler:
            while True:
                filler.write(b"\0" * 4096)
                filler.flush()
    except OSError:
        pass
    return small_filesystem
