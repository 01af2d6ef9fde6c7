"""The accelerometers' part of the result documents (``vgyro analyze --json`` and ``--csv``).

An accelerometer analysis is a ``RecordingAnalysis`` of the accelerometer axes in m/s^2
(:func:`vgyro_gui.core.analysis.analyze_channels`), its terms fitted under the gyro's names. Here
they get their IEEE Std 1293 names and units (:data:`vgyro_gui.core.channel_kinds.ACCELEROMETER`):
``quantization`` m/s, ``velocity_random_walk`` m/s/h^0.5, ``bias_instability`` mg,
``acceleration_random_walk`` m/s/h^1.5, ``acceleration_ramp`` m/s/h^2. Every other key is the gyros':
``allan`` {tau_s, adev, lo, hi, n} and ``joint_fit`` (``model_adev``) in m/s^2. The coefficient CSV's
accelerometer rows are :func:`vgyro_gui.io.results.coefficient_rows`' (``CoefficientExport.accels``).
"""

from __future__ import annotations

from typing import Any, cast

from vgyro_gui.core.channel_kinds import ACCELEROMETER
from vgyro_gui.core.noise.fit import FILTER_KEY
from vgyro_gui.io.results import analysis_to_json


def accelerometer_json(result) -> dict[str, object]:
    """The keys an accelerometer analysis adds to the ``--json`` document: ``accelerometers`` (a list
    shaped as ``gyros``, each with its ``unit`` "m/s^2" and its ``notes``), ``accelerometer_correlation``,
    ``accelerometer_data_quality`` (gaps, spikes and stuck samples of the axes), ``accelerometer_notes``."""
    document = analysis_to_json(result)
    entries = cast("list[dict[str, Any]]", document["gyros"])
    for entry, g in zip(entries, result.gyros):
        coefficients = {k: c.to_dict() for k, c in ACCELEROMETER.coefficients(g.joint.terms).items()}
        entry["coefficients"] = {**coefficients, FILTER_KEY: entry["coefficients"][FILTER_KEY]}
        for item in entry["segments"]:
            item["term"] = ACCELEROMETER.term_name(item["term"])
        for fit, item in zip(g.range_fits, entry["range_fits"]):
            item["term"] = ACCELEROMETER.term_name(fit.term)
            item["coefficient"] = ACCELEROMETER.coefficient(fit.term, fit.coefficient).to_dict()
        entry["unit"] = ACCELEROMETER.unit
        entry["notes"] = list(g.notes)
    return {
        "accelerometers": entries,
        "accelerometer_correlation": document["correlation"],
        "accelerometer_data_quality": document.get("data_quality"),
        "accelerometer_notes": document["notes"],
    }
