"""The facts and flags a characterisation reads from an analysis (the summary and the report share them)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.faulty_recording import NAMES, RATE, faulty_rates
from vgyro_gui.core.analysis import AnalysisSettings, analyze_array, analyze_recording
from vgyro_gui.core.characterisation import characterise
from vgyro_gui.core.recording import Gap, Recording


@pytest.fixture(scope="module")
def recording():
    t, x = faulty_rates()
    return Recording(None, t, x, NAMES, RATE, gaps=(Gap(2000, t[1999], t[2000], 100),))


def test_static_segment_leaves_the_motion_out_and_says_so(recording):
    item = characterise("faulty", recording, analyze_recording(recording, AnalysisSettings(segment="static")))
    f = item.facts
    motion = item.analysis.quality.motion
    assert f.motion_stretches == motion.count == 1 and f.motion_left_out
    assert f.samples_used == recording.samples - motion.moving_rows
    assert f.motion_s == pytest.approx(recording.t[motion.stops[0] - 1] - recording.t[motion.starts[0]])
    assert (f.gaps, f.missing_samples, f.longest_gap_s, f.span_samples) == (1, 100, 1.0, 8000)
    assert (f.t_first_s, f.t_last_s, f.span_s) == (0.0, recording.t[-1], 80.0)
    assert [fl.spikes for fl in item.flags] == [0, 1, 0]
    assert [(fl.stuck_clipped, fl.stuck_samples) for fl in item.flags] == [(False, 0), (False, 0), (True, 40)]
    for g, fl in zip(item.analysis.gyros, item.flags):
        assert fl.rejected == g.joint.rejected and fl.outside_band == (not np.all(g.joint.in_band))
        assert fl.doubtful == (fl.rejected or fl.outside_band or fl.stuck_clipped)
        assert len(fl.words()) == sum(
            map(bool, (fl.rejected, fl.outside_band, fl.stuck_clipped, fl.bounds, fl.left_out))
        )


def test_an_analysis_without_its_recording_quality_is_refused(recording):
    bare = analyze_array(recording.gyros, RATE, NAMES)
    with pytest.raises(ValueError, match="analyze_recording"):
        characterise("x", recording, bare)
