"""Which Imu topic of a ROS bag to open, asked when the bag has several (:func:`ask_topic`)."""

from __future__ import annotations

from PySide6.QtWidgets import QDialog, QDialogButtonBox, QLabel, QListWidget, QVBoxLayout, QWidget

from vgyro_gui.errors import DataError

CANCELLED = object()
"""What :func:`ask_topic` returns when the user cancels."""


class TopicDialog(QDialog):
    """A list of the bag's Imu topics, "all of them, aligned by stamps" first."""

    def __init__(self, path: str, topics: tuple[str, ...], parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setWindowTitle("Open ROS bag")
        self.topics = topics
        self.choices = QListWidget()
        self.choices.addItem(f"All {len(topics)} topics, as one array aligned by stamps")
        self.choices.addItems(list(topics))
        self.choices.setCurrentRow(0)
        self.choices.itemDoubleClicked.connect(self.accept)
        buttons = QDialogButtonBox(QDialogButtonBox.Open | QDialogButtonBox.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        layout = QVBoxLayout(self)
        label = QLabel(f"{path} has {len(topics)} sensor_msgs/Imu topics. Which one to analyse?")
        label.setWordWrap(True)
        layout.addWidget(label)
        layout.addWidget(self.choices)
        layout.addWidget(buttons)

    def chosen(self) -> list[str]:
        """The topics the selection stands for."""
        row = self.choices.currentRow()
        return list(self.topics) if row <= 0 else [self.topics[row - 1]]


def ask_topic(parent: QWidget | None, path: str):
    """The topic list to open ``path`` with: None for a file that is not a bag, a bag with at most one
    Imu topic, or one that cannot be read (the loader then says why); else the user's choice, or
    :data:`CANCELLED`."""
    from vgyro_gui.io.rosbag import imu_topics, is_bag

    if not is_bag(path):
        return None
    try:
        topics = imu_topics(path)
    except DataError:
        return None
    if len(topics) < 2:
        return None
    dialog = TopicDialog(path, topics, parent)
    if dialog.exec() != QDialog.Accepted:
        return CANCELLED
    return dialog.chosen()
