"""Where the compiled network connector's cost per step goes, against Exudyn's native spring.

The quarter vehicle of ``exleaf bench`` is solved with the native linear spring, the compiled
EPLS connector, and the compiled rate-independent network connector in several forms:

- ``network post-step, k_L·x``  the network connector's post-step and commits with a trivial
  force expression (wrong physics, a cost reference);
- ``3-H-1``                     gray-box networks of the bench spring with H hidden neurons
  (inside a window the expression is a polynomial whatever H: the slope over H is small);
- ``3-15-1, network every time`` no windows: the network itself in every evaluation (the
  previous expression; what the windows save);
- ``3-15-1 without band``       the same network without its force band (the clip's cost);
- ``3-15-1, no Jacobian signal`` without the stiffness-change kinks (what they save in Newton
  iterations);
- the bench's velocity network 2-15-1, compiled and with the Python force function.

Times are CPU time, the best of ``--rounds`` interleaved rounds; ratios are to the native
spring of the same run.

    PYTHONPATH=src python benchmarks/network_connector_cost.py [--steps N] [--rounds R]
"""

from __future__ import annotations

import argparse
from contextlib import ExitStack, contextmanager
from functools import partial

from exleaf.experiments.bench import BENCH_PARAMS, VARIANTS, best_of_rounds
from exleaf.exudyn import network_connector
from exleaf.exudyn.bench_model import QuarterVehicle, time_quarter_vehicle
from exleaf.exudyn.connector import add_leaf_spring
from exleaf.fit.training import TrainingOptions, graybox_network
from exleaf.laws import EPLS
from exleaf.laws.network import TurningPointNetwork


def bench_like_network(hidden: int):
    """A gray-box 3-H-1 of the bench spring, trained as ``exleaf.experiments.bench.bench_network`` trains its own."""
    law, _ = graybox_network(
        EPLS(BENCH_PARAMS["elastic-nonlinear"]),
        -0.08,
        -0.005,
        "rate-independent",
        architecture=f"3-{hidden}-1",
        options=TrainingOptions(seed=0, restarts=1, max_epochs=60, max_samples=2000),
        ratios=(1.0,),
    )
    return law


@contextmanager
def patched(name, value):
    old = getattr(network_connector, name)
    setattr(network_connector, name, value)
    try:
        yield
    finally:
        setattr(network_connector, name, old)


def network_builder(law, **settings):
    """Builds the compiled connector of ``law`` with module attributes of
    :mod:`exleaf.exudyn.network_connector` set to ``settings`` while it is built."""

    def build(mbs, m_axle, m_chassis, x0):
        with ExitStack() as stack:
            for name, value in settings.items():
                stack.enter_context(patched(name, value))
            return add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x0, compiled=True)

    return build


def without_windows(algebra, x_ext, d, B, C, window, symbolic_force=network_connector.symbolic_force):
    """The connector's expression with windows that end before they start: the network itself
    in every evaluation (the post-step still fits the windows)."""
    P, m, _, clip = window
    return symbolic_force(algebra, x_ext, d, B, C, (P, m, -1e30, clip))


def cases():
    nets = {h: bench_like_network(h) for h in (1, 5, 15, 30)}
    unbanded = TurningPointNetwork(nets[15].net, nets[15].reversal_tolerance)
    k_L = BENCH_PARAMS["elastic-linear"].k_L
    out = {
        "native linear spring": VARIANTS["native-linear"],
        "EPLS elastic-linear": VARIANTS["epls-elastic-linear"],
        "network post-step, k_L·x": network_builder(nets[15], symbolic_force=lambda *args: lambda x: k_L * x),
    }
    out.update({f"network 3-{h}-1": network_builder(law) for h, law in nets.items()})
    out["network 3-15-1, network every time"] = network_builder(nets[15], symbolic_force=without_windows)
    out["network 3-15-1 without band"] = network_builder(unbanded)
    out["network 3-15-1, no Jacobian signal"] = network_builder(nets[15], STIFFNESS_CHANGE=1e300)
    out["velocity 2-15-1"] = VARIANTS["nn-velocity-2-15-1"]
    out["velocity 2-15-1, Python force"] = VARIANTS["nn-velocity-2-15-1-python"]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=50_000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    k_L = BENCH_PARAMS["elastic-linear"].k_L
    best = best_of_rounds(
        {name: partial(time_quarter_vehicle, builder, QuarterVehicle(), k_L, args.steps, 1e-4) for name, builder in cases().items()}, args.rounds
    )
    native = best["native linear spring"].cpu
    print(f"{args.steps} steps of 1e-4 s, best of {args.rounds} rounds (CPU time)")
    print(f"{'variant':36s} {'us/step':>8s} {'x native':>9s} {'Newton/step':>12s} {'Jacobians/step':>15s}")
    for name, r in best.items():
        print(f"{name:36s} {r.cpu / args.steps * 1e6:8.3f} {r.cpu / native:9.2f} {r.newton_per_step:12.3f} {r.jacobians_per_step:15.4f}")


if __name__ == "__main__":
    main()
