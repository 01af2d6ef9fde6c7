"""AvarCorrelation: the coarse-grid sums equal the fine-grid sums they replace, to rounding."""

from __future__ import annotations

import numpy as np
import pytest

from vgyro_gui.core.allan import covariance
from vgyro_gui.core.allan.covariance import AvarCorrelation, correlation_for
from vgyro_gui.core.noise.terms import TERM_INFO, TERMS

RATE = 100.0
#: squared coefficients (second units) of mixtures: the paper's Table 1 levels, and each pair of terms
MIXTURES = [
    np.array([1e-3**2, (0.33 / 60) ** 2, (9.0 / 3600) ** 2, (80.0 / 3600**1.5) ** 2, 0.0]),
    np.array([1.0, 1.0, 0.0, 0.0, 0.0]),
    np.array([0.0, 1.0, 1.0, 0.0, 0.0]),
    np.array([0.0, 0.0, 1.0, 1.0, 0.0]),
    np.array([1.0, 0.0, 1.0, 0.0, 0.0]),
    np.array([0.0, 1.0, 0.0, 1e-4, 0.0]),
]


def _reference_gram(m: np.ndarray, rate_hz: float) -> np.ndarray:
    """The Gram matrix as first implemented: every pair summed on the fine midpoint grid.

    ``(4, 4, k, k)``: shapes (quantization, ARW, bias instability, RRW) by averaging factors.
    """
    m = np.asarray(m, dtype=float)
    n_f = max(4096, 4 * int(m.max()))
    df = 0.5 / n_f
    f = (np.arange(n_f) + 0.5) * df
    sin2 = np.sin(np.pi * f) ** 2
    h2 = 2.0 * np.sin(np.pi * np.outer(m, f)) ** 4 / (m[:, None] ** 2 * sin2)
    shapes = [4.0 * sin2, np.ones_like(f), 1.0 / f, 1.0 / (4.0 * sin2)]
    m_ref = max(1.0, m.max() / 4.0)
    h2_ref = 2.0 * np.sin(np.pi * m_ref * f) ** 4 / (m_ref**2 * sin2)
    names = TERMS[:4]
    scales = [
        TERM_INFO[name].avar_basis(np.array([m_ref / rate_hz]))[0] / (2.0 * np.sum(s * h2_ref) * df)
        for name, s in zip(names, shapes)
    ]
    w = np.concatenate([h2 * (c * s) for c, s in zip(scales, shapes)])
    k = m.size
    return (w @ w.T).reshape(4, k, 4, k).transpose(0, 2, 1, 3)


def _reference_matrix(gram: np.ndarray, coef2: np.ndarray) -> np.ndarray:
    c = np.asarray(coef2, dtype=float)[:4]
    g = np.einsum("a,b,abij->ij", c, c, gram)
    d = np.sqrt(np.diag(g))
    return g / np.outer(d, d)


GRIDS = {
    "octave to 2^13 (fine grid 32768 points)": 2 ** np.arange(14),
    "decade": np.array([1, 2, 4, 10, 20, 40, 100, 200, 400, 1000, 2000, 4000]),
    "odd m, fine grid not a power of two": np.array([1, 3, 7, 12, 25, 51, 100, 333, 999, 1001, 3001]),
    "short record (fine grid at its 4096-point floor)": np.array([1, 2, 3, 5, 8]),
    "unsorted": np.array([64, 1, 16, 4, 256, 2, 1024]),
}


@pytest.fixture(scope="module", params=list(GRIDS), ids=list(GRIDS))
def pair(request):
    m = GRIDS[request.param]
    return AvarCorrelation(m, RATE), _reference_gram(m, RATE)


@pytest.mark.parametrize("name", TERMS)
def test_pure_term_matrices_equal_the_fine_grid_sums(pair, name):
    corr, gram = pair
    if name == "rate_ramp":  # treated as rate random walk
        name = "rate_random_walk"
    expected = _reference_matrix(gram, np.eye(len(TERMS))[TERMS.index(name)])
    np.testing.assert_allclose(corr.pure_term(name), expected, rtol=1e-10, atol=0)


@pytest.mark.parametrize("coef2", MIXTURES, ids=range(len(MIXTURES)))
def test_mixture_matrices_equal_the_fine_grid_sums(pair, coef2):
    corr, gram = pair
    np.testing.assert_allclose(corr.matrix(coef2), _reference_matrix(gram, coef2), rtol=1e-10, atol=0)


def test_every_block_of_the_gram_matrix_equals_the_fine_grid_sums(pair):
    corr, gram = pair
    np.testing.assert_allclose(corr._gram, gram, rtol=1e-10, atol=0)


def test_octave_neighbours_are_correlated_as_expected_for_white_noise():
    rho = AvarCorrelation(2 ** np.arange(12), RATE).pure_term("angle_random_walk")
    # long taus, far from the edge of the grid: about 0.6 between octave neighbours (module docstring)
    assert rho[8, 9] == pytest.approx(rho[7, 8], abs=0.01)
    assert 0.5 < rho[8, 9] < 0.7
    assert np.all(np.diag(rho) == 1.0) and np.allclose(rho, rho.T)


