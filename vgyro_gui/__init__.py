"""vgyro: characterise and fuse arrays of MEMS gyroscopes.

The analysis lives in :mod:`vgyro_gui.core` (numpy/scipy/statsmodels only), files in
:mod:`vgyro_gui.io`, serial acquisition in :mod:`vgyro_gui.acquisition`, and the Qt application in
:mod:`vgyro_gui.gui`, the only package that imports Qt.
"""

__version__ = "0.1.0"

from vgyro_gui.hugepages import avoid_compaction_stalls

avoid_compaction_stalls()
