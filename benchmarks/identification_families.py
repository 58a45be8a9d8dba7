"""Identification benchmark on test springs of families exleaf was not tuned on.

For each spring kept aside (:data:`exleaf.experiments.test_springs.ASIDE`: a tabulated spring with
stiffening ends and a narrow band, a multi-leaf-like Iwan spring, a progressive-slip Bouc–Wen
spring) and the trailer spring (:mod:`exleaf.experiments.trailer`), a noisy random record
(seed 0, 100 s at 25 Hz) is identified by :func:`exleaf.fit.auto.identify_auto`; every law kind
(fitted on the first 70 % of that record, as ``--model auto`` fits it) and the auto winner
(refitted on the whole record) are then checked against the spring's noise-free force on a
fresh random record (seed 1) and on the outer loop (energy dissipated per cycle).  A second
``auto`` row identifies from the noisy outer loop instead.

Run: ``python benchmarks/identification_families.py [--out benchmarks/identification_families.md]``.
"""

from __future__ import annotations

import argparse
import time

from exleaf.analysis.metrics import energy_error, nrmse
from exleaf.experiments import test_springs as ts
from exleaf.experiments.trailer import trailer_record
from exleaf.fit.auto import CANDIDATES, identify_auto
from exleaf.laws.registry import make_law

FS, DURATION = 25.0, 100.0
#: NRMSE bounds of the auto winner on the fresh random record: multi-leaf-like and progressive-slip springs, trailer
TARGETS = {"iwan-multileaf": 0.03, "boucwen-progressive": 0.03, "trailer": 0.015}


def records(name):
    """(identification random, fresh random, outer) as (Signal, noisy force, true force)."""
    if name == "trailer":
        return (
            trailer_record("random", seed=0, fs=FS, duration=DURATION),
            trailer_record("random", seed=1, fs=FS, duration=DURATION),
            trailer_record("outer", seed=0, fs=FS),
        )
    return (
        ts.test_record(name, "random", seed=0, fs=FS, duration=DURATION),
        ts.test_record(name, "random", seed=1, fs=FS, duration=DURATION),
        ts.test_record(name, "outer", seed=0, fs=FS),
    )


def scores(params, fresh, outer):
    """NRMSE on the fresh random record and energy error on the outer loop, against the true force."""
    law = make_law(params)
    (sr, _, Fr), (so, _, Fo) = fresh, outer
    return nrmse(Fr, law.simulate(sr.displacement)), energy_error(Fo, law.simulate(so.displacement), so.displacement)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="benchmarks/identification_families.md")
    ap.add_argument("--springs", nargs="*", default=list(ts.ASIDE) + ["trailer"])
    args = ap.parse_args(argv)
    rows = [
        "| spring | law | identified from | NRMSE held-out (30 % of the record) | NRMSE fresh random | energy error outer cycle | parameters |",
        "|---|---|---|---|---|---|---|",
    ]
    summary = []
    for name in args.springs:
        ident, fresh, outer = records(name)
        (s, F, _) = ident
        t0 = time.process_time()
        fits = {}
        params, fit = identify_auto(s.time, s.displacement, F, fits=fits)
        cpu = time.process_time() - t0
        table = {r["law"]: r for r in fit["auto"]["table"]}
        winner = fit["auto"]["winner"]
        n_auto, e_auto = scores(params, fresh, outer)
        rows.append(
            f"| {name} | **auto → {winner}** | random (refitted on all of it) | "
            f"{100 * table[winner]['nrmse_held_out']:.2f} % | **{100 * n_auto:.2f} %** | "
            f"{100 * e_auto:+.1f} % | {table[winner]['parameters']} |"
        )
        so, Fo, _ = outer
        p_o, fit_o = identify_auto(so.time, so.displacement, Fo)
        n_o, e_o = scores(p_o, fresh, outer)
        won = {r["law"]: r for r in fit_o["auto"]["table"]}[fit_o["auto"]["winner"]]
        rows.append(
            f"| {name} | auto → {fit_o['auto']['winner']} | outer loop | {100 * won['nrmse_held_out']:.2f} % | "
            f"{100 * n_o:.2f} % | {100 * e_o:+.1f} % | {won['parameters']} |"
        )
        for law in CANDIDATES:
            r = table.get(law)
            if law not in fits:
                rows.append(f"| {name} | {law} | random (first 70 %) | failed: {r.get('error', '?')} | | | |")
                continue
            n_r, e_r = scores(fits[law], fresh, outer)
            rows.append(
                f"| {name} | {law} | random (first 70 %) | {100 * r['nrmse_held_out']:.2f} % | "
                f"{100 * n_r:.2f} % | {100 * e_r:+.1f} % | {r['parameters']} |"
            )
        target = "" if name not in TARGETS else (f"; target <= {100 * TARGETS[name]:.1f} % {'met' if n_auto <= TARGETS[name] else '**missed**'}")
        summary.append(
            f"- {name}: auto picks **{winner}**, NRMSE {100 * n_auto:.2f} % on a fresh random record "
            f"(energy error of the outer cycle {100 * e_auto:+.1f} %; {cpu:.0f} s CPU for the auto fit)" + target
        )
        print(summary[-1], flush=True)
    text = [
        "# Identification benchmark: test springs of families exleaf was not tuned on",
        "",
        "`python benchmarks/identification_families.py` (the springs kept aside, "
        "`exleaf.experiments.test_springs.ASIDE = " + repr(ts.ASIDE) + "`, fixed before any result was seen, "
        "and the trailer spring of `exleaf.experiments.trailer` at 25 Hz).",
        "",
        "Identification record: a noisy random record (seed 0, 100 s at 25 Hz: 2500 samples). "
        "Each law kind is fitted on its first 70 % as `--model auto` fits it (held-out NRMSE: its last 30 %); "
        "the auto winner is refitted on the whole record. Checked against the spring's noise-free force: "
        "NRMSE on a fresh random record (seed 1), energy dissipated per cycle on the outer loop (two cycles "
        "over the stroke). The second auto row identifies from the noisy outer loop instead.",
        "",
        "The parameters column of the outer-loop auto row is the winner's count; cost per step of each "
        "kind: `exleaf.fit.auto.COST_PER_STEP` (static figures from `exleaf bench`).",
        "",
        *summary,
        "",
        *rows,
        "",
    ]
    with open(args.out, "w") as fh:
        fh.write("\n".join(text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
