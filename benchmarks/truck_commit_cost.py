"""The compiled EPLS springs of the truck committed after Newton or after each step.

The truck of study 06 on the road of ``exleaf bench --vehicle`` (20 s of class B road, 5 ms
steps), its four compiled EPLS springs (fixed and continuous loaded length) committed either by
the post-Newton commit (``exleaf.exudyn.compiled_epls_newton``, which hands the springs back
to the post-step commit once turning points on the envelopes come too often) or by the
post-step commit alone (as where Exudyn's discontinuous iterations are too few).  Each kind
drives the road's first second once untimed, then the rounds alternate; per kind and commit
the fastest round's CPU time counts (the machine may be shared).

    python benchmarks/truck_commit_cost.py [--rounds R]
"""

from __future__ import annotations

import argparse
import dataclasses

from exleaf.experiments import vehicle
from exleaf.exudyn import connector_registry
from exleaf.exudyn.compiled_epls_newton import MIN_DISCONTINUOUS_ITERATIONS
from exleaf.exudyn.vehicle import simulate_vehicle
from exleaf.paths import data_dir

KINDS = ("epls/compiled", "epls_variable/compiled")
#: commit -> the fewest discontinuous iterations the post-Newton commit asks for (more than
#: Exudyn allows: it never starts)
COMMITS = {"post-Newton": MIN_DISCONTINUOUS_ITERATIONS, "post-step": 10**6}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    spec = vehicle.load_vehicle(data_dir() / vehicle.Config.vehicle)
    laws, _, _ = vehicle.build_laws(spec, KINDS)
    drive = vehicle.roads()[vehicle.RTF_ROAD]
    warm = dataclasses.replace(drive, duration=1.0)

    def solve(kind, commit, road):
        connector_registry.MIN_DISCONTINUOUS_ITERATIONS = COMMITS[commit]
        try:
            return simulate_vehicle(spec, laws[kind], road, h=5e-3, compiled=True)[1]["cpu_time_s"]
        finally:
            connector_registry.MIN_DISCONTINUOUS_ITERATIONS = MIN_DISCONTINUOUS_ITERATIONS

    for kind in KINDS:
        for commit in COMMITS:
            solve(kind, commit, warm)
    best = {}
    for _ in range(args.rounds):
        for kind in KINDS:
            for commit in COMMITS:
                cpu = solve(kind, commit, drive)
                best[kind, commit] = min(best.get((kind, commit), cpu), cpu)
    print(f"{drive.duration:g} s of road, 5 ms steps, best of {args.rounds} rounds (CPU time)")
    for (kind, commit), cpu in best.items():
        print(f"{kind:24s} {commit:12s} {cpu:7.3f} s  {drive.duration / cpu:6.1f}x real time")


if __name__ == "__main__":
    main()
