"""The Acquisition tab: ``tab.AcquisitionTab`` with its source, status and record panels and the
live plots (``live_plots``: ``curve_bundle``, ``curve_image``, ``time_axis``). The live session it
drives (source, ring buffer, recorder) is Qt-free, in :mod:`vgyro_gui.acquisition.live_session`,
started off the GUI thread by ``session_starter``."""
