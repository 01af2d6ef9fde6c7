"""The wheel carries the bundled resources and the console script, and finds them when installed.

Builds the real wheel offline (``pip wheel --no-deps --no-build-isolation``: hatchling is in the venv).
"""

from __future__ import annotations

import importlib.util
import struct
import subprocess
import sys
import zipfile
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parent.parent
RESOURCES = ROOT / "resources"
ICONS = RESOURCES / "icons"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_size(png: bytes) -> tuple[int, int]:
    """Width and height in pixels from a PNG's IHDR chunk."""
    assert png[:8] == PNG_SIGNATURE and png[12:16] == b"IHDR"
    return struct.unpack(">II", png[16:24])


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The project's wheel, built from the checkout into a temporary folder."""
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index"]
        + ["--disable-pip-version-check", "-q", "-w", str(out), str(ROOT)],
        check=True,
        timeout=120,
    )
    (built,) = out.glob("vgyro-*.whl")
    return built


def test_wheel_holds_every_resource_under_the_package(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = {
        "vgyro_gui/resources/" + p.relative_to(RESOURCES).as_posix()
        for p in RESOURCES.rglob("*")
        if p.is_file()
    }
    assert {
        "vgyro_gui/resources/sample_recording.csv",
        "vgyro_gui/resources/vgyro.svg",
        "vgyro_gui/resources/icons/vgyro-256.png",
    } <= expected
    assert expected <= names, sorted(expected - names)
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]


def test_wheel_declares_the_vgyro_console_script(wheel: Path) -> None:
    archive = zipfile.ZipFile(wheel)
    (entry_points,) = [n for n in archive.namelist() if n.endswith(".dist-info/entry_points.txt")]
    lines = archive.read(entry_points).decode().splitlines()
    section = lines[lines.index("[console_scripts]") + 1 :]
    assert "vgyro = vgyro_gui.cli:main" in [line.strip() for line in section]


def test_unpacked_wheel_finds_resources_inside_itself(wheel: Path, tmp_path: Path) -> None:
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    # -I: isolated (no checkout on sys.path, no user site); only the unpacked wheel is importable
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); from vgyro_gui import assets; "
        "print(assets.resource_path(assets.SAMPLE_RECORDING)); print(assets.resource_path(assets.ICON_SVG))"
    )
    found = subprocess.run(
        [sys.executable, "-I", "-c", code, str(site)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    ).stdout.split()
    assert [Path(p) for p in found] == [
        site / "vgyro_gui" / "resources" / "sample_recording.csv",
        site / "vgyro_gui" / "resources" / "vgyro.svg",
    ]
    assert Path(found[0]).read_bytes() == (RESOURCES / "sample_recording.csv").read_bytes()


def test_png_icons_are_square_at_their_named_size() -> None:
    sizes = sorted(int(p.stem.split("-")[1]) for p in ICONS.glob("vgyro-*.png"))
    assert sizes == [16, 32, 48, 64, 128, 256, 512]
    for size in sizes:
        assert png_size((ICONS / f"vgyro-{size}.png").read_bytes()) == (size, size)


def test_windows_ico_holds_the_pngs_from_16_to_256_px() -> None:
    ico = (ICONS / "vgyro.ico").read_bytes()
    reserved, kind, count = struct.unpack("<HHH", ico[:6])
    assert (reserved, kind) == (0, 1)
    sides = []
    for i in range(count):
        entry = ico[6 + 16 * i : 22 + 16 * i]
        width, height, _, _, _, bpp, length, offset = struct.unpack("<BBBBHHII", entry)
        png = ico[offset : offset + length]
        side = width or 256
        assert (width, height, bpp) == (height, width, 32)
        assert png_size(png) == (side, side)
        assert png == (ICONS / f"vgyro-{side}.png").read_bytes()
        sides.append(side)
    assert sides == [16, 32, 48, 64, 128, 256]


def test_install_desktop_puts_entry_and_icons_in_the_user_data_dir(tmp_path: Path) -> None:
    exe = tmp_path / "vgyro app" / "vgyro"  # a space in the folder: Exec must quote it
    exe.parent.mkdir()
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    data = tmp_path / "share"
    script = ROOT / "packaging" / "install-desktop.sh"
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path), "XDG_DATA_HOME": str(data)}
    subprocess.run(["bash", str(script), str(exe)], env=env, check=True, capture_output=True, timeout=60)
    entry = (data / "applications" / "vgyro.desktop").read_text().splitlines()
    assert f'Exec="{exe}" gui %f' in entry and "Icon=vgyro" in entry
    for size in (16, 48, 256, 512):
        installed = data / "icons" / "hicolor" / f"{size}x{size}" / "apps" / "vgyro.png"
        assert png_size(installed.read_bytes()) == (size, size)
    assert (data / "icons" / "hicolor" / "scalable" / "apps" / "vgyro.svg").is_file()

    subprocess.run(["bash", str(script), "--uninstall"], env=env, check=True, capture_output=True)
    assert not list(data.rglob("vgyro*"))


def load_frozen_entry() -> ModuleType:
    """packaging/vgyro_entry.py (a script, not a module of the package) imported from its path."""
    spec = importlib.util.spec_from_file_location("vgyro_entry", ROOT / "packaging" / "vgyro_entry.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_frozen_entry_opens_the_window_without_arguments_or_with_a_file(tmp_path: Path) -> None:
    frozen_argv = load_frozen_entry().frozen_argv
    recording = tmp_path / "run.csv"
    recording.write_text("t,gyro1\n0,0\n")
    assert frozen_argv([]) == ["gui"]
    assert frozen_argv(["-psn_0_1234"]) == ["gui"]
    assert frozen_argv([str(recording), "--tab", "allan"]) == ["gui", str(recording), "--tab", "allan"]
    assert frozen_argv(["analyze", str(recording), "--json"]) == ["analyze", str(recording), "--json"]
    assert frozen_argv(["--version"]) == ["--version"]
    assert frozen_argv(["analyse"]) == ["analyse"]  # a typo stays a typo: the CLI reports it
