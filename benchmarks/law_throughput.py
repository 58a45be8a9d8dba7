"""Throughput of the force laws' ``simulate`` on 1e6 samples, against a pure-Python loop.

Prints samples per second for each law and the ratio to the pure-Python reference loop run
in the same process (the machines are shared: only ratios within one run compare).

    python benchmarks/law_throughput.py [--samples N]
"""

import argparse
import time

import numpy as np

from exleaf.laws import EPLS, LinearSpring
from exleaf.laws.base import ForceLaw
from exleaf.params import EPLSParams, LinearParams


def best_of(fn, repeats=3):
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=1_000_000)
    n = ap.parse_args().samples
    rng = np.random.default_rng(0)
    # sine cycles over the working range with small random reversals on top
    x = -0.06 + 0.05 * np.sin(np.arange(n) * 2 * np.pi / 500) + rng.normal(0, 2e-4, n)
    laws = {
        "epls-elastic-linear": EPLS(EPLSParams("elastic-linear", k=2.6e6, k_L=1e6, k_UL=0.8e6)),
        "epls-elastic-nonlinear": EPLS(EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.88)),
        "linear": LinearSpring(LinearParams(k=1e6)),
    }
    ref_law = laws["epls-elastic-nonlinear"]
    m = min(n, 100_000)
    t_py = best_of(lambda: ForceLaw.simulate(ref_law, x[:m]), repeats=1) * n / m
    print(f"{'law':26s} {'samples/s':>14s} {'x python loop':>14s}")
    print(f"{'python loop (reference)':26s} {n / t_py:14.3e} {1.0:14.1f}")
    for name, law in laws.items():
        law.simulate(x[:10])  # compile / load cache
        t = best_of(lambda: law.simulate(x))
        print(f"{name:26s} {n / t:14.3e} {t_py / t:14.1f}")


if __name__ == "__main__":
    main()
