"""Bundled resources (icon, sample recording), found with importlib.resources.

In a wheel or a frozen build the top-level ``resources/`` folder is mapped into the package as
``vgyro_gui/resources``; in a source checkout (editable install) it sits beside the package.
"""

from __future__ import annotations

from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

SAMPLE_RECORDING = "sample_recording.csv"
ICON_SVG = "vgyro.svg"


def resource(name: str) -> Traversable:
    """The bundled resource ``name`` (a file or a folder); raises FileNotFoundError naming where it looked."""
    packaged = resources.files("vgyro_gui") / "resources" / name
    if packaged.is_file() or packaged.is_dir():
        return packaged
    checkout = Path(__file__).resolve().parent.parent / "resources" / name
    if checkout.is_file() or checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"bundled resource {name!r} not found in the package or at {checkout}")


def resource_path(name: str) -> Path:
    """A filesystem path of the bundled resource ``name`` (resources are plain files in every build)."""
    return Path(str(resource(name)))
