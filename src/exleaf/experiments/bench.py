"""``exleaf bench``: cost per step of each leaf-spring connector against Exudyn's native spring.

The orchestration and the report; the Exudyn model and its timed solve are in the adapter
(:mod:`exleaf.exudyn.bench_model`).  Every variant runs the same quarter vehicle for the same
number of fixed steps, in this process, one after the other.  There are ``repeats`` rounds, each
solving every variant once, so a change of machine load hits all variants alike; per variant
the fastest solve counts.  Time is the process's CPU time (``time.process_time``; the solver is
single-threaded), which on a shared machine does not count the time the process waits for a
core; the wall-clock time of the same solve is reported too.  Ratios are to ``native-linear``
of the same call, never to numbers from another run.

Variants are registered by name in :data:`VARIANTS`: a builder
``builder(mbs, m_axle, m_chassis, x0) -> spring`` adds the leaf spring between the axle and
chassis coordinate markers (deflection ``q_chassis − q_axle``, ``x0`` the static deflection
at the start).  Other modules add rows with :func:`register_variant`.
"""

from __future__ import annotations

import functools
from typing import Callable, TypeVar

import numpy as np

from ..errors import ExleafError
from ..exudyn.bench_model import QuarterVehicle, SolveTiming, add_native_spring, time_quarter_vehicle
from ..exudyn.connector import add_leaf_spring
from ..laws import EPLS
from ..params import EPLSParams

#: Parameters of the benchmark leaf spring (a heavy multi-leaf spring).
BENCH_PARAMS = {
    model: EPLSParams(model, k=2.4e6, k_L=0.9e6, k_UL=0.75e6, yield_fraction=0.87, source="exleaf bench: plausible heavy multi-leaf spring")
    for model in ("elastic-linear", "elastic-nonlinear")
}
NATIVE = "native-linear"


def bench_fancher(approach: str):
    """The benchmark spring as a tabulated exponential law (:mod:`exleaf.laws.fancher`): the EPLS
    bench spring's envelopes ``k_L·x`` and ``k_UL·x`` as 8-knot tables over 0..-120 mm, decay
    length 4 mm."""
    from ..laws.fancher import Fancher, FancherParams, Table

    p = BENCH_PARAMS["elastic-linear"]
    x = tuple(float(v) for v in np.linspace(-0.12, 0.0, 8))
    return Fancher(
        FancherParams(
            Table(x, tuple(p.k_L * v for v in x), "loading"),
            Table(x, tuple(p.k_UL * v for v in x), "unloading"),
            0.004,
            approach,
            "exleaf bench: the EPLS bench spring's lines as tables",
        )
    )


def bench_friction():
    """The benchmark spring as Exudyn's native friction spring (:mod:`exleaf.laws.friction`): the
    mean of the EPLS bench spring's lines ``(k_L + k_UL)/2``, a 3 kN slider (the lines' half band at
    -40 mm) and a sticking stiffness ``k`` less that, so that a reversal starts with the solid slope."""
    from ..laws.friction import ExudynFriction, FrictionParams

    p = BENCH_PARAMS["elastic-linear"]
    k = 0.5 * (p.k_L + p.k_UL)
    return ExudynFriction(FrictionParams(k, 0.0, 3.0e3, p.k - k, "exleaf bench: the EPLS bench spring's lines as a friction spring"))


#: name -> builder(mbs, m_axle, m_chassis, x0) -> spring
VARIANTS: dict[str, Callable] = {}
#: names that are not run by default (reference rows, slow paths)
OPTIONAL: set[str] = set()


def register_variant(name: str, builder: Callable, default: bool = True) -> None:
    """Add a benchmark row ``name`` built by ``builder(mbs, m_axle, m_chassis, x0)``.

    ``default=False`` registers a row that runs only when asked for by name.
    """
    if not callable(builder):
        raise TypeError("a benchmark variant needs a callable builder")
    VARIANTS[name] = builder
    if not default:
        OPTIONAL.add(name)


def _native(mbs, m_axle, m_chassis, x0):
    return add_native_spring(mbs, m_axle, m_chassis, BENCH_PARAMS["elastic-linear"].k_L)


def _epls(model: str, compiled: bool):
    def build(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, EPLS(BENCH_PARAMS[model]), markers=[m_axle, m_chassis], x0=x0, compiled=compiled)

    return build


def _fancher(approach: str, compiled: bool):
    def build(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, bench_fancher(approach), markers=[m_axle, m_chassis], x0=x0, compiled=compiled)

    return build


def _friction(compiled: bool):
    def build(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, bench_friction(), markers=[m_axle, m_chassis], x0=x0, compiled=compiled)

    return build


def _network(kind: str, compiled: bool = False):
    def build(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, bench_network(kind), markers=[m_axle, m_chassis], x0=x0, compiled=compiled)

    return build


@functools.lru_cache(maxsize=None)
def bench_network(kind: str):
    """Gray-box network of the benchmark spring, trained once per process (seed 0, ~1 s).

    Trained on elastic-nonlinear EPLS data over the quarter vehicle's deflection range; the
    velocity-input and recurrent kinds also over frequency ratios up to 32 (the road's 1.5 Hz).
    """
    from ..fit.training import TrainingOptions, graybox_network

    ratios = (1.0,) if kind == "rate-independent" else (1.0, 4.0, 16.0, 32.0)
    law, _ = graybox_network(
        EPLS(BENCH_PARAMS["elastic-nonlinear"]),
        -0.08,
        -0.005,
        kind,
        options=TrainingOptions(seed=0, restarts=1, max_epochs=60, max_samples=2000),
        ratios=ratios,
    )
    return law


