"""The analysis: numpy, scipy and statsmodels only. No Qt, no file or device I/O.

Subpackages by topic:

- :mod:`.allan`: the Allan deviation, noise identification, confidence bounds, AVAR covariance;
- :mod:`.noise`: the IEEE Std 952 terms, their fits and tau ranges;
- :mod:`.kalman`: linear Gaussian models and the Kalman filter;
- :mod:`.fusion`: the virtual gyroscopes (models, ARMA, pipeline, dynamic check);
- :mod:`.simulation`: simulated gyros and the paper's data;
- :mod:`.array`: array boards of several IMUs (axis maps, fusion and summary per board axis);

and, at this level, :mod:`.preprocess` (units, detrending), :mod:`.correlation`, :mod:`.analysis`
(the per-recording analysis that the CLI and the GUI share; the fusion's is
:mod:`.fusion.recording_input`), :mod:`.recording` (the :class:`~.recording.Recording`, its gaps
and clock: core's data types, which :mod:`vgyro_gui.io` builds), :mod:`.characterisation` (the record's
facts and each gyro's flags that the batch summary and the report print), :mod:`.palette` (the gyros'
colours, Qt-free) and :mod:`.progress`.

The names below are the curated public API, importable as ``from vgyro_gui.core import X``. They are
loaded on first use, so ``import vgyro_gui.core.progress`` stays cheap.
"""

from __future__ import annotations

import importlib

_PUBLIC = {
    "allan_deviation": "vgyro_gui.core.allan",
    "AllanResult": "vgyro_gui.core.allan",
    "tau_grid": "vgyro_gui.core.allan",
    "TERMS": "vgyro_gui.core.noise.terms",
    "NoiseTerms": "vgyro_gui.core.noise.terms",
    "Coefficient": "vgyro_gui.core.noise.terms",
    "TauRange": "vgyro_gui.core.noise.segments",
    "fit_joint": "vgyro_gui.core.noise.fit",
    "fit_range": "vgyro_gui.core.noise.fit",
    "AnalysisSettings": "vgyro_gui.core.analysis",
    "analyze_recording": "vgyro_gui.core.analysis",
    "analyze_array": "vgyro_gui.core.analysis",
    "fuse_recording": "vgyro_gui.core.fusion.recording_input",
    "LinearGaussianModel": "vgyro_gui.core.kalman",
    "run_filter": "vgyro_gui.core.kalman",
    "StreamingFilter": "vgyro_gui.core.kalman",
    "conventional_model": "vgyro_gui.core.fusion",
    "arma_model": "vgyro_gui.core.fusion",
    "fuse": "vgyro_gui.core.fusion.pipeline",
    "FusionOptions": "vgyro_gui.core.fusion.pipeline",
    "FusionResult": "vgyro_gui.core.fusion.pipeline",
    "GyroNoise": "vgyro_gui.core.simulation.gyro_array",
    "simulate_array": "vgyro_gui.core.simulation.gyro_array",
    "correlation_matrix": "vgyro_gui.core.correlation",
    "detrend": "vgyro_gui.core.preprocess",
    "Cancelled": "vgyro_gui.core.progress",
    "Recording": "vgyro_gui.core.recording",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> object:
    if name not in _PUBLIC:
        raise AttributeError(f"module 'vgyro_gui.core' has no attribute {name!r}")
    return getattr(importlib.import_module(_PUBLIC[name]), name)


def __dir__() -> list[str]:
    return __all__
