"""The comparison at equal bandwidth, for docs/fusion.md: every method at 1, 5 and 20 Hz.

Two data sets: the paper's simulated Eq. 20 array (``simulate_paper_array``, 60,000 samples at 100 Hz,
seed 1) and the MIMU4444 board's static stretches (eight MPU-9150 z gyros at 62.5 Hz, NaN between the
stretches; ``scripts/mimu4444_static.py``). For each, ``fuse`` with the defaults (the paper's omega step)
and at each bandwidth with ``--smooth``; prints one Markdown table per data set: each output's 1-sigma,
ARW level, bias-instability level, turntable RMS and bandwidth.

Run: ``.venv/bin/python scripts/bandwidth_table.py`` (a few minutes on 2 cores).
"""

from __future__ import annotations

import sys
import time

from mimu4444_static import static_z

from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse
from vgyro_gui.core.simulation.paper_array import PAPER_RATE_HZ, simulate_paper_array

BANDWIDTHS_HZ = (1.0, 5.0, 20.0)
LABELS = {
    "mean": "plain mean (unfiltered)",
    "vg1": "VG1",
    "vg2": "VG2",
    "mean_lowpass": "plain mean, low-passed",
    "weighted_mean_lowpass": "weighted mean, low-passed",
    "full_model": "full-model VG",
    "vg1_smoothed": "VG1, RTS-smoothed",
    "vg2_smoothed": "VG2, RTS-smoothed",
}


def _num(value: float | None, spec: str = ".3g") -> str:
    return "" if value is None else format(value, spec)


def table(name: str, data, rate_hz: float) -> str:
    """The Markdown table of one data set."""
    rows = [
        f"**{name}**",
        "",
        "| bandwidth | output | 1-sigma deg/s | ARW deg/h^0.5 | BI level deg/h | turntable RMS deg/s |",
        "|---|---|---:|---:|---:|---:|",
    ]
    runs = [("default", FusionOptions(smooth=True))]
    runs += [(f"{hz:g} Hz", FusionOptions(bandwidth_hz=hz, smooth=True)) for hz in BANDWIDTHS_HZ]
    for label, options in runs:
        start = time.perf_counter()
        r = fuse(data, rate_hz, options=options)
        sys.stderr.write(f"{name} {label}: {time.perf_counter() - start:.1f} s\n")
        if label == "default":
            label = f"default: VG1 {r.vg1_bandwidth_hz:.3g} Hz, VG2 {r.vg2_bandwidth_hz:.3g} Hz"
        for key, m in r.metrics.items():
            rows.append(
                f"| {label} | {LABELS[key]} | {m.std:.4e} | {_num(m.arw_deg_rh)} | {_num(m.bi_deg_h)} "
                f"| {_num(m.dynamic_rms)} |"
            )
            label = ""
    return "\n".join(rows) + "\n"


def main() -> int:
    print(table("Paper's simulated Eq. 20 array (60,000 x 3 at 100 Hz, seed 1)",
                simulate_paper_array(60_000, seed=1), PAPER_RATE_HZ))  # fmt: skip
    data, rate = static_z()
    print(table("MIMU4444 static stretches (eight MPU-9150 z gyros at 62.5 Hz, gaps between)", data, rate))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
