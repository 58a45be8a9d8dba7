"""Cost per step of the compiled Masing connector against Exudyn's native spring and compiled EPLS.

The quarter vehicle of ``exleaf bench`` is solved with the native linear spring, the compiled
EPLS connector (both models of the bench spring), and a Masing law in the bench spring's band
(:mod:`exleaf.laws.masing`; a two-length reversal curve shaped like the vehicle's rear spring's,
``data/params/multileaf_masing.json``, its forces scaled to the bench band), compiled
(:mod:`exleaf.exudyn.masing_connector`) and as a Python force function.  Then the truck of
study 06 on 20 s of ISO 8608 class B road at 20 m/s (``exleaf bench --vehicle --masing``).

Times are CPU time, the best of ``--rounds`` interleaved rounds; ratios are to the native spring
(quarter vehicle) and to compiled EPLS (truck) of the same run.

    PYTHONPATH=src python benchmarks/masing_connector_cost.py [--steps N] [--rounds R]
"""

from __future__ import annotations

import argparse
import json
from functools import partial

from exleaf.experiments.bench import BENCH_PARAMS, VARIANTS, best_of_rounds
from exleaf.experiments.vehicle import vehicle_bench
from exleaf.exudyn.bench_model import QuarterVehicle, time_quarter_vehicle
from exleaf.exudyn.connector import add_leaf_spring
from exleaf.laws.masing import Masing, MasingParams
from exleaf.paths import data_dir


def bench_masing() -> Masing:
    """The vehicle rear spring's reversal curve in the bench spring's band: forces scaled by the
    ratio of the loading stiffnesses, ``B`` no softer than the band's loading envelope."""
    rear = json.loads((data_dir() / "params" / "multileaf_masing.json").read_text())
    band = BENCH_PARAMS["elastic-linear"]
    scale = band.k_L / rear["band"]["k_L"]
    return Masing(
        MasingParams(
            band,
            rear["reversal_force"] * scale,
            rear["reversal_length"],
            max(rear["reversal_stiffness"] * scale, band.k_L),
            slow_force=rear["slow_force"] * scale,
            slow_length=rear["slow_length"],
        )
    )


def masing_builder(law, compiled):
    def build(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x0, compiled=compiled)

    return build


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=50_000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    law = bench_masing()
    cases = {
        "native linear spring": VARIANTS["native-linear"],
        "EPLS elastic-linear": VARIANTS["epls-elastic-linear"],
        "EPLS elastic-nonlinear": VARIANTS["epls-elastic-nonlinear"],
        "Masing, compiled": masing_builder(law, True),
        "Masing, Python force": masing_builder(law, False),
    }
    k_L = BENCH_PARAMS["elastic-linear"].k_L
    best = best_of_rounds(
        {name: partial(time_quarter_vehicle, builder, QuarterVehicle(), k_L, args.steps, 1e-4) for name, builder in cases.items()}, args.rounds
    )
    native = best["native linear spring"].cpu
    print(f"quarter vehicle: {args.steps} steps of 1e-4 s, best of {args.rounds} rounds (CPU time)")
    print(f"{'variant':26s} {'us/step':>8s} {'x native':>9s} {'Newton/step':>12s} {'Jacobians/step':>15s}")
    for name, r in best.items():
        print(f"{name:26s} {r.cpu / args.steps * 1e6:8.3f} {r.cpu / native:9.2f} {r.newton_per_step:12.3f} {r.jacobians_per_step:15.4f}")
    report = vehicle_bench(repeats=args.rounds, masing=True)
    rows = report["results"]
    epls = rows["epls"]["cpu_seconds"]
    print(f"\ntruck of study 06: {report['simulated_seconds']:g} s of {report['road']}, best of {report['repeats']} rounds")
    print(f"{'kind':16s} {'CPU [s]':>8s} {'RTF (CPU)':>10s} {'RTF (wall)':>11s} {'CPU / compiled EPLS':>20s}")
    for kind, r in rows.items():
        print(
            f"{kind:16s} {r['cpu_seconds']:8.3f} {report['simulated_seconds'] / r['cpu_seconds']:10.1f} "
            f"{r['real_time_factor']:11.1f} {r['cpu_seconds'] / epls:20.2f}"
        )


if __name__ == "__main__":
    main()
