"""filterpy's textbook Kalman loop with vgyro's rule for missing samples, the reference of the Kalman
tests: a NaN row only predicts; a row with NaN cells updates with the rows of H and R that are left."""

from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter

from vgyro_gui.core.kalman.filter import LinearGaussianModel


def filterpy_with_gaps(model: LinearGaussianModel, Z: np.ndarray):
    """``(kf, states (N, n), covariances (N, n, n))`` of filterpy's predict/update loop over ``Z``."""
    kf = KalmanFilter(dim_x=model.n_states, dim_z=model.n_obs)
    kf.F, kf.Q, kf.H, kf.R = model.F.copy(), model.state_noise.copy(), model.H.copy(), model.R.copy()
    kf.x, kf.P = model.x0.copy(), model.P0.copy()
    xs, Ps = [], []
    for z in Z:
        kf.predict()
        present = np.isfinite(z)
        if present.all():
            kf.update(z)
        elif present.any():
            kf.update(z[present], R=model.R[np.ix_(present, present)], H=model.H[present])
        xs.append(kf.x.copy())
        Ps.append(kf.P.copy())
    return kf, np.array(xs), np.array(Ps)
