"""Periodic components (tones) of a gyro's rate, found in its spectrum: IEEE Std 952's sinusoidal term.

Detection
    The rate's one-sided PSD is Welch's (Hann window, 50 % overlap, segments of :func:`segment_length`
    samples). Where the spectrum is smooth, each bin is its true level times ``chi2_nu / nu``, with
    ``nu`` the Welch estimate's degrees of freedom (``2 K^2 / (K + 2 sum (K - j) rho_j^2)`` over its
    ``K`` segments, ``rho_j`` the window's overlap correlation at a shift of ``j`` segments). The
    local level of a bin is the larger of the medians of the :data:`HALF_WIDTH` bins on its left and
    on its right, divided by the median of ``chi2_nu / nu``: a median ignores the few bins of a
    peak, and the larger side keeps a bin that only stands above a null (a moving-average filter's
    sidelobe between its zeros) or below a slope (a filter's roll-off, the red noise of the long
    taus) from reading as a tone: a tone stands above both sides. A bin is significant when its
    ratio to the local level has a probability below :data:`FALSE_ALARM` divided by the number of
    bins tested at all resolutions (one false tone in a hundred spectra of noise without any); the
    level's own scatter is counted: the ratio is taken as ``F(nu, nu * LEVEL_BINS * 2 / pi)``.
    The test is made at every resolution from :data:`MIN_SEGMENT` to the finest (a line wider than
    the neighbourhood of a fine resolution shows at a coarser one); of the peaks found at several
    resolutions, the one holding the most excess power is kept. Neighbouring significant bins (a
    Hann main lobe is 4 bins wide) form one peak.

    Limits: a hump of a filter's response that stands above both its sides (the sidelobe of a
    moving average between two of its zeros) reads as a tone when the record resolves it; the
    model then carries it as one, which is what it does to the Allan variance.

Amplitude and frequency
    A peak's excess power over the local level, summed over its bins and the window's main lobe
    around them, is the tone's mean square ``Omega0^2 / 2`` (Parseval: the Welch density integrates to
    the variance), so ``Omega0 = sqrt(2 * excess)`` [deg/s]; its frequency is the excess-weighted mean
    of the bins' frequencies, and the excess of each bin is kept (:attr:`Tone.weights`) to give the
    Allan variance of a tone whose frequency wanders.

Allan variance
    IEEE Std 952's sinusoidal term, ``Omega0^2 (sin^2(pi f0 tau) / (pi f0 tau))^2``, is that of a
    continuous sinusoid. For samples at ``fs`` averaged ``m`` at a time (``tau = m / fs``) the mean of
    ``m`` samples of the sinusoid has the amplitude ``sin(pi f0 tau) / (m sin(pi f0 / fs))``, so the
    Allan variance is ``Omega0^2 sin^4(pi f0 tau) / (m sin(pi f0 / fs))^2``, which tends to IEEE's
    for ``f0 << fs`` (at 19.6 Hz sampled at 100 Hz the two differ by 12 %). :meth:`Tone.avar_basis`
    is that, averaged over the peak's bins with their share of its excess power.

Missing samples (NaN) are replaced by the mean before the spectrum: a gap adds broadband power,
never a line.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from vgyro_gui.core.progress import ProgressCallback, report

#: expected number of false tones over all bins of one spectrum of noise without a tone
FALSE_ALARM = 0.01
#: bins on each side of a bin whose median is its local level
HALF_WIDTH = 16
#: fewest Welch segments (each one's spectrum is one chi-square with 2 dof): 16 gives nu of about 30
MIN_SEGMENTS = 16
#: independent bins in a local level (one side's median): the Hann window's neighbouring bins are
#: correlated, about half of the ``HALF_WIDTH`` count; a median has ``2 / pi`` of a mean's efficiency
LEVEL_BINS = HALF_WIDTH // 2
#: longest segment [samples]: the finest resolution needed (a tone's own width is wider)
MAX_SEGMENT = 2**14
#: a shorter segment has too few bins for a local level and a peak
MIN_SEGMENT = 8 * HALF_WIDTH
#: half-width of the Hann window's main lobe [bins]: a tone's power lies within it
MAIN_LOBE = 2
#: a sum of neighbouring Hann-window bins varies this many times the sum of their variances
#: (1 + 2 rho with rho = 4/9, the power correlation of adjacent bins)
_HANN_SUM = 17.0 / 9.0
#: at most this many tones (the strongest) enter the noise model
MAX_TONES = 3


@dataclass(frozen=True)
class Tone:
    """One periodic component of a rate.

    Attributes
    ----------
    frequency_hz : its frequency [Hz] (excess-weighted over its bins).
    amplitude : ``Omega0`` [deg/s when the rate is], from the spectrum's excess power.
    ratio : the peak bin's PSD over its local level.
    p_value : the chance of that ratio in one bin of noise without a tone.
    bins_hz, weights : the peak's bins [Hz] and their share of its excess power (summing to 1).
    amplitude_sigma : 1-sigma of ``amplitude`` [deg/s] from the scatter of the spectrum and of its
        local level (see the module docstring); the joint fit weighs the amplitude with it.
    """

    frequency_hz: float
    amplitude: float
    ratio: float
    p_value: float
    bins_hz: tuple[float, ...]
    weights: tuple[float, ...]
    amplitude_sigma: float = float("nan")

    def avar_basis(self, tau: np.ndarray, rate_hz: float) -> np.ndarray:
        """Allan variance at ``tau`` [s] of this tone with a unit amplitude, for samples at ``rate_hz``
        [Hz] averaged ``m = tau * rate_hz`` at a time (see the module docstring)."""
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        m = tau * rate_hz
        f = np.asarray(self.bins_hz)[:, None]
        per_bin = np.sin(np.pi * f * tau) ** 4 / (m * np.sin(np.pi * f / rate_hz)) ** 2
        return np.asarray(self.weights) @ per_bin

    def to_dict(self) -> dict[str, float | None]:
        """JSON-ready form: frequency [Hz], spectral amplitude and its 1-sigma, peak ratio and its p-value."""
        return {
            "frequency_hz": self.frequency_hz,
            "spectral_amplitude": self.amplitude,
            "spectral_amplitude_sigma": self.amplitude_sigma if np.isfinite(self.amplitude_sigma) else None,
            "peak_ratio": self.ratio,
            "p_value": self.p_value,
        }


def segment_length(samples: int) -> int:
    """Welch segment [samples]: the largest power of 2 giving at least :data:`MIN_SEGMENTS` segments at
    50 % overlap, at most :data:`MAX_SEGMENT`; 0 when shorter than :data:`MIN_SEGMENT`."""
    longest = 2 * samples // (MIN_SEGMENTS + 1)
    if longest < MIN_SEGMENT:
        return 0
    return int(min(MAX_SEGMENT, 2 ** int(np.log2(longest))))


@cache
def hann(nperseg: int) -> np.ndarray:
    """The periodic Hann window of ``nperseg`` samples (``scipy.signal.get_window("hann", nperseg)``),
    made once a length and read-only: 0.4 ms a call at 2^14 (measured), 16 calls a gyro an analysis,
    0.16 s of an analysis of 24 gyros."""
    import scipy.signal

    window = scipy.signal.get_window("hann", nperseg)
    window.flags.writeable = False
    return window


def welch_dof(samples: int, nperseg: int) -> float:
    """Degrees of freedom of a Welch estimate (Hann window, 50 % overlap) over ``samples`` samples."""
    step = nperseg // 2
    k = 1 + (samples - nperseg) // step
    w = hann(nperseg)
    rho = float(np.sum(w[step:] * w[: nperseg - step])) ** 2 / float(np.sum(w**2)) ** 2  # segments 1 apart
    return 2.0 * k * k / (k + 2.0 * (k - 1) * rho)


#: samples of segments transformed at a time by :func:`welch`: the windowed block and its transform
#: (1 MB and 1 MB) stay in the CPU's cache through the window, the FFT and the squares' sum, and are
#: made once: 8 spectra of 2.9e6 samples in 0.19 s of CPU, against 0.70 s in blocks of 2^22 samples
#: (two fresh 32 MB arrays a block, each page faulted in, and every pass from main memory)
WELCH_BLOCK = 2**17


def welch(x: np.ndarray, rate_hz: float, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """``(f [Hz], one-sided PSD [x^2/Hz])``: Welch's estimate with a periodic Hann window, segments of
    ``nperseg`` samples at 50 % overlap, no detrending: ``scipy.signal.welch(x, rate_hz, "hann",
    nperseg, nperseg // 2, detrend=False)``'s numbers, with the segments transformed in blocks of
    one ``rfft`` call each (scipy's makes one call per segment: 31,000 calls, 1 s, on 10^6 samples).
    The segments are windowed into one buffer of :data:`WELCH_BLOCK` samples, ``scipy.fft`` transforms
    it and the squares of the real and imaginary parts are summed as one float array, without arrays
    of their own: 0.024 s a spectrum of 2.9e6 samples (8 h at 100 Hz) against numpy's 0.12-0.15 s,
    equal to ~1e-14 relative (the sums' order)."""
    import scipy.fft

    step = nperseg // 2
    segments = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::step]
    window = hann(nperseg)
    power = np.zeros(2 * (nperseg // 2 + 1))  # real and imaginary parts' squares, interleaved
    per_block = max(1, WELCH_BLOCK // nperseg)
    buffer = np.empty((min(per_block, len(segments)), nperseg))
    for start in range(0, len(segments), per_block):
        windowed = np.multiply(
            segments[start : start + per_block], window, out=buffer[: len(segments) - start]
        )
        spectra = scipy.fft.rfft(windowed, axis=1, overwrite_x=True).view(np.float64)
        power += np.einsum("ij,ij->j", spectra, spectra)
    psd = (power[0::2] + power[1::2]) / (len(segments) * rate_hz * float(np.sum(window**2)))
    psd[1 : None if nperseg % 2 else -1] *= 2.0  # one-sided: all but DC (and Nyquist) doubled
    return np.fft.rfftfreq(nperseg, 1.0 / rate_hz), psd


@dataclass(frozen=True)
class _Spectrum:
    """One Welch spectrum: bins [Hz], PSD, local level, ratio to it, each bin's p-value and the
    estimate's degrees of freedom."""

    f: np.ndarray
    psd: np.ndarray
    level: np.ndarray
    ratio: np.ndarray
    p: np.ndarray
    nu: float
    other_side: np.ndarray


def _spectrum(x: np.ndarray, rate_hz: float, nperseg: int) -> _Spectrum:
    """The Welch spectrum of ``x`` with segments of ``nperseg`` samples and its local level."""
    import scipy.stats

    # the mean is removed once (find_tones), not per segment: a third of the time on long records, and
    # only the first bins, never tested, would differ
    f, psd = welch(x, rate_hz, nperseg)
    nu = welch_dof(x.size, nperseg)
    inner = psd[1:-1]  # DC and Nyquist (half the dof, not doubled) are not neighbours
    padded = np.pad(inner, HALF_WIDTH, mode="reflect")
    medians = np.median(np.lib.stride_tricks.sliding_window_view(padded, HALF_WIDTH), axis=1)
    level = np.empty_like(psd)  # the larger of the medians of the bins on the left and on the right
    level[1:-1] = np.maximum(medians[: inner.size], medians[HALF_WIDTH + 1 : HALF_WIDTH + 1 + inner.size])
    other = np.empty_like(psd)  # the smaller side: how far the level is known where the sides differ
    other[1:-1] = np.minimum(medians[: inner.size], medians[HALF_WIDTH + 1 : HALF_WIDTH + 1 + inner.size])
    level[[0, -1]], other[[0, -1]] = level[[1, -2]], other[[1, -2]]
    median_ratio = scipy.stats.chi2.ppf(0.5, nu) / nu
    level, other = level / median_ratio, other / median_ratio
    ratio = psd / level
    p = scipy.stats.f.sf(ratio, nu, nu * LEVEL_BINS * 2.0 / np.pi)
    return _Spectrum(f, psd, level, ratio, p, nu, other)


def find_tones(
    rate: np.ndarray, rate_hz: float, progress: ProgressCallback | None = None
) -> tuple[Tone, ...]:
    """The tones of ``rate`` sampled at ``rate_hz`` [Hz], strongest first (at most :data:`MAX_TONES`);
    empty when there is none or the record is too short for the test (see the module docstring).
    ``progress`` gets the fraction of the spectra done (8 spectra of the whole record: about 2 s each
    at 12 h x 1 kHz); raise ``Cancelled`` from it to stop."""
    x = np.asarray(rate, dtype=float)
    x = x - np.nanmean(x)
    x[np.isnan(x)] = 0.0  # in place: one array of the record's length (no NaN left for the std either)
    finest = segment_length(x.size)
    if finest == 0 or not np.std(x) > 0:
        return ()
    lengths = [MIN_SEGMENT * 2**k for k in range(int(np.log2(finest // MIN_SEGMENT)) + 1)]
    spectra = {}
    for done, n in enumerate(lengths, 1):
        spectra[n] = _spectrum(x, rate_hz, n)
        report(progress, done / len(lengths))
    found = []  # (excess power, band [Hz], spectrum, peak bin) of each peak at each resolution
    for spec in spectra.values():
        tested = np.arange(HALF_WIDTH + 1, spec.f.size - 1)  # not DC nor the first bins, nor Nyquist
        significant = np.zeros(spec.f.size, dtype=bool)
        significant[tested] = spec.p[tested] < FALSE_ALARM / (len(lengths) * tested.size)
        for first, last in _runs(significant):
            lo, hi = max(first - MAIN_LOBE, 1), min(last + MAIN_LOBE, spec.f.size - 1)
            power = float(np.sum(spec.psd[lo : hi + 1] - spec.level[lo : hi + 1]) * spec.f[1])
            peak = first + int(np.argmax(spec.ratio[first : last + 1]))
            found.append((power, (float(spec.f[lo]), float(spec.f[hi])), spec, peak))
    chosen: list[tuple] = []
    for item in sorted(found, key=lambda c: -c[0]):  # the resolution holding the most of each line
        if not any(item[1][0] <= other[1][1] and other[1][0] <= item[1][1] for other in chosen):
            chosen.append(item)
    tones = [_tone(spectra[finest], *item) for item in chosen]
    return tuple(sorted((t for t in tones if t is not None), key=lambda t: -t.amplitude)[:MAX_TONES])


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` of each run of True, runs closer than a main lobe merged."""
    where = np.flatnonzero(mask)
    if where.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(where) > 2 * MAIN_LOBE)
    starts = np.r_[where[0], where[breaks + 1]]
    ends = np.r_[where[breaks], where[-1]]
    return list(zip(starts.tolist(), ends.tolist()))


def _tone(
    fine: _Spectrum, _power: float, band: tuple[float, float], spec: _Spectrum, peak: int
) -> Tone | None:
    """The tone in ``band`` [Hz] found in ``spec`` at its bin ``peak``: its power over that
    spectrum's local level, its line shape from the finest spectrum ``fine``."""
    inside = (fine.f >= band[0]) & (fine.f <= band[1])
    level = np.interp(fine.f[inside], spec.f, spec.level)
    spread = level - np.interp(fine.f[inside], spec.f, spec.other_side)
    excess = fine.psd[inside] - level
    shape = np.maximum(excess, 0.0)
    if not shape.sum() > 0:
        return None
    weights = shape / shape.sum()
    keep = weights > 0
    df = fine.f[1]
    amplitude = float(np.sqrt(2.0 * max(float(excess.sum() * df), 0.0)))
    var_excess = df**2 * (
        _HANN_SUM * float(np.sum(fine.psd[inside] ** 2)) * 2.0 / fine.nu
        + float(level.sum()) ** 2 * np.pi / (spec.nu * LEVEL_BINS)
        + float(spread.sum()) ** 2 / 4.0
    )
    return Tone(
        float(weights @ fine.f[inside]),
        amplitude,
        float(spec.ratio[peak]),
        float(spec.p[peak]),
        tuple(float(v) for v in fine.f[inside][keep]),
        tuple(float(v) for v in weights[keep]),
        float(np.sqrt(var_excess) / amplitude) if amplitude > 0 else float("inf"),
    )
