# PyInstaller spec: a one-folder build of vgyro (dist/vgyro/vgyro). Build with packaging/build.sh.
# The top-level resources/ folder is mapped to vgyro_gui/resources, where importlib.resources finds it.
from pathlib import Path

root = Path(SPECPATH).resolve().parent

a = Analysis(
    [str(root / "packaging" / "vgyro_entry.py")],
    pathex=[str(root)],
    datas=[(str(root / "resources"), "vgyro_gui/resources")],
    # commands and tabs are imported by name (cli.COMMANDS), which static analysis cannot see
    hiddenimports=[
        "vgyro_gui.commands.gui",
        "vgyro_gui.commands.simulate",
        "vgyro_gui.commands.analyze",
        "vgyro_gui.commands.fuse",
        "vgyro_gui.commands.record",
        "vgyro_gui.commands.serve_sim",
        "vgyro_gui.gui.app",
        "vgyro_gui.gui.main_window",
    ],
    excludes=["tkinter", "PySide6.QtWebEngineCore", "PySide6.Qt3DCore", "matplotlib", "IPython"],
)
pyz = PYZ(a.pure)
exe = EXE(
    pyz,
    a.scripts,
    [],
    exclude_binaries=True,
    name="vgyro",
    console=True,
    icon=str(root / "resources" / "icons" / "vgyro-256.png"),
)
coll = COLLECT(exe, a.binaries, a.datas, name="vgyro")
