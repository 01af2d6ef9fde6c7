"""The Help > About text, with the versions of everything a bug report needs."""

from __future__ import annotations

import platform
from importlib import metadata

from vgyro_gui import __version__

_COMPONENTS = ("PySide6-Essentials", "pyqtgraph", "numpy", "scipy", "statsmodels", "pyserial")


def component_versions() -> dict[str, str]:
    """Installed versions of vgyro's runtime dependencies (``"not installed"`` where absent)."""
    versions = {"vgyro": __version__, "Python": platform.python_version()}
    for name in _COMPONENTS:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    from PySide6 import QtCore

    versions["Qt"] = QtCore.qVersion()
    return versions


def about_text() -> str:
    """Rich text for the About box."""
    rows = "".join(f"<tr><td>{k}</td><td>{v}</td></tr>" for k, v in component_versions().items())
    return (
        "<h3>vgyro</h3><p>Allan deviation, IEEE Std 952 noise terms and Kalman virtual gyroscopes "
        "for arrays of MEMS gyroscopes.</p><table>" + rows + "</table>"
    )
