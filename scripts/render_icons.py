"""Render resources/vgyro.svg to the PNG sizes the desktop entry and Windows/macOS builds use.

Run: ``QT_QPA_PLATFORM=offscreen .venv/bin/python scripts/render_icons.py``
"""

from pathlib import Path

from PySide6.QtCore import Qt
from PySide6.QtGui import QGuiApplication, QImage, QPainter
from PySide6.QtSvg import QSvgRenderer

SIZES = (16, 32, 48, 64, 128, 256, 512)
RESOURCES = Path(__file__).resolve().parent.parent / "resources"


def main() -> None:
    app = QGuiApplication([])  # noqa: F841 - QPainter needs a GUI application
    renderer = QSvgRenderer(str(RESOURCES / "vgyro.svg"))
    for size in SIZES:
        image = QImage(size, size, QImage.Format_ARGB32)
        image.fill(Qt.transparent)
        painter = QPainter(image)
        renderer.render(painter)
        painter.end()
        image.save(str(RESOURCES / "icons" / f"vgyro-{size}.png"))


if __name__ == "__main__":
    main()
