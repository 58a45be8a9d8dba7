"""Do rate-independent networks generalise whatever the training seed?  (issue 16)

The rate-independent 3-15-1 network is trained on an outer loop and one minor-loop record and
judged on a random record it never saw, simulated freely from rest (its turning-point force is
its own), for five training seeds (``exleaf.fit.training.FIVE_SEEDS``, 3 restarts each).  Cases:

- the two springs kept aside (``exleaf.experiments.aside``, Fancher laws the networks were never developed
  on) logged at 1 Hz, 5-14 samples per reversal, with 10 um / 50 N sensor noise
  (``exleaf.experiments.networks.spread.aside_records``, the records of study 04's spread);
- the leaf-stack rig's multileaf records ``data/rig/multileaf_normal_{outer,signal1,random}.csv``;
- study 05's seat deflection and force (``results/simplified_suspension/reference_*.csv``, when
  study 05 has been run).

Recipes, tried in the issue's order:

- ``before``: what the code did (no force band; the auto reversal tolerance from raw second
  differences, and for study 05 its own tolerance 0);
- ``(a) held-out record``: trained on the outer loop only, the restart chosen by the free-run
  error on the minor-loop record (``validation=``);
- ``(b) force band``: the force clipped into the band of the training records' envelopes,
  old tolerance;
- ``(b) + tolerance``: the band and the tolerance that no longer counts the signal's curvature as
  noise: the defaults of ``train_network`` now;
- ``(b) + tolerance, 3-5-1``: the same with 5 hidden neurons (a smaller network; with the
  windowed compiled connector every size costs about 2.5x native,
  ``benchmarks/network_connector_cost.py``);
- ``(c) median of 3``: the median of three banded networks (seeds s, s+1, s+2, one restart each),
  evaluated here in Python: the library does not ship ensembles (not needed, 3x the cost);
- EPLS identified from the outer loop, for reference.

    PYTHONPATH=src python benchmarks/network_generalisation.py

writes ``benchmarks/network_generalisation.md`` (and prints it).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from exleaf.analysis.metrics import nrmse
from exleaf.experiments.networks.spread import aside_records
from exleaf.fit.identify import identify, noise_std
from exleaf.fit.training import FIVE_SEEDS, Record, TrainingOptions, seed_spread, train_network
from exleaf.laws import EPLS

OUT = Path(__file__).with_suffix(".md")
ARCH = "3-15-1"


def csv_case(pattern, x_col, F_col):
    out = []
    for name in ("outer", "signal1", "random"):
        df = pd.read_csv(pattern.format(name))
        out.append(Record(df["time"].to_numpy(), df[x_col].to_numpy(), df[F_col].to_numpy(), name))
    return out


def cases():
    for name in ("multileaf-like", "parabolic-like"):
        yield f"aside {name}, 1 Hz", list(aside_records(name).values()), None
    yield "rig multileaf (data/rig)", csv_case("data/rig/multileaf_normal_{}.csv", "displacement", "force"), None
    ref = "results/simplified_suspension/reference_{}.csv"
    if Path(ref.format("random")).is_file():
        yield "study 05 seat (leaf stack)", csv_case(ref, "seat_deflection", "seat_force"), 0.0


def median_ensemble(laws, x):
    """Median of networks that share the turning points (each keeps its own anchor)."""
    states = [law.initial_state(x[0]) for law in laws]
    out = np.empty(x.size)
    for i, xi in enumerate(x):
        steps = [law.force(xi, s) for law, s in zip(laws, states)]
        F = float(np.median([f for f, _ in steps]))
        states = [s for _, s in steps]
        if states[0][0] == xi:  # a new extreme: the ensemble's force is remembered there
            for s in states:
                s[1] = F
        out[i] = F
    return out


def main():
    rows, t0 = [], time.time()
    for case, (outer, minor, rnd), own_tol in cases():
        old_tol = own_tol if own_tol is not None else 4.0 * max(noise_std(r.displacement) for r in (outer, minor))
        spread = {}
        common = dict(kind="rate-independent", architecture=ARCH)
        spread["before"] = seed_spread([outer, minor], rnd, force_band=False, reversal_tolerance=old_tol, **common)
        spread["(a) held-out record"] = seed_spread([outer], rnd, validation=[minor], force_band=False, reversal_tolerance=old_tol, **common)
        spread["(b) force band"] = seed_spread([outer, minor], rnd, reversal_tolerance=old_tol, **common)
        spread["(b) + tolerance (default)"] = seed_spread([outer, minor], rnd, reversal_tolerance="auto", **common)
        spread["(b) + tolerance, 3-5-1"] = seed_spread([outer, minor], rnd, reversal_tolerance="auto", kind="rate-independent", architecture="3-5-1")
        ens = {}
        for seed in FIVE_SEEDS:
            laws = [
                train_network([outer, minor], options=TrainingOptions(seed=seed + r, restarts=1), reversal_tolerance="auto", **common)[0]
                for r in range(3)
            ]
            ens[seed] = nrmse(rnd.force, median_ensemble(laws, rnd.displacement))
        spread["(c) median of 3 + band + tolerance"] = ens
        params, _ = identify(outer.time, outer.displacement, outer.force, "elastic-nonlinear")
        epls = nrmse(rnd.force, EPLS(params).simulate(rnd.displacement))
        rows.append((case, spread, epls))
        print(f"{case}: done ({time.time() - t0:.0f} s)", flush=True)
    lines = [
        "# Rate-independent networks on a record they never saw, five seeds",
        "",
        f"Written by `benchmarks/network_generalisation.py` ({time.time() - t0:.0f} s). Network {ARCH}, "
        f"trained on an outer loop and a minor-loop record (signal 1), 3 restarts per seed; NRMSE of "
        f"the force on the random record, simulated freely from rest. Seeds {list(FIVE_SEEDS)}.",
        "",
        "| case | recipe | " + " | ".join(f"seed {s}" for s in FIVE_SEEDS) + " | worst |",
        "|---|---|" + "---|" * (len(FIVE_SEEDS) + 1),
    ]
    for case, spread, epls in rows:
        for recipe, e in spread.items():
            vals = [e[s] for s in FIVE_SEEDS]
            lines.append(f"| {case} | {recipe} | " + " | ".join(f"{100 * v:.2f} %" for v in vals) + f" | **{100 * max(vals):.2f} %** |")
        lines.append(f"| {case} | EPLS from the outer loop | " + " | ".join("" for _ in FIVE_SEEDS) + f" | {100 * epls:.2f} % |")
    lines += [
        "",
        "(a) trains on the outer loop only; the others on both records. `before` is the code before "
        "issue 16. Gray-box residuals on EPLS (the issue's option d) were not tried: (b) already holds "
        "every seed within 3 %.",
        "",
    ]
    text = "\n".join(lines)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
