"""The virtual gyroscopes.

- :mod:`.models`: the paper's conventional (Eq. 7-12) and ARMA (Eq. 20-25) state-space models and
  their covariances in the filter's units;
- :mod:`.arma`: ARMA fitting and order selection on VG1's output;
- :mod:`.terms`: the noise terms a fusion uses, estimated or given;
- :mod:`.pipeline`: ``fuse()``, the whole VG1 + VG2 run with its metrics (the CLI and the GUI both
  use it);
- :mod:`.dynamic`: the turntable check under motion;
- :mod:`.comparison` and :mod:`.comparison_job`: the outputs at equal bandwidth (issue 18), and the job
  that runs them with the gyros' Allan deviations and their dynamic RMS.

The public contracts ``conventional_model`` and ``arma_model`` are re-exported here.
"""

from vgyro_gui.core.fusion.models import (
    arma_model,
    arw_covariance,
    conventional_model,
    omega_var_from_std,
    rrw_covariance,
)

__all__ = ["arma_model", "arw_covariance", "conventional_model", "omega_var_from_std", "rrw_covariance"]
