"""Which gyros the Fusion tab fuses: a :class:`~vgyro_gui.gui.widgets.channel_picker.ChannelPicker`
("Fuse n/N") over the recording's gyros, at least 2, and the fusion input narrowed to them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from vgyro_gui.core.fusion.recording_input import FusionInput
from vgyro_gui.gui.widgets.channel_picker import ChannelPicker

#: the virtual gyroscope needs at least this many gyros
MIN_GYROS = 2


def only_gyros(given: FusionInput, indices: Sequence[int]) -> FusionInput:
    """``given`` with the gyros ``indices`` only (itself when that is all of them)."""
    indices = list(indices)
    if indices == list(range(len(given.names))):
        return given
    return replace(given, data=given.data[:, indices], names=tuple(given.names[i] for i in indices))


class FusionChannels(ChannelPicker):
    """The "Fuse n/N" button: tick the gyros to fuse (all by default; never fewer than 2)."""

    def __init__(self, parent=None) -> None:
        super().__init__("Fuse", minimum=MIN_GYROS, parent=parent)
        self.setToolTip("Which gyros the virtual gyroscopes fuse (at least 2)")
        self._recording = None

    def narrow(self, recording, given: FusionInput) -> FusionInput:
        """``given`` (the whole of ``recording``'s fusion input) narrowed to the gyros ticked. A new
        recording offers its gyros, all ticked; the same one keeps the choice."""
        if recording is not self._recording or list(given.names) != self.names:
            self._recording = recording
            self.set_names(given.names)
        return only_gyros(given, self.selected())
