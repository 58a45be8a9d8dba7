"""Where the bench truck's step goes (``exleaf bench --vehicle``: 20 s of ISO 8608 class B at 20 m/s, h = 5 ms).

The truck of study 06 (small-angle coordinates, :mod:`exleaf.descriptions.vehicle_small_angle`) with
compiled EPLS springs, solved as :func:`exleaf.exudyn.vehicle.simulate_vehicle` solves it, and variants
that each change one thing:

- ``post-step timed``        the shipped model, with the springs' post-step function timed from inside,
- ``native springs``         Exudyn's linear spring (k_L, no user function, no post-step) in place of
                             each leaf spring: wrong physics, the vehicle's own cost,
- ``native springs, no sensors`` and the sensors never written (their cost),
- ``sparse solver``          ``linearSolver.solverType = EigenSparse`` instead of the dense default,
- ``Jacobian every N steps`` a new Jacobian every N steps (the shipped run keeps its first one),
- ``relTol 1e-5 / 1e-4``     looser Newton tolerance (changes the results: a cost reference only).

CPU time, the best of ``--rounds`` interleaved rounds (the machine is shared); ratios are to the
shipped model in the same run.  Also the Newton iterations per step and the Jacobians per run.

The truck's earlier model (three rigid bodies, two generic joints: 18 coordinates, 12 constraint
equations) measured, with native springs and no sensors, 31.2 µs per step at 3.01 Newton iterations
against 6.6 µs at 1.00 for the small-angle model in the same process (best of three interleaved
rounds, a prototype of this stop); an ``ObjectKinematicTree`` with the same ten coordinates and the
springs, dampers and tyres on ``MarkerKinematicTreeRigid`` markers measured 436 µs (ratio 14.0).

    python benchmarks/vehicle_step_cost.py [--rounds R] [--write [FILE.md]]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import exudyn as exu

from exleaf.descriptions.vehicle import load_vehicle
from exleaf.experiments.vehicle import RTF_ROAD, Config, build_laws, roads
from exleaf.exudyn.connector_registry import spring_registry
from exleaf.exudyn.vehicle import build_vehicle, simulation_settings
from exleaf.paths import data_dir

H = 5e-3


def _native_springs(mbs, veh, laws, ss):
    mbs.SetPostStepUserFunction(0)
    for (axle, _side), hs in veh.springs.items():
        mbs.SetObjectParameter(hs.spring.object, "springForceUserFunction", 0)
        mbs.SetObjectParameter(hs.spring.object, "stiffness", float(laws[axle].params.k_L))


def _no_sensors(mbs, veh, laws, ss):
    ss.solution.sensors.writePeriod = 1e9


def _sparse(mbs, veh, laws, ss):
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse


def _jacobian_every(n):
    def change(mbs, veh, laws, ss):
        publish, count = veh.road.pre_step, [0]

        def pre_step(mbs_, t):
            publish(mbs_, t)
            count[0] += 1
            if count[0] % n == 0:
                mbs_.solverSignalJacobianUpdate = True
            return True

        mbs.SetPreStepUserFunction(pre_step)

    return change


def _tolerance(rel):
    def change(mbs, veh, laws, ss):
        ss.timeIntegration.newton.relativeTolerance = rel

    return change


def _timed_post_step(clock):
    def change(mbs, veh, laws, ss):
        inner = spring_registry(mbs).post_step  # the function add_leaf_spring installed
        cpu = time.process_time

        def post_step(mbs_, t):
            c0 = cpu()
            ok = inner(mbs_, t)
            clock[0] += cpu() - c0
            clock[1] += 1
            return ok

        mbs.SetPostStepUserFunction(post_step)

    return change


def solve(spec, laws, drive, changes=()):
    """One solve of the truck; returns ``(cpu_seconds, newton_iterations_per_step, jacobians)``."""
    steps = int(round(drive.duration / H))
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    veh = build_vehicle(mbs, spec, laws, drive, H, compiled=True)
    mbs.Assemble()
    ss = simulation_settings(H, steps)
    for change in changes:
        change(mbs, veh, laws, ss)
    c0 = time.process_time()
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    cpu = time.process_time() - c0
    it = mbs.sys["dynamicSolver"].it
    return cpu, it.newtonStepsCount / steps, it.newtonJacobiCount


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument(
        "--write",
        nargs="?",
        type=Path,
        const=Path(__file__).with_suffix(".md"),
        default=None,
        help="also write the table to this markdown file (default: next to this script)",
    )
    args = ap.parse_args()
    spec = load_vehicle(data_dir() / Config.vehicle)
    laws = build_laws(spec, ("epls/compiled",))[0]["epls/compiled"]
    drive = roads()[RTF_ROAD]
    post_clock = [0.0, 0]
    variants = {
        "shipped (compiled EPLS)": (),
        "post-step timed": (_timed_post_step(post_clock),),
        "native springs": (_native_springs,),
        "native springs, no sensors": (_native_springs, _no_sensors),
        "sparse solver": (_sparse,),
        "Jacobian every 10 steps": (_jacobian_every(10),),
        "Jacobian every 50 steps": (_jacobian_every(50),),
        "relTol 1e-5": (_tolerance(1e-5),),
        "relTol 1e-4": (_tolerance(1e-4),),
    }
    best = {}
    for name, changes in variants.items():  # warm-up: numba compiles or loads its caches
        solve(spec, laws, drive, changes)
    post_clock[:] = [0.0, 0]
    for _ in range(args.rounds):
        for name, changes in variants.items():
            cpu, iters, jacobians = solve(spec, laws, drive, changes)
            if name not in best or cpu < best[name][0]:
                best[name] = (cpu, iters, jacobians)
    steps = drive.duration / H
    us = {name: b[0] / steps * 1e6 for name, b in best.items()}
    post = post_clock[0] / max(post_clock[1], 1) * 1e6
    lines = [
        f"{drive.duration:g} s of {RTF_ROAD}, h = {H * 1e3:g} ms, best of {args.rounds} interleaved rounds, CPU time.",
        "",
        "| variant | CPU s | µs/step | Newton it/step | Jacobians | × real time (CPU) | ratio |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    base = best["shipped (compiled EPLS)"][0]
    for name, (cpu, iters, jacobians) in best.items():
        lines.append(f"| {name} | {cpu:.3f} | {us[name]:.1f} | {iters:.3f} | {jacobians} | {drive.duration / cpu:.0f} | {cpu / base:.3f} |")
    shipped, native, bare = us["shipped (compiled EPLS)"], us["native springs"], us["native springs, no sensors"]
    lines += [
        "",
        "Split of the shipped step (µs): "
        f"the springs' post-step function {post:.1f} (timed from inside, mean over the rounds); "
        f"the rest of the compiled springs (their expressions, Exudyn calling the post-step) "
        f"{shipped - native - post:.1f}; the sensors {native - bare:.1f}; the vehicle itself "
        f"(native springs, no sensors) {bare:.1f}, which alone is {drive.duration / (bare * steps * 1e-6):.0f}× "
        f"real time.  200× real time is {drive.duration / 200 / steps * 1e6:.1f} µs per step.",
    ]
    print("\n".join(lines))
    if args.write:
        text = (
            "# Where the bench truck's step goes\n\n`python benchmarks/vehicle_step_cost.py --write` "
            "(the variants and the earlier models' figures: the script's docstring).\n\n" + "\n".join(lines) + "\n"
        )
        args.write.write_text(text, encoding="utf-8")
        print(f"wrote {args.write}")


if __name__ == "__main__":
    main()
