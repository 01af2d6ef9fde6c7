"""Gyro arrays built as boards of several IMUs (issue 29): one virtual IMU per board.

- :mod:`.axis_map`: an IMU's axis map to the board frame (``"-y,-x,-z"`` or a 3 x 3 matrix), checked
  to be a rotation;
- :mod:`.board`: the checked board (:class:`~.board.Board` of :class:`~.board.Imu`), and each board
  axis's gyros as weights over a recording's channels (:class:`~.board.AxisChannels`);
- :mod:`.fusion`: the whole fusion once per board axis (:func:`~.fusion.fuse_board`), with the noise
  terms and the correlation of a saved analysis mapped onto each axis;
- :mod:`.summary`: the spread of N, B and K over the IMUs per board axis, and their correlation.

The board frame is the first IMU's. A lever arm (an IMU's position) changes nothing in the angular
rates of a rigid board: every point of a rigid body turns at the same rate. Positions are carried and
reported, never used on the gyros (see ``docs/arrays.md``).
"""
