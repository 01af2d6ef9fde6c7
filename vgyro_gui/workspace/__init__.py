"""The workspace: what the three tabs share, as a Qt-free document model.

:class:`~.model.Workspace` holds the open recording and its selection, the Allan analysis and the
noise terms chosen from it (with where they came from), the fusion's parameters and result, and the
live stream's state. It emits an :class:`~.events.Event` when each changes; the tabs are views of it
and their long jobs run in the GUI's workers. Sessions serialise it (:mod:`.session`).

Layer: above ``acquisition`` and ``io`` and ``core``, below ``gui``; no Qt here.
"""