def test_a_null_model_gives_the_identity():
    assert np.array_equal(AvarCorrelation(np.array([1, 2, 4]), RATE).matrix(np.zeros(5)), np.eye(3))


@pytest.mark.parametrize("m", [np.array([1.5, 3.0]), np.array([0, 2]), np.array([]), np.ones((2, 2))])
def test_averaging_factors_must_be_positive_integers(m):
    with pytest.raises(ValueError, match="positive integers"):
        AvarCorrelation(m, RATE)


def test_correlation_for_shares_one_instance_per_grid():
    m = np.array([1.0, 2.0, 4.0, 8.0])
    assert correlation_for(m, RATE) is correlation_for(m.copy(), RATE)
    assert correlation_for(m, RATE) is not correlation_for(m, 2 * RATE)


def test_threads_asking_at_once_for_one_correlation_compute_it_once(monkeypatch):
    """The gyros of a recording are analysed side by side and ask for the same correlation at about
    the same time: the second waits for the first's instead of computing its own (a second each at 8 h)."""
    import threading
    import time

    made = []
    original = AvarCorrelation.__init__

    def slow(self, m, rate_hz, progress=None):
        made.append(rate_hz)
        time.sleep(0.2)  # long enough for every thread to be waiting
        original(self, m, rate_hz, progress)

    monkeypatch.setattr(AvarCorrelation, "__init__", slow)
    m = np.array([1.0, 2.0, 4.0, 16.0, 32.0])  # a grid no other test uses
    got = []
    threads = [threading.Thread(target=lambda: got.append(correlation_for(m, 37.0))) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(made) == 1 and len(got) == 4 and all(g is got[0] for g in got)
    assert correlation_for(m, 37.0 * (1 + 1e-15)) is got[0]  # the rate a fit finds again (m / tau)


def test_a_cancelled_correlation_stops_the_threads_waiting_for_it_too():
    """An overnight record's correlation takes half a minute: Cancel reaches it through its progress,
    and the gyros' threads waiting for it stop too instead of starting it again without a progress."""
    import threading

    from vgyro_gui.core.progress import Cancelled

    m = np.array([1.0, 2.0, 4.0, 8.0, 64.0, 4096.0])  # a grid no other test uses
    started, seen, outcomes = threading.Event(), [], []

    def cancel_once_waited_for(fraction):
        seen.append(fraction)
        started.set()
        waiter.join(0.5)  # the waiter is blocked on this computation by now
        raise Cancelled

    def wait_for_it():
        started.wait(5.0)
        try:
            correlation_for(m, 41.0)
        except Cancelled:
            outcomes.append("cancelled")

    waiter = threading.Thread(target=wait_for_it)
    waiter.start()
    with pytest.raises(Cancelled):
        correlation_for(m, 41.0, cancel_once_waited_for)
    waiter.join(5.0)
    assert outcomes == ["cancelled"] and len(seen) == 1 and 0 < seen[0] < 1
    fractions = []
    correlation_for(m, 41.0, fractions.append)  # asked again: computed anew, its progress rising to 1
    assert fractions[-1] == 1.0 and np.all(np.diff(fractions) >= 0) and len(fractions) > 2


def test_a_failed_correlation_is_not_kept_and_is_computed_again():
    with pytest.raises(ValueError):
        correlation_for(np.array([0.5]), RATE)
    with pytest.raises(ValueError):
        correlation_for(np.array([0.5]), RATE)
    assert not covariance._PENDING


@pytest.mark.parametrize("n_fine", [4096, 4100, 1 << 16])
def test_the_closed_form_flicker_sums_equal_the_dct_of_the_fine_samples(n_fine):
    """What the coarse grids project: cosine sums of 1/f and s2/f^2 on the fine grid, made without it."""
    import scipy.fft

    f = (2 * np.arange(n_fine) + 1) / (4.0 * n_fine)
    top = n_fine // 4
    d1, d2 = covariance._flicker_sums(n_fine, top)
    for got, samples in ((d1, 1.0 / f), (d2, 4.0 * np.sin(np.pi * f) ** 2 / f**2)):
        want = scipy.fft.dct(samples, type=2)[: top + 1] / 2.0
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13 * np.abs(want).max())


def test_taus_past_the_largest_coarse_grid_are_summed_on_the_fine_one(monkeypatch):
    """An overnight record's longest taus (here past a cap of 256 points) give the same sums."""
    m = 2 ** np.arange(14)
    monkeypatch.setattr(covariance, "_COARSE_MAX", 256)
    np.testing.assert_allclose(AvarCorrelation(m, RATE)._gram, _reference_gram(m, RATE), rtol=1e-10, atol=0)
