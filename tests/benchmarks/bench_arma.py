"""Benchmark: the ARMA(2,1) fits of 90,000 samples simulated from the paper's model, same run: the
two-stage least squares (the issue's bar: under 0.2 s), vgyro's exact maximum likelihood
(:mod:`vgyro_gui.core.fusion.arma_likelihood`) and statsmodels' (``ARIMA(order=(2, 0, 1), trend="n",
concentrate_scale=True)``, the reference it replaced) on the same standardised series. Prints the times,
the ratios, each maximum's exact log-likelihood (vgyro's at least statsmodels') and the parameters side by
side; LS is timed over a few repeats, since this machine is shared.

    .venv/bin/python tests/benchmarks/bench_arma.py

Measured (round 13, 2 cores at load 3.8: bench_live_hour.py ran beside it): LS 0.008 s; maximum
likelihood, warm, vgyro 1.48 s and statsmodels 7.89 s (5.3x); the same maximum, vgyro's log-likelihood
higher by 3.8e-6 (m1, m2, r1: 0.65386, 0.32771, 0.62969 against 0.65384, 0.32773, 0.62970).
"""

from __future__ import annotations

import time

import numpy as np
from statsmodels.tsa.arima.model import ARIMA

from vgyro_gui.core.fusion.arma import ArmaFit, fit_ls, fit_mle
from vgyro_gui.core.fusion.arma_likelihood import log_likelihood

REPEATS = 10
PAPER = ArmaFit((0.66177, 0.32011), (0.62258,), 2.60829e-8, "given", (2, 1), 0.0, 0.0, True, True, "")


def main() -> None:
    x = PAPER.simulate(90_000, seed=2024)
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        ls = fit_ls(x)
        times.append(time.perf_counter() - start)
    t_ls = times[0]
    print(f"LS over {REPEATS} runs: first {t_ls:.4f} s, best {min(times):.4f} s, worst {max(times):.4f} s")
    z = (x - x.mean()) / x.std()
    fit_mle(x[:2000])  # each maximum likelihood timed warm: numba's kernel loaded, statsmodels' imported
    ARIMA(z[:2000], order=(2, 0, 1), trend="n", concentrate_scale=True).fit(cov_type="none", low_memory=True)
    start = time.perf_counter()
    mle = fit_mle(x)
    t_mle = time.perf_counter() - start
    start = time.perf_counter()
    reference = ARIMA(z, order=(2, 0, 1), trend="n", concentrate_scale=True).fit(
        cov_type="none", low_memory=True
    )
    t_sm = time.perf_counter() - start
    ours = log_likelihood(np.asarray(mle.ar), np.asarray(mle.ma), z)[0]
    theirs = log_likelihood(reference.arparams, reference.maparams, z)[0]
    print(
        f"LS {t_ls:.3f} s; maximum likelihood: vgyro {t_mle:.3f} s, statsmodels {t_sm:.3f} s, "
        f"statsmodels / vgyro {t_sm / t_mle:.1f}x"
    )
    print(
        f"exact log-likelihood of the standardised series at each maximum: vgyro {ours:.6f}, "
        f"statsmodels {theirs:.6f} (vgyro - statsmodels {ours - theirs:+.2e})"
    )
    print(f"{'':12}{'m1':>10}{'m2':>10}{'r1':>10}")
    rows = (("paper", PAPER.ar, PAPER.ma), ("LS", ls.ar, ls.ma), ("vgyro MLE", mle.ar, mle.ma),
            ("statsmodels", reference.arparams, reference.maparams))  # fmt: skip
    for name, ar, ma in rows:
        print(f"{name:12}{ar[0]:10.5f}{ar[1]:10.5f}{ma[0]:10.5f}")
    print(f"m1 + m2: paper {sum(PAPER.ar):.5f}, LS {sum(ls.ar):.5f}, MLE {sum(mle.ar):.5f}")


if __name__ == "__main__":
    main()
