# PyInstaller spec: a one-folder build of vgyro (dist/vgyro/vgyro). Build with packaging/build.sh.
# The top-level resources/ folder is mapped to vgyro_gui/resources, where importlib.resources finds it.
import sys
from pathlib import Path

from PyInstaller.utils.hooks import collect_submodules, copy_metadata

root = Path(SPECPATH).resolve().parent
icons = root / "resources" / "icons"

# Windows wants an .ico; macOS converts the PNG to .icns (needs Pillow); Linux ignores the exe icon
# and uses the desktop entry's (packaging/README.md).
if sys.platform == "win32":
    icon = [str(icons / "vgyro.ico")]
elif sys.platform == "darwin":
    icon = [str(icons / "vgyro-512.png")]
else:
    icon = None

# Help > About reads the versions of these distributions with importlib.metadata.
components = ["PySide6-Essentials", "pyqtgraph", "numpy", "scipy", "statsmodels", "pyserial"]

a = Analysis(
    [str(root / "packaging" / "vgyro_entry.py")],
    pathex=[str(root)],
    datas=[(str(root / "resources"), "vgyro_gui/resources")]
    + [m for name in components for m in copy_metadata(name)],
    # cli.py imports each subcommand by name (importlib), which static analysis cannot follow
    hiddenimports=collect_submodules("vgyro_gui"),
    # Optional imports of numpy/scipy/pandas/statsmodels that vgyro never reaches (documentation,
    # image and web tooling, test runners): about 70 MB.
    excludes=[
        "tkinter", "matplotlib", "IPython", "PIL", "sphinx", "docutils", "babel", "jinja2", "pygments",
        "requests", "numpydoc", "pytest", "hypothesis", "PyInstaller",
    ],
)
pyz = PYZ(a.pure)
exe = EXE(
    pyz,
    a.scripts,
    [],
    exclude_binaries=True,
    name="vgyro",
    console=True,  # vgyro is also a command line (analyze, fuse, record): keep stdout/stderr
    # Windows: hide the console window when started from Explorer or the Start menu (the program owns
    # it), keep it when started from a terminal
    hide_console="hide-early" if sys.platform == "win32" else None,
    icon=icon,
)
coll = COLLECT(exe, a.binaries, a.datas, name="vgyro")
if sys.platform == "darwin":
    app = BUNDLE(coll, name="vgyro.app", icon=icon[0], bundle_identifier="org.vgyro.vgyro")
