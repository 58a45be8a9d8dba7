"""``exleaf bench [--json] [--steps N] [--repeats R] [--variant NAME ...]`` and
``exleaf bench --vehicle [--masing] [--json]``."""

from __future__ import annotations

import json

from ..errors import ExleafError


def register(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="cost per step of the leaf-spring connectors vs Exudyn's native spring",
        description="Run the quarter-vehicle model (chassis on the leaf spring on the axle "
        "on a tyre spring) with Exudyn's native linear spring and with each "
        "exleaf connector, in this process one after the other, and report "
        "seconds, steps/s and the ratio to native.",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    p.add_argument("--steps", type=int, default=100_000, help="time steps per solve (default 100000)")
    p.add_argument("--step-size", type=float, default=1e-4, help="time step [s] (default 1e-4)")
    p.add_argument("--repeats", type=int, default=3, help="rounds of one solve per variant, the fastest counts (default 3)")
    p.add_argument("--variant", action="append", metavar="NAME", help="run only these variants (repeatable); native-linear always runs")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.add_argument(
        "--vehicle",
        action="store_true",
        help="instead: the truck of study 06 on 20 s of ISO 8608 class B road at 20 m/s with each "
        "connector kind (linear, epls, epls-continuous, network); simulated seconds, CPU and "
        "wall seconds and real-time factor per kind (each kind warmed up untimed on the road's "
        "first second, then the fastest of --repeats interleaved rounds)",
    )
    p.add_argument(
        "--masing", action="store_true", help="with --vehicle: also the Masing law, compiled (masing) and as a Python force function (masing-python)"
    )
    p.set_defaults(func=run)


def run(args) -> int:
    if args.masing and not args.vehicle:
        raise ExleafError("--masing goes with --vehicle")
    if args.vehicle:
        from ..experiments.vehicle import vehicle_bench

        report = vehicle_bench(repeats=args.repeats, masing=args.masing)
        if args.json:
            print(json.dumps(report))
        else:
            print(f"{report['simulated_seconds']:g} s of {report['road']} (step {report['step_size']:g} s, fastest of {report['repeats']} rounds)")
            for kind, r in report["results"].items():
                print(
                    f"{kind:16s} "
                    + (
                        f"failed: {r['failed']}"
                        if "failed" in r
                        else f"CPU {r['cpu_seconds']:7.3f} s  wall {r['wall_seconds']:7.3f} s  real-time factor {r['real_time_factor']:7.1f}"
                    )
                )
        return 0
    from ..experiments.bench import format_table, run_bench
    from ..progress import Progress

    with Progress(f"bench, {args.steps} steps x {args.repeats} rounds per variant", quiet=args.quiet):
        report = run_bench(steps=args.steps, step_size=args.step_size, variants=args.variant, repeats=args.repeats)
    print(json.dumps(report) if args.json else format_table(report))
    return 0
