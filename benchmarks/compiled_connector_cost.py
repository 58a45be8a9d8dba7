"""Where the compiled EPLS connector's cost per step goes, against Exudyn's native spring.

The quarter vehicle of ``exleaf bench`` is solved with the native linear spring, with the
compiled EPLS connector as shipped, and with stripped-down versions of it that add one piece
at a time to a compiled spring whose force is just ``k_L·x`` (wrong physics, a cost reference):

- ``k_L·x, no post-step``    the symbolic user function call alone,
- ``k_L·x + empty post-step`` Exudyn calling a Python post-step function that does nothing,
- ``... + read``             that function reading the deflection (the force argument),
- ``... + read + publish``   and publishing it as ``x_prev`` (one ``SetValue``),
- ``k_L·x + post-Newton: read`` the same read from a post-Newton function instead (what the
  shipped connector's commit is called from),
- ``k_L·x + post-step``      the registry's post-step commit,
- ``EPLS <model>``           the shipped connector (its post-Newton commit and expression),
- ``EPLS <model>, post-step commit`` the same committed by the post-step function (publishing
  ``x_prev`` on the envelopes, elastic-nonlinear always), as with explicit solvers,
- ``EPLS elastic-linear, x_prev every step`` the post-step commit publishing ``x_prev`` after
  every step (it otherwise skips the publish while the spring is inside the band),
- ``EPLS elastic-nonlinear, no ramp kinks`` the same, without the kinks inside the transition
  (fewer Jacobians, more Newton iterations),
- ``native friction spring``  Exudyn's own stick-slip spring (``exleaf bench``'s
  ``native-friction`` row): what a hysteretic connector costs without a Python call.

Differences between neighbouring rows are the cost of one piece.  Times are CPU time, the
best of ``--rounds`` interleaved rounds (the machine is shared); ratios are to the native
spring of the same run.

    python benchmarks/compiled_connector_cost.py [--steps N] [--rounds R]
"""

from __future__ import annotations

import argparse
from functools import partial

from exleaf.experiments.bench import BENCH_PARAMS, VARIANTS, best_of_rounds
from exleaf.exudyn import compiled_epls
from exleaf.exudyn.bench_model import QuarterVehicle, time_quarter_vehicle
from exleaf.exudyn.connector_registry import spring_registry


def _trivial_expression(law, x_prev, branch):
    k_L = law.params.k_L
    return lambda x: k_L * x


def _epls_with_trivial_expression(mbs, m_axle, m_chassis, x0):
    real = compiled_epls._symbolic_epls
    compiled_epls._symbolic_epls = _trivial_expression
    try:
        return VARIANTS["epls-elastic-linear"](mbs, m_axle, m_chassis, x0)
    finally:
        compiled_epls._symbolic_epls = real


def _post_step(kind):
    """A post-step function of the given kind for the (single) compiled spring of ``mbs``."""

    def make(mbs):
        registry = spring_registry(mbs)
        spring = registry._compiled_laws[0]
        read, offset = spring.reader(from_argument=True)
        set_x_prev = spring.set_x_prev
        if kind not in ("real", "post-step commit"):
            mbs.SetPostNewtonUserFunction(0)  # no commit but the one measured
        if kind == "none":
            mbs.SetPostStepUserFunction(0)
            return
        if kind == "empty":

            def post_step(mbs, t):
                return True
        elif kind == "read":

            def post_step(mbs, t):
                read() - offset
                return True
        elif kind == "read+publish":

            def post_step(mbs, t):
                set_x_prev(read() - offset)
                return True
        elif kind == "post-Newton read":
            ok = [0.0, -1.0]

            def post_newton(mbs, t):
                read() - offset
                return ok

            mbs.SetPostStepUserFunction(0)
            mbs.SetPostNewtonUserFunction(post_newton)
            return
        elif kind == "post-step commit":
            mbs.SetPostNewtonUserFunction(0)  # the registry's post-step commits
            return
        else:
            return
        mbs.SetPostStepUserFunction(post_step)

    return make


def _always_publish(mbs):
    mbs.SetPostNewtonUserFunction(0)  # the post-step commit
    spring = spring_registry(mbs)._compiled_laws[0]

    def settle(x):
        spring.hot[3] = spring.set_x_prev
        spring.set_x_prev(x)
        spring._set_reversing(1.0)

    spring._settle = settle
    settle(spring.x_prev)


def _no_ramp_kinks(mbs, m_axle, m_chassis, x0):
    step = compiled_epls.RAMP_STIFFNESS_STEP
    compiled_epls.RAMP_STIFFNESS_STEP = float("inf")
    try:
        return VARIANTS["epls-elastic-nonlinear"](mbs, m_axle, m_chassis, x0)
    finally:
        compiled_epls.RAMP_STIFFNESS_STEP = step


CASES = {
    "k_L·x, no post-step": (_epls_with_trivial_expression, _post_step("none")),
    "k_L·x + empty post-step": (_epls_with_trivial_expression, _post_step("empty")),
    "k_L·x + post-step: read": (_epls_with_trivial_expression, _post_step("read")),
    "k_L·x + post-step: read+publish": (_epls_with_trivial_expression, _post_step("read+publish")),
    "k_L·x + post-Newton: read": (_epls_with_trivial_expression, _post_step("post-Newton read")),
    "k_L·x + post-Newton commit": (_epls_with_trivial_expression, _post_step("real")),
    "k_L·x + post-step commit": (_epls_with_trivial_expression, _post_step("post-step commit")),
    "EPLS elastic-linear": (VARIANTS["epls-elastic-linear"], _post_step("real")),
    "EPLS elastic-nonlinear": (VARIANTS["epls-elastic-nonlinear"], _post_step("real")),
    "EPLS elastic-linear, post-step commit": (VARIANTS["epls-elastic-linear"], _post_step("post-step commit")),
    "EPLS elastic-nonlinear, post-step commit": (VARIANTS["epls-elastic-nonlinear"], _post_step("post-step commit")),
    "EPLS elastic-linear, x_prev every step": (VARIANTS["epls-elastic-linear"], _always_publish),
    "EPLS elastic-nonlinear, no ramp kinks": (_no_ramp_kinks, _post_step("real")),
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=50_000)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    cases = {"native linear spring": (VARIANTS["native-linear"], None), "native friction spring": (VARIANTS["native-friction"], None), **CASES}
    k_L = BENCH_PARAMS["elastic-linear"].k_L
    best = best_of_rounds(
        {
            name: partial(time_quarter_vehicle, builder, QuarterVehicle(), k_L, args.steps, 1e-4, adjust=adjust)
            for name, (builder, adjust) in cases.items()
        },
        args.rounds,
    )
    native = best["native linear spring"].cpu
    print(f"{args.steps} steps of 1e-4 s, best of {args.rounds} rounds (CPU time)")
    print(f"{'variant':40s} {'us/step':>8s} {'extra us':>9s} {'x native':>9s} {'Newton/step':>12s}")
    for name, r in best.items():
        per_step = r.cpu / args.steps * 1e6
        extra = (r.cpu - native) / args.steps * 1e6
        print(f"{name:40s} {per_step:8.3f} {extra:9.3f} {r.cpu / native:9.2f} {r.newton_per_step:12.3f}")


if __name__ == "__main__":
    main()