register_variant(NATIVE, _native)
register_variant("epls-elastic-linear", _epls("elastic-linear", compiled=True))
register_variant("epls-elastic-nonlinear", _epls("elastic-nonlinear", compiled=True))
# reference rows, run by name: the Python force function
register_variant("epls-elastic-linear-python", _epls("elastic-linear", compiled=False), default=False)
register_variant("epls-elastic-nonlinear-python", _epls("elastic-nonlinear", compiled=False), default=False)
register_variant("fancher-closed-form", _fancher("closed-form", compiled=True))
register_variant("fancher-integrated", _fancher("integrated", compiled=True))
register_variant("fancher-closed-form-python", _fancher("closed-form", compiled=False), default=False)
# Exudyn's own friction spring (CoordinateSpringDamperExt), and the same law as a Python force function
register_variant("exudyn-friction-native", _friction(compiled=True))
register_variant("exudyn-friction-python", _friction(compiled=False), default=False)
register_variant("nn-velocity-2-15-1", _network("velocity", compiled=True))
register_variant("nn-velocity-2-15-1-python", _network("velocity"), default=False)
register_variant("nn-rate-independent-3-15-1", _network("rate-independent", compiled=True))
register_variant("nn-rate-independent-3-15-1-python", _network("rate-independent"), default=False)
# discrete-time model trained at 20 Hz x ratios: at the bench's 1e-4 s steps only its cost is meaningful
register_variant("nn-recurrent-2x3-10-20-1", _network("recurrent"), default=False)


def time_variant(name: str, steps: int, step_size: float) -> SolveTiming:
    """One timed solve of the quarter vehicle with variant ``name`` (the model build excluded)."""
    return time_quarter_vehicle(VARIANTS[name], QuarterVehicle(), BENCH_PARAMS["elastic-linear"].k_L, steps, step_size)


T = TypeVar("T")


def best_of_rounds(runs: dict[str, Callable[[], T]], rounds: int) -> dict[str, T]:
    """Call every run once per round, the runs interleaved, so that a change of machine load hits
    them alike; per name the smallest result (the fastest, for :class:`SolveTiming` s)."""
    best = {}
    for _ in range(rounds):
        for name, run in runs.items():
            result = run()
            best[name] = result if name not in best else min(best[name], result)
    return best


def run_bench(steps: int = 100_000, step_size: float = 1e-4, variants=None, repeats: int = 3) -> dict:
    """Time every variant; returns the ``exleaf bench --json`` object.

    Parameters
    ----------
    steps : int
        Fixed time steps per solve.
    step_size : float
        Step [s].
    variants : sequence of str, optional
        Rows to run (default: all default rows); ``native-linear`` always runs first.
    repeats : int
        Rounds of one solve per variant; per variant the fastest solve counts.

    Returns
    -------
    dict
        ``{"steps": N, "step_size": h, "repeats": r, "results": {name: {"seconds": s,
        "steps_per_s": N/s, "ratio_to_native": s/s_native, "wall_seconds": w,
        "newton_per_step": n, "jacobians_per_step": j}}}``; ``s`` is CPU time, ``w`` the
        wall-clock time of the fastest solve, ``n`` and ``j`` its Newton iterations and
        Jacobians per step.
    """
    if steps < 1 or repeats < 1 or not step_size > 0:
        raise ExleafError("bench needs steps >= 1, repeats >= 1 and a positive step size")
    names = [n for n in VARIANTS if n not in OPTIONAL] if variants is None else list(variants)
    unknown = [n for n in names if n not in VARIANTS]
    if unknown:
        raise ExleafError(f"unknown bench variant(s) {', '.join(unknown)}; known: {', '.join(VARIANTS)}")
    names = [NATIVE] + [n for n in names if n != NATIVE]
    time_variant(NATIVE, min(steps, 1000), step_size)  # warm up imports and compiled kernels
    for n in names[1:]:
        time_variant(n, 10, step_size)
    best = best_of_rounds({name: functools.partial(time_variant, name, steps, step_size) for name in names}, repeats)
    native = best[NATIVE].cpu
    results = {
        name: {
            "seconds": r.cpu,
            "steps_per_s": steps / r.cpu,
            "ratio_to_native": r.cpu / native,
            "wall_seconds": r.wall,
            "newton_per_step": r.newton_per_step,
            "jacobians_per_step": r.jacobians_per_step,
        }
        for name, r in best.items()
    }
    return {"steps": steps, "step_size": step_size, "repeats": repeats, "results": results}


def format_table(report: dict) -> str:
    """The bench report as a plain-text table."""
    lines = [
        f"{report['steps']} steps of {report['step_size']:g} s, best of {report['repeats']} (CPU time)",
        f"{'variant':34s} {'seconds':>9s} {'steps/s':>11s} {'x native':>9s}",
    ]
    for name, r in report["results"].items():
        lines.append(f"{name:34s} {r['seconds']:9.3f} {r['steps_per_s']:11.0f} {r['ratio_to_native']:9.2f}")
    return "\n".join(lines)
