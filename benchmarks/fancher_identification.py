"""The Fancher law (Fancher et al., SAE 800905) identified on a spring it was not developed on.

The progressive trailer spring of :mod:`exleaf.experiments.trailer` (tables, a helper leaf that
stiffens the curves sharply 65 mm into the stroke, a band of about 8 % of the force range at
mid-stroke, decay length 2.5 mm): identified on its noisy outer loop (25 s at 100 Hz, 0.5 % force
noise, 50 µm displacement noise), then judged on three noisy random records (200 s at 100 Hz) and
on the outer cycle's dissipated energy, against the noisy records and against the noise-free
truth.  Beside it, for information, EPLS with curved envelopes (``elastic-nonlinear``, linear and
exponential transitions) identified on the same record.  Last, the identification's time on
600 000 samples (the outer loop logged at 24 kHz; 6000 s of random input at 100 Hz).

    PYTHONPATH=src python benchmarks/fancher_identification.py [--out benchmarks/fancher_identification.md]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from exleaf.analysis.metrics import energy_error, nrmse
from exleaf.experiments.trailer import trailer_record
from exleaf.fit.fancher import identify_fancher
from exleaf.fit.identify import identify
from exleaf.laws.registry import make_law


def models(sig, F):
    """``{name: (law, CPU seconds)}`` identified on one record."""
    out = {}
    for approach in ("closed-form", "integrated"):
        c = time.process_time()
        params, _ = identify_fancher(sig.time, sig.displacement, F, approach=approach)
        out[f"fancher {approach}"] = (make_law(params), time.process_time() - c)
    for transition in ("linear", "exponential"):
        c = time.process_time()
        params, _ = identify(sig.time, sig.displacement, F, model="elastic-nonlinear", envelope="curve", transition=transition)
        out[f"EPLS curved, {transition} transition"] = (make_law(params), time.process_time() - c)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the markdown tables here too")
    args = ap.parse_args()
    lines = [
        "# The Fancher law on the trailer spring",
        "",
        "Made by `benchmarks/fancher_identification.py`. Identified on the noisy outer loop; NRMSE of "
        "the force range, against the noisy record / against the noise-free truth.",
        "",
        "| model | CPU s | outer energy (record) | outer energy (truth) | random 1 | random 2 | random 3 |",
        "|---|---|---|---|---|---|---|",
    ]
    for approach in ("closed-form",):
        sig, F_noisy, _ = trailer_record("outer", approach=approach)
        clean, _, F_outer = trailer_record("outer", approach=approach, noise=False)
        randoms = [
            (trailer_record("random", seed=s, approach=approach), trailer_record("random", seed=s, approach=approach, noise=False)) for s in (1, 2, 3)
        ]
        for name, (law, cpu) in models(sig, F_noisy).items():
            row = [
                name,
                f"{cpu:.1f}",
                f"{100 * energy_error(F_noisy, law.simulate(sig.displacement), sig.displacement):+.1f} %",
                f"{100 * energy_error(F_outer, law.simulate(clean.displacement), clean.displacement):+.1f} %",
            ]
            for (r, F_r, _), (rc, _, F_true) in randoms:
                row.append(f"{100 * nrmse(F_r, law.simulate(r.displacement)):.2f} % / {100 * nrmse(F_true, law.simulate(rc.displacement)):.2f} %")
            lines.append("| " + " | ".join(row) + " |")
    lines += ["", "## 600 000 samples", "", "| record | CPU s | wall s | NRMSE of the fit | beta [mm] |", "|---|---|---|---|---|"]
    for name, (sig, F, _) in (
        ("outer loop at 24 kHz", trailer_record("outer", fs=24000.0)),
        ("random input, 6000 s at 100 Hz", trailer_record("random", seed=9, duration=6000.0)),
    ):
        c, w = time.process_time(), time.perf_counter()
        params, report = identify_fancher(sig.time, sig.displacement, F)
        lines.append(
            f"| {name} ({sig.time.size} samples) | {time.process_time() - c:.1f} | "
            f"{time.perf_counter() - w:.1f} | {100 * report.nrmse:.2f} % | {1e3 * params.beta:.3f} |"
        )
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
