"""The Qt application (PySide6 + pyqtgraph). The only package that may import Qt."""
