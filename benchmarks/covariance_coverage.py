"""The parameter bands of each covariance source on a rig record they were not made from.

For each spring of the truck (``multileaf``, ``parabolic``) and each of its records of another
excitation (``random``, ``signal1``, normal layout), the EPLS parameter file (fixed loaded length)
gets its covariance on the outer-loop record by each source of
:func:`exleaf.fit.covariance.epls_covariance`: ``fit`` (white noise), ``hac`` (Newey–West) and
``records`` built from the *other* excitation record only, so the record checked is never one the
covariance saw.  200 parameter sets drawn from each run along the held-out record (the
identification's residual: the law from the record's first turning point); per sample the
5–95 % band of their forces.  Reported: the share of the held-out record's samples whose
leaf-stack force lies inside the band (a calibrated band holds 90 %), and the band's median
width in % of the record's force range.  A covariance whose draws the outer-loop record all
refuses (:func:`~exleaf.fit.covariance.draw_epls` gives up) is reported as such.  The check is of the parameter band alone: the choice
of law, the other half of the campaigns' bands, is not part of it.  Writes
``benchmarks/covariance_coverage.md``.

    PYTHONPATH=src python benchmarks/covariance_coverage.py [-o FILE.md]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from exleaf.errors import ExleafError
from exleaf.experiments import load_record
from exleaf.fit.covariance import COVARIANCE_KINDS, draw_epls, epls_covariance
from exleaf.fit.record_spread import record_problem
from exleaf.io import atomic_write_text
from exleaf.params import load_params
from exleaf.paths import data_dir

SPRINGS = ("multileaf", "parabolic")
HELD_OUT = ("random", "signal1")
DRAWS = 200
SEED = 7


def columns(name: str) -> tuple:
    df = load_record(name)
    return tuple(df[c].to_numpy() for c in ("time", "displacement", "force"))


def band_check(cov, held, layout) -> tuple[float, float]:
    """(share of the held-out samples inside the draws' 5–95 % force band, median width / range)."""
    _, x, F = held
    problem = record_problem(cov.coordinates, x, F, layout)
    c = cov.coordinates
    forces = np.array([problem.residual(np.append(c.theta(c.values_of(p)), 0.0)) + problem.F for p in draw_epls(cov, DRAWS, SEED)])
    lo, hi = np.percentile(forces, [5.0, 95.0], axis=0)
    inside = (problem.F >= lo) & (problem.F <= hi)
    return float(inside.mean()), float(np.median(hi - lo) / np.ptp(problem.F))


def main(out: Path) -> None:
    t0 = time.perf_counter()
    rows = []
    for spring in SPRINGS:
        params = load_params(data_dir() / "params" / f"{spring}_epls.json")
        outer = columns(f"{spring}_normal_outer")
        for held_name in HELD_OUT:
            held = columns(f"{spring}_normal_{held_name}")
            other = [columns(f"{spring}_normal_{s}")[1:] for s in HELD_OUT if s != held_name]
            for kind in COVARIANCE_KINDS:
                cov = epls_covariance(*outer, params, kind=kind, others=other if kind == "records" else ())
                try:
                    share, width = band_check(cov, held, params.layout)
                except ExleafError as e:  # no draw the outer-loop record accepts
                    share, width = float("nan"), float("nan")
                    print(f"{spring} / {held_name} / {kind}: {e}")
                rows.append((spring, held_name, kind, share, width))
    lines = [
        "# Parameter bands on a record the covariance did not see: measured figures",
        "",
        "Produced by `PYTHONPATH=src python benchmarks/covariance_coverage.py` "
        f"({time.perf_counter() - t0:.0f} s). {DRAWS} EPLS parameter sets (fixed loaded length, the truck's parameter "
        "files) drawn from each covariance of the fit on the outer-loop record; `records` uses the other excitation "
        "record only. Share of the held-out record's samples whose leaf-stack force lies inside the draws' 5–95 % "
        "force band (a calibrated band: 90 %), and the band's median width in % of the record's force range. "
        "Parameter band alone (no choice of law).",
        "",
        "| spring | held-out record | covariance | samples inside | median width |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {s} | {h} | {k} | {100 * a:.0f} % | {100 * w:.2f} % |" if np.isfinite(a) else f"| {s} | {h} | {k} | no draw passes the record check | |"
        for s, h, k, a, w in rows
    ]
    atomic_write_text(out, "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=Path(__file__).with_suffix(".md"))
    main(ap.parse_args().output)
