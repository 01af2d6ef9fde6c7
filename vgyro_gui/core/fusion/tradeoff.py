"""The trade-off: each method's static 1-sigma against its bandwidth, over a sweep of bandwidths.

This module holds what the sweep gives (:class:`Tradeoff`) and its bandwidths; the sweep itself is
:func:`vgyro_gui.core.fusion.pipeline.tradeoff_sweep` (it runs the pipeline, which runs it when
``FusionOptions.tradeoff`` is set). It reruns :func:`~vgyro_gui.core.fusion.pipeline.fuse` at each
bandwidth of the sweep with the run's own noise terms and correlation (so only the bandwidth changes),
on the first :data:`SWEEP_MAX_SAMPLES` samples of the record (328 s at 100 Hz; the filters settle within
1 / (2 pi f) = 16 s at the sweep's lowest bandwidth, 0.01 Hz), so that its cost stays bounded on long
records. At a bandwidth where that part is short for it, the 1-sigma rest on few independent samples
(:mod:`.metrics`): those bandwidths are listed as doubtful. A bandwidth that no omega step reaches for
these gyros (a large rate random walk K makes even the smallest step fast), or where the filters have no
steady gain (a K left out: the slow steps never settle), is left out and listed; the others are still
drawn. The paper's VG1 and VG2 (the run's own omega step) are the points
``(vg1_bandwidth_hz, vg1_std)`` and ``(vg2_bandwidth_hz, vg2_std)`` of the run itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the sweep uses at most this many samples from the start of the record
SWEEP_MAX_SAMPLES = 1 << 15
#: the sweep's bandwidths, Hz (those up to 0.4 x Nyquist are used)
SWEEP_HZ = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 20.0, 30.0)
#: the methods on the trade-off plot, keyed as in ``FusionResult.metrics``
SWEEP_KEYS = ("vg1", "vg2", "mean_lowpass", "weighted_mean_lowpass", "full_model")


@dataclass(frozen=True, eq=False)
class Tradeoff:
    """1-sigma (deg/s) of each method (:data:`SWEEP_KEYS`) at each bandwidth (Hz) of ``bandwidths_hz``,
    over the first ``samples`` samples; ``unreachable_hz``: the sweep's bandwidths no omega step reaches (or
    whose filters cannot be computed);
    ``doubtful_hz``: those of ``bandwidths_hz`` where a method's 1-sigma is doubtful
    (``OutputMetrics.doubtful``: too few independent samples for the bandwidth)."""

    bandwidths_hz: np.ndarray
    std: dict[str, np.ndarray]
    samples: int
    unreachable_hz: tuple[float, ...] = ()
    doubtful_hz: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {
            "bandwidths_hz": self.bandwidths_hz.tolist(),
            "std": {key: values.tolist() for key, values in self.std.items()},
            "samples": self.samples,
            "unreachable_hz": list(self.unreachable_hz),
            "doubtful_hz": list(self.doubtful_hz),
        }


def sweep_bandwidths(rate_hz: float) -> np.ndarray:
    """The bandwidths of :data:`SWEEP_HZ` up to 0.4 x Nyquist."""
    return np.array([hz for hz in SWEEP_HZ if hz <= 0.2 * rate_hz])
