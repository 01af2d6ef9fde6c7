"""The whole fusion once per board axis: each IMU's gyros mapped into the board frame, then
:func:`~vgyro_gui.core.fusion.recording_input.fuse_input` (VG1, VG2, the comparison at equal bandwidth, the
smoothers, gaps) on the board's x, y and z in turn.

On a record with turns the noise model must come from rest: ``noise`` (a saved analysis of the same
channels, at rest) gives each gyro's terms and the correlation between gyros, mapped onto each axis
(a negated channel keeps its terms; its correlations change sign). Without it the fusion estimates
both from the data fused, which is only right for a record at rest.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from vgyro_gui.core.array.board import AxisChannels, Board
from vgyro_gui.core.fusion.bandwidth import LowPass
from vgyro_gui.core.fusion.recording_input import FusionInput, fuse_input
from vgyro_gui.core.fusion.terms import GyroTermsUsed
from vgyro_gui.core.noise.terms import NoiseTerms
from vgyro_gui.core.progress import ProgressCallback, scaled
from vgyro_gui.errors import DataError


@dataclass(frozen=True, eq=False)
class ChannelNoise:
    """A saved analysis's noise model per recording channel: ``names``, their ``terms``
    (``NoiseTerms``, or ``GyroTermsUsed`` already resolved) and the ``correlation`` (n, n) between
    them (None when the analysis has none)."""

    names: tuple[str, ...]
    terms: tuple[NoiseTerms, ...]
    correlation: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class AxisFusion:
    """One board axis fused: its ``channels``, the ``result`` (a ``FusionResult``) and each IMU's
    axis through the comparison's low-pass (``result.bandwidth_hz``), 1-sigma after the warm-up, deg/s:
    ``single_lowpass_std`` (one IMU at the fused outputs' bandwidth)."""

    channels: AxisChannels
    result: object
    single_lowpass_std: tuple[float, ...]

    @property
    def axis(self) -> str:
        return self.channels.axis


def axis_input(given: FusionInput, channels: AxisChannels) -> FusionInput:
    """``given`` (the recording's gyros) reduced to the IMUs' rates on one board axis."""
    return replace(given, data=channels.rates(given.data), names=channels.labels)


def _labelled(terms, label: str):
    """``terms`` under the board axis's ``label`` when they are resolved ones (``GyroTermsUsed``)."""
    return replace(terms, name=label) if isinstance(terms, GyroTermsUsed) else terms


def axis_noise(
    channels: AxisChannels, noise: ChannelNoise, source: str = "--params"
) -> tuple[tuple, np.ndarray | None]:
    """``(terms per IMU, correlation (n_imus, n_imus) or None)`` of one axis from ``noise``.

    Raises
    ------
    DataError
        An IMU whose axis mixes its gyros (a map that is not a signed permutation: its terms are not
        one channel's), or a channel the analysis does not have.
    """
    index = {name: k for k, name in enumerate(noise.names)}
    picked = []
    for label, signed in zip(channels.labels, channels.signed):
        if signed is None:
            raise DataError(
                f"{source}: board axis {channels.axis} of IMU {label.split(':')[0]} mixes its gyros "
                "(its map is not a signed permutation): saved terms cannot be mapped onto it; fuse without "
                "--params, on a record at rest"
            )
        if signed[0] not in index:
            raise DataError(f"{source}: no noise terms for {signed[0]!r} (it has {', '.join(noise.names)})")
        picked.append((index[signed[0]], signed[1]))
    # terms already resolved (GyroTermsUsed, as the Fusion tab edits them) take the axis's labels:
    # the fusion names each gyro's outputs after its terms
    terms = tuple(_labelled(noise.terms[k], label) for (k, _), label in zip(picked, channels.labels))
    if noise.correlation is None:
        return terms, None
    rows = [k for k, _ in picked]
    signs = np.array([s for _, s in picked])
    return terms, noise.correlation[np.ix_(rows, rows)] * np.outer(signs, signs)


def single_lowpass_std(result) -> tuple[float, ...]:
    """Each gyro of ``result`` (as fused) through the first-order low-pass of the comparison's
    bandwidth: 1-sigma after the warm-up, deg/s (NaN when no bandwidth is known)."""
    if not np.isfinite(result.bandwidth_hz):
        return tuple(float("nan") for _ in result.names)
    out = []
    for i in range(result.fused.shape[1]):
        filtered = LowPass(result.bandwidth_hz, result.rate_hz).update(result.fused[:, i])
        out.append(float(np.nanstd(filtered[result.warmup_samples :])))
    return tuple(out)


def fuse_board(
    given: FusionInput,
    board: Board,
    options=None,
    noise: ChannelNoise | None = None,
    progress: ProgressCallback | None = None,
    *,
    where: str | None = None,
    on_axis=None,
) -> tuple[AxisFusion, ...]:
    """Fuse each board axis (x, y, z) of ``given`` (the recording's gyro columns, ``given.names``).

    Parameters
    ----------
    options : FusionOptions or None
        As for a single fusion; the same for every axis.
    noise : ChannelNoise or None
        The noise terms and correlation of the channels at rest (``vgyro fuse --params``).
    progress : ProgressCallback
        Fraction done over the three axes; cancel by raising ``Cancelled``.
    where : what ``given`` is, in messages (default: its path).
    on_axis : called with each :class:`AxisFusion` as soon as it is done.

    Raises
    ------
    DataError
        A channel of the board missing from ``given``, saved terms that do not map (see
        :func:`axis_noise`), or the fusion's own.
    """
    if len(board.imus) < 2:
        raise DataError(
            f"{board.source}: imus: fusion needs at least 2 IMUs, the board has {len(board.imus)}"
        )
    axes = board.axes(given.names, where or (str(given.path) if given.path is not None else "the recording"))
    out = []
    for k, channels in enumerate(axes):
        terms, correlation = (None, None) if noise is None else axis_noise(channels, noise)
        result = fuse_input(
            axis_input(given, channels),
            options,
            terms,
            scaled(progress, k / len(axes), (k + 1) / len(axes)),
            correlation=correlation,
        )
        done = AxisFusion(channels, result, single_lowpass_std(result))
        if on_axis is not None:
            on_axis(done)
        out.append(done)
    return tuple(out)
