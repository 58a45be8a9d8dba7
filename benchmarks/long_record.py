"""A densely logged random record of the rig spring: the multi-leaf spring's identified EPLS law
(``data/params/multileaf_epls.json``) driven by :func:`exleaf.analysis.signals.random_signal`
over -80..-10 mm (3 Hz corner, about four reversals per second) at 1 kHz, with white sensor
noise (20 µm on the displacement the law sees, 0.3 % of the force range on the force).

    PYTHONPATH=src python benchmarks/long_record.py OUT.csv [--duration 600] [--fs 1000] [--seed 0]
"""

from __future__ import annotations

import argparse

import numpy as np

from exleaf.analysis.signals import random_signal
from exleaf.laws.registry import load_law
from exleaf.paths import data_dir

#: displacement noise [m] and force noise [fraction of the force range]
NOISE_X, NOISE_F = 20e-6, 0.003


def long_record(duration: float = 600.0, fs: float = 1000.0, seed: int = 0, noise: bool = True, law_file=None):
    """``(time, displacement, force)`` of the record (module docstring)."""
    law = load_law(law_file or data_dir() / "params" / "multileaf_epls.json")
    sig = random_signal(-0.080, -0.010, duration=duration, fs=fs, cutoff=3.0, seed=seed)
    x = np.asarray(sig.displacement, dtype=float)
    F = law.simulate(x)
    if noise:
        rng = np.random.default_rng(seed + 1000)
        x = x + NOISE_X * rng.standard_normal(x.size)
        F = F + NOISE_F * float(np.ptp(F)) * rng.standard_normal(F.size)
    return np.asarray(sig.time, dtype=float), x, F


def write_csv(path, t, x, F) -> None:
    import pandas as pd

    pd.DataFrame({"time": t, "displacement": x, "force": F}).to_csv(path, index=False)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--fs", type=float, default=1000.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-noise", action="store_true")
    args = ap.parse_args()
    write_csv(args.out, *long_record(args.duration, args.fs, args.seed, not args.no_noise))


if __name__ == "__main__":
    main()
