"""Exudyn's native friction spring as a baseline against EPLS on the rig records.

Each model is identified on the outer loop of the leaf-stack rig (``data/rig/<spring>_normal_outer.csv``)
with ``exleaf identify`` and predicts the two records it has not seen (``signal1``, ``random``)
with ``exleaf simulate``; the NRMSE is :func:`exleaf.analysis.metrics.nrmse` of the predicted
against the recorded force (of the record's force range).  The models:

- ``exudyn-friction``: a linear spring beside a Jenkins element, the law of Exudyn's
  ``ObjectConnectorCoordinateSpringDamperExt`` (:mod:`exleaf.laws.friction`; four parameters);
  also run on Exudyn's own connector in the dynamic solver
  (:func:`exleaf.exudyn.rig.simulate_record`, ``compiled=True``), the way an Exudyn user runs it;
- EPLS elastic-linear with the seed's straight lines (``--model elastic-linear``);
- EPLS curved (``--model elastic-nonlinear --envelope curve --transition exponential``).

    PYTHONPATH=src python benchmarks/friction_baseline.py [--out benchmarks/friction_baseline.md]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from exleaf.analysis.metrics import nrmse
from exleaf.cli import main as exleaf
from exleaf.laws.registry import load_law
from exleaf.paths import data_dir

SPRINGS = ("multileaf", "parabolic")
SIGNALS = ("outer", "signal1", "random")
MODELS = {
    "exudyn-friction": ["--model", "exudyn-friction"],
    "EPLS elastic-linear, lines": ["--model", "elastic-linear", "--accept-poor-fit"],  # the seed's lines miss the loop's energy
    "EPLS curved, exponential transition": ["--model", "elastic-nonlinear", "--envelope", "curve", "--transition", "exponential"],
}


def record(spring: str, signal: str) -> Path:
    return data_dir() / "rig" / f"{spring}_normal_{signal}.csv"


def run_cli(*args) -> None:
    with contextlib.redirect_stderr(io.StringIO()):
        code = exleaf([str(a) for a in args])
    if code != 0:
        raise SystemExit(f"exleaf {' '.join(map(str, args))} failed ({code})")


def predicted(model: Path, rec: Path, out: Path) -> float:
    """NRMSE of ``exleaf simulate MODEL REC`` against the record's force."""
    run_cli("simulate", model, rec, "-o", out)
    df = pd.read_csv(out)
    return nrmse(df["force"].to_numpy(), df["force_predicted"].to_numpy())


def native(model: Path, rec: Path) -> float:
    """NRMSE of the friction law on Exudyn's native connector, dynamic solver."""
    from exleaf.exudyn.rig import simulate_record

    df = pd.read_csv(rec)
    F = simulate_record(load_law(model), df["time"].to_numpy(), df["displacement"].to_numpy(), solver="dynamic", compiled=True)
    return nrmse(df["force"].to_numpy(), F)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the markdown table here too")
    args = ap.parse_args()
    lines = [
        "# Exudyn's native friction spring against EPLS on the rig records",
        "",
        "Made by `benchmarks/friction_baseline.py`. Identified on `<spring>_normal_outer.csv` by "
        "`exleaf identify`, predicted by `exleaf simulate` (core engine) unless marked; NRMSE of the "
        "record's force range (`exleaf.analysis.metrics.nrmse`). `outer` is the fit itself.",
        "",
        "| spring | model | identify CPU s (warm) | outer (fit) | signal1 | random |",
        "|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for options in MODELS.values():  # compile the numba kernels before anything is timed
            run_cli("identify", record(SPRINGS[-1], "outer"), *options, "-o", tmp / "warm.json", "-q")
        for spring in SPRINGS:
            for name, options in MODELS.items():
                model = tmp / f"{spring}-{options[1]}-{len(options)}.json"
                c = time.process_time()
                run_cli("identify", record(spring, "outer"), *options, "-o", model, "-q")
                cpu = time.process_time() - c
                errors = [predicted(model, record(spring, s), tmp / "pred.csv") for s in SIGNALS]
                lines.append(f"| {spring} | {name} | {cpu:.1f} | " + " | ".join(f"{100 * e:.2f} %" for e in errors) + " |")
                if options[1] == "exudyn-friction":
                    errors = [native(model, record(spring, s)) for s in SIGNALS]
                    lines.append(
                        f"| {spring} | {name}, Exudyn's native connector (dynamic solver) | | "
                        + " | ".join(f"{100 * e:.2f} %" for e in errors)
                        + " |"
                    )
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
