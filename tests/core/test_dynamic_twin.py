"""The dynamic check's turntable run as a twin record beside each filter's own pass (issue 32): the
twin's states are those of a filter of its own over it (the gains depend on the model and the missing
cells only), with and without gaps, however the stream is cut; ``fuse``'s dynamic check equals the
check run on its own (the filters over the turntable run, then the comparison channels)."""

from __future__ import annotations

import numpy as np
import pytest
from test_kalman import arma_matrices, gyro_data, relative_difference

from vgyro_gui.core.fusion.channels import KalmanChannel, MeanChannel, Twin, run_channel
from vgyro_gui.core.fusion.comparison import SteadyLowPass
from vgyro_gui.core.fusion.dynamic import dynamic_check, turntable_run
from vgyro_gui.core.fusion.pipeline import FusionOptions, fuse
from vgyro_gui.core.kalman.filter import StreamingFilter
from vgyro_gui.core.simulation.paper_array import simulate_paper_array

RATE = 100.0


def with_gaps(data: np.ndarray) -> np.ndarray:
    """Single missing rows, a 1 s burst and a few missing cells."""
    gapped = data.copy()
    rng = np.random.default_rng(4)
    gapped[rng.choice(len(data), len(data) // 100, replace=False)] = np.nan
    gapped[3_000:3_100] = np.nan
    gapped[rng.choice(len(data), 20, replace=False), 1] = np.nan
    return gapped


@pytest.mark.parametrize("gaps", [False, True])
def test_a_twin_record_gets_the_states_of_its_own_filter(gaps):
    model = arma_matrices()
    Z = gyro_data(20_000, seed=31)
    Z = with_gaps(Z) if gaps else Z
    twin = Z + np.sin(np.arange(len(Z)) / 50.0)[:, None]  # a common rate, NaN where Z is
    stream, alone, own = StreamingFilter(model), StreamingFilter(model), []
    main, beside = [], []
    for part, paired in zip(
        np.array_split(Z, [4_000, 4_500, 13_000]), np.array_split(twin, [4_000, 4_500, 13_000])
    ):
        result = stream.update_full(part, paired)
        main.append(result.x)
        beside.append(result.twin_x)
        own.append(alone.update(paired))
    reference = StreamingFilter(model)
    single = np.concatenate([reference.update(p) for p in np.array_split(Z, [4_000, 4_500, 13_000])])
    assert relative_difference(np.concatenate(main), single) < 1e-10  # the stream is unchanged
    assert relative_difference(np.concatenate(beside), np.concatenate(own)) < 1e-10


def test_a_twin_must_match_the_block_and_come_from_the_first_block():
    model = arma_matrices()
    Z = gyro_data(3_000, seed=32)
    stream = StreamingFilter(model)
    shifted = Z.copy()
    shifted[5, 0] = np.nan
    with pytest.raises(ValueError, match="NaN in the same cells"):
        stream.update_full(Z, shifted)
    stream.update_full(Z[:1_000])
    with pytest.raises(ValueError, match="has ended"):
        stream.update_full(Z[1_000:], Z[1_000:])


def test_channels_run_a_shorter_twin_as_fresh_channels_would():
    model = arma_matrices()
    Z = with_gaps(gyro_data(12_000, seed=33))
    twin = Z[:7_000] + 0.5  # shorter than the stream: ends inside a block
    kalman = KalmanChannel(model, Twin(twin))
    mean = MeanChannel(np.full(3, 1.0 / 3), SteadyLowPass(2.0, RATE), Twin(twin))
    for channel, fresh in (
        (kalman, KalmanChannel(model)),
        (mean, MeanChannel(np.full(3, 1.0 / 3), SteadyLowPass(2.0, RATE))),
    ):
        blocks = [Z[a : a + 2_500] for a in range(0, len(Z), 2_500)]
        streamed = np.concatenate([channel.update(b) for b in blocks])
        assert channel.twin is not None
        alone = np.concatenate([fresh.update(twin[a : a + 2_500]) for a in range(0, len(twin), 2_500)])
        shown = np.isfinite(alone)
        np.testing.assert_array_equal(np.isfinite(channel.twin.output), shown)
        scale = np.std(alone[shown])
        assert np.max(np.abs(channel.twin.output[shown] - alone[shown])) < 1e-10 * scale
        assert np.isfinite(streamed).any()


@pytest.mark.parametrize("gaps", [False, True])
def test_fuses_dynamic_check_equals_the_check_on_its_own(gaps):
    data = simulate_paper_array(8_000, seed=34)
    data = with_gaps(data) if gaps else data
    result = fuse(data, RATE, options=FusionOptions(bandwidth_hz=2.0))
    dyn = result.dynamic
    alone = dynamic_check(
        result.fused, RATE, result.names, result.vg1_model, result.vg2_model, dyn.warmup_samples
    )
    for key in ("vg1_rms", "vg2_rms", "mean_rms"):
        assert getattr(dyn, key) == pytest.approx(getattr(alone, key), rel=1e-9)
    assert dyn.single_rms == alone.single_rms
    run = turntable_run(result.fused, RATE)
    assert result.comparison is not None
    for key, channel in result.comparison.channels().items():
        error = run_channel(channel, run.z)[dyn.warmup_samples :] - run.truth[dyn.warmup_samples :]
        rms = float(np.sqrt(np.mean(error[np.isfinite(error)] ** 2)))
        assert dyn.extra_rms[key] == pytest.approx(rms, rel=1e-9)
