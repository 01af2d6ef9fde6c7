"""The workspace: what the three tabs share, as a Qt-free document model.

:class:`~.model.Workspace` holds the open recording (one at a time: opening another resets, in
:meth:`~.model.Workspace.set_recording`, everything that belonged to the previous one), its
selection, the Allan analysis and the noise terms chosen from it (:mod:`.terms`), the fusion result,
and one typed, evented state per tab: :class:`~.allan_state.AllanState`,
:class:`~.fusion_state.FusionState` (the fusion settings, declared once, and the terms and
correlation a run uses) and :class:`~.live_state.LiveState` (the live source, its format and rate,
its frames and growing recording, the host-clock check), and the Allan tab's comparison set
(:class:`~.comparison.Comparison`: other recordings with their own settings and analyses; the
workspace's one recording stays the Fusion tab's). It emits an :class:`~.events.Event` when
each changes; the tabs are views of it, and its long jobs run in the GUI's workers
(``gui.analysis_service``, the tabs' runners). Sessions are a versioned serialisation of these
states (:mod:`.session`, the document is ``io.session``'s).

Layer: above ``acquisition`` and ``io`` and ``core``, below ``gui``; no Qt here.
"""
