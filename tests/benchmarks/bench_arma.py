"""Benchmark: the two-stage least-squares ARMA(2,1) fit of 90,000 samples against statsmodels' exact
maximum likelihood, same run, on a series simulated from the paper's model. Prints both times, the
ratio (first LS run) and the parameters side by side; LS is also timed over a few repeats, since this
machine is shared. The issue's bar: LS under 0.2 s.

    .venv/bin/python tests/benchmarks/bench_arma.py
"""

from __future__ import annotations

import time

from vgyro_gui.core.fusion.arma import ArmaFit, fit_ls, fit_mle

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
    start = time.perf_counter()
    mle = fit_mle(x)
    t_mle = time.perf_counter() - start
    print(f"LS {t_ls:.3f} s, statsmodels MLE {t_mle:.2f} s, ratio {t_mle / t_ls:.0f}x")
    print(f"{'':8}{'m1':>10}{'m2':>10}{'r1':>10}{'sigma2':>14}")
    for name, fit in (("paper", PAPER), ("LS", ls), ("MLE", mle)):
        print(f"{name:8}{fit.ar[0]:10.5f}{fit.ar[1]:10.5f}{fit.ma[0]:10.5f}{fit.sigma2:14.5e}")
    print(f"m1 + m2: paper {sum(PAPER.ar):.5f}, LS {sum(ls.ar):.5f}, MLE {sum(mle.ar):.5f}")


if __name__ == "__main__":
    main()
