"""Render resources/vgyro.svg to the PNG sizes of the desktop entry, and the Windows icon vgyro.ico.

Run: ``QT_QPA_PLATFORM=offscreen .venv/bin/python scripts/render_icons.py``

The ``.ico`` holds the PNGs themselves (PNG-compressed entries, valid since Windows Vista), so no
imaging library beyond Qt is needed. macOS builds convert ``vgyro-512.png`` (PyInstaller, with Pillow).
"""

import struct
from pathlib import Path

from PySide6.QtCore import Qt
from PySide6.QtGui import QGuiApplication, QImage, QPainter
from PySide6.QtSvg import QSvgRenderer

SIZES = (16, 32, 48, 64, 128, 256, 512)
ICO_SIZES = (16, 32, 48, 64, 128, 256)  # an .ico entry is at most 256 px
RESOURCES = Path(__file__).resolve().parent.parent / "resources"
ICONS = RESOURCES / "icons"


def render_pngs() -> None:
    """Write ``icons/vgyro-SIZE.png`` for every size in :data:`SIZES` (SIZE x SIZE pixels)."""
    renderer = QSvgRenderer(str(RESOURCES / "vgyro.svg"))
    for size in SIZES:
        image = QImage(size, size, QImage.Format_ARGB32)
        image.fill(Qt.transparent)
        painter = QPainter(image)
        renderer.render(painter)
        painter.end()
        image.save(str(ICONS / f"vgyro-{size}.png"))


def ico_bytes(pngs: dict[int, bytes]) -> bytes:
    """An ICO file holding the square PNG images ``pngs`` (size in pixels -> PNG bytes)."""
    header = struct.pack("<HHH", 0, 1, len(pngs))  # reserved, type 1 = icon, image count
    offset = len(header) + 16 * len(pngs)
    directory, payload = b"", b""
    for size, png in sorted(pngs.items()):
        side = size % 256  # 256 px is written as 0
        # width, height, palette colours, reserved, colour planes, bits per pixel, bytes, offset
        directory += struct.pack("<BBBBHHII", side, side, 0, 0, 1, 32, len(png), offset + len(payload))
        payload += png
    return header + directory + payload


def main() -> None:
    app = QGuiApplication([])  # noqa: F841 - QPainter needs a GUI application
    render_pngs()
    pngs = {size: (ICONS / f"vgyro-{size}.png").read_bytes() for size in ICO_SIZES}
    (ICONS / "vgyro.ico").write_bytes(ico_bytes(pngs))


if __name__ == "__main__":
    main()
