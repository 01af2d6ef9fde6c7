"""The Acquisition tab: ``tab.AcquisitionTab`` with its source, status and record panels and the
live plots. The live session it drives (source, ring buffer, recorder) is Qt-free, in
:mod:`vgyro_gui.acquisition.live_session`."""
