"""Rung 1, the spring alone on the test rig: EPLS identified from the outer loop, validated.

Seed §2.4 (multi-leaf spring) and §3.2 (parabolic spring): each EPLS formulation is identified
from the outer loop at the normal layout, then predicts the rig's records (outer loop, sine
cycles about static loads, random input) as an Exudyn connector on the spring-only rig.  The
core law's force on the same record is kept as a check of the connector
(``exudyn_vs_core_max_diff``).  Beside them, the baselines of :mod:`exleaf.experiments.baselines`
fitted to the same outer loop: the linear spring-damper (its damper sees the record's rate) and
Exudyn's native friction spring, identified by
:func:`exleaf.fit.friction.identify_friction` and run as Exudyn's own connector on the same rig
with the dynamic solver (the static solver never lets the native slider slip:
:mod:`exleaf.exudyn.friction_connector`).

:func:`run` is study 01; :func:`stage` is the campaign stage ``spring-only``; both predict
through :func:`simulate`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..analysis.metrics import all_metrics, dissipated_energy_per_cycle
from ..errors import ExleafError
from ..exudyn.rig import simulate_record
from ..fit.linear import fit_linear_spring_damper
from ..laws import EPLS
from ..laws.linear import LinearSpring
from ..params import TABLE_3_4, params_to_json
from . import Result, load_record, stage_result
from .baselines import FRICTION, LINEAR, beats_line, fit_native_friction
from .identification import identify_variant
from .run_spec import build_law, decimate, record_arrays

ENGINES = ("core", "exudyn")


#: The records :func:`run` reads from a user's ``data`` folder with the default :class:`Config`, as the
#: study's ``exleaf studies --data`` check reads them (:mod:`exleaf.studykit.needs`, without importing this).
NEEDS = {"all": ["{multileaf,parabolic}_normal_{outer,signal1,random}"]}


@dataclass(frozen=True)
class Config:
    """The spring-only case.

    Attributes
    ----------
    cases : tuple of (spring, tuple of fit variants)
        Fit variants (:func:`exleaf.experiments.identification.identify_variant`): the seed's
        formulations, elastic-nonlinear with the exponential transition, curved envelopes (among
        them each spring's vehicle variant, the one the data chain chose).
    signals : tuple of str
        Records ``<spring>_<layout>_<signal>``; the first is also the identification record.
    layout : str
    solver : {"static", "dynamic"}
        Solver of the Exudyn rig.
    source : str
        Who identified the parameters (the start of their ``source`` field).
    baselines : tuple of str
        Baselines fitted to the same record (:data:`exleaf.experiments.baselines.LINEAR`,
        :data:`~exleaf.experiments.baselines.FRICTION`).
    """

    cases: tuple = (
        ("multileaf", ("elastic-linear", "elastic-nonlinear", "elastic-nonlinear-exp", "elastic-nonlinear-curve", "elastic-nonlinear-curve-exp")),
        ("parabolic", ("elastic-linear", "elastic-linear-curve")),
    )
    signals: tuple = ("outer", "signal1", "random")
    layout: str = "normal"
    solver: str = "static"
    source: str = "exleaf study 01"
    baselines: tuple = (LINEAR, FRICTION)

    def __post_init__(self):
        bad = [b for b in self.baselines if b not in (LINEAR, FRICTION)]
        if bad:
            raise ExleafError(f"unknown baseline(s) {', '.join(map(str, bad))}; known: {LINEAR}, {FRICTION}")


def simulate(law, t, x, engine: str = "exudyn", solver: str = "static", compiled: bool = False) -> np.ndarray:
    """Force [N] of ``law`` driven by the displacement history ``x`` [m] at times ``t`` [s].

    ``engine`` "core" evaluates the law directly (``law.simulate``); "exudyn" runs the
    spring-only rig (:func:`exleaf.exudyn.rig.simulate_record`) with ``solver`` (``compiled``:
    the law's compiled connector, for the native friction spring Exudyn's own).
    """
    if engine == "core":
        F = law.simulate(x, t)
    elif engine == "exudyn":
        F = simulate_record(law, t, x, solver=solver, compiled=compiled)
    else:
        raise ExleafError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    F = np.asarray(F, dtype=float)
    if not np.all(np.isfinite(F)):
        raise ExleafError("the simulation produced a non-finite force")
    return F


def run(config: Config = Config(), data=None) -> Result:
    """Identify every fit variant of every spring and predict every record.

    Returns
    -------
    Result
        ``metrics[spring][variant][signal]``: :func:`exleaf.analysis.metrics.all_metrics` of the Exudyn
        prediction and ``exudyn_vs_core_max_diff`` (largest difference to the core law over
        its largest force); ``curves[(spring, signal)]``: the record (DataFrame) and
        ``predicted`` {variant: force [N]}; ``tables["curves"]``: every history, long format;
        ``tables["identification"]``: one row per fit: the yield fraction where the loop
        leaves the solid line (``yield_fraction_initial``, NaN for elastic-linear) and after
        least squares (``yield_fraction``), ``at_bound`` (the fit report's parameters at a
        bound, comma-separated), ``warnings`` (the report's warnings, "; "-separated) and the
        energy dissipated per cycle of the identification record, measured and predicted
        (``energy_record``, ``energy_predicted`` [J]); ``texts``: the parameter files.
    """
    records = {s: {sig: load_record(f"{s}_{config.layout}_{sig}", data) for sig in config.signals} for s, _ in config.cases}
    result = Result()
    curves, fits = [], []
    for spring, models in config.cases:
        result.metrics[spring] = {}
        ident = records[spring][config.signals[0]]
        for sig in config.signals:
            result.curves[(spring, sig)] = {"record": records[spring][sig], "predicted": {}}
        for model in models:
            params, report = identify_variant(
                ident["time"],
                ident["displacement"],
                ident["force"],
                model,
                source=f"{config.source}: identified from {spring}_{config.layout}_{config.signals[0]}",
            )
            result.texts[f"params_{spring}_{model}.json"] = params_to_json(params, {"fit": report.to_dict()})
            fy = report.parameters.get("yield_fraction", {"initial": np.nan, "value": np.nan})
            fits.append(
                {
                    "spring": spring,
                    "model": model,
                    "yield_fraction_initial": fy["initial"],
                    "yield_fraction": fy["value"],
                    "at_bound": ", ".join(report.at_bound),
                    "warnings": "; ".join(report.warnings()),
                }
            )
            _predict(result, curves, fits[-1], spring, model, EPLS(params), records[spring], config)
        ident_arrays = [ident[c].to_numpy() for c in ("time", "displacement", "force")]
        for name in config.baselines:
            what = f"{config.source}: fitted to {spring}_{config.layout}_{config.signals[0]}"
            if name == LINEAR:
                p = fit_linear_spring_damper(*ident_arrays, TABLE_3_4[config.layout], what)
                law, solver, compiled = LinearSpring(p), config.solver, False
            else:
                law, p, _ = fit_native_friction(*ident_arrays, source=what)
                solver, compiled = "dynamic", True
            result.texts[f"params_{spring}_{name}.json"] = p.to_json() if name == FRICTION else params_to_json(p)
            _predict(result, curves, None, spring, name, law, records[spring], config, solver, compiled)
    result.tables["curves"] = pd.concat(curves, ignore_index=True)
    result.tables["identification"] = pd.DataFrame(fits)
    return result


def _predict(result, curves, fit, spring, name, law, records, config, solver=None, compiled=False):
    """Run ``law`` on every record through the rig and the core law; fill ``result.metrics``,
    ``result.curves`` and ``curves`` (and ``fit``'s energies on the identification record)."""
    result.metrics[spring][name] = {}
    for sig in config.signals:
        df = records[sig]
        t, x, F = (df[c].to_numpy() for c in ("time", "displacement", "force"))
        F_exu = simulate(law, t, x, "exudyn", solver or config.solver, compiled)
        F_core = simulate(law, t, x, "core")
        m = all_metrics(F, F_exu, x)
        m["exudyn_vs_core_max_diff"] = float(np.max(np.abs(F_exu - F_core)) / np.max(np.abs(F_core)))
        result.metrics[spring][name][sig] = m
        result.curves[(spring, sig)]["predicted"][name] = F_exu
        if fit is not None and sig == config.signals[0]:
            fit.update(energy_record=dissipated_energy_per_cycle(x, F), energy_predicted=dissipated_energy_per_cycle(x, F_exu))
        frame = {"time": df["time"], "displacement": df["displacement"], "force_ref": df["force"], "force_pred": F_exu}
        curves.append(pd.DataFrame({"spring": spring, "model": name, "signal": sig, **frame}))


def baseline_verdicts(metrics: dict, config: Config = Config()) -> list[str]:
    """One line per spring, EPLS fit variant and baseline of ``config``: does the variant beat the
    baseline on NRMSE and energy on every record (:func:`exleaf.experiments.baselines.beats_line`)?
    The curved fits are judged; the seed's lines, which cannot follow a curved loop's width, are
    shown for comparison (as the study's energy verdicts treat them)."""
    return [
        beats_line(f"{spring}, EPLS {model}", metrics[spring][model], metrics[spring][base], base, judged="curve" in model)
        for spring, models in config.cases
        for base in config.baselines
        for model in models
    ]


def stage(spec: dict) -> dict:
    """Campaign stage ``spring-only``: the run's record displacement in, the predicted force out.

    ``spec["options"]``: ``engine`` and ``solver`` of :func:`simulate`.  The cost is the wall
    time of the simulation after a three-sample warm-up (which compiles the law's numba
    kernels in a fresh worker).
    """
    t, x, F = record_arrays(spec)
    law, columns = build_law(spec)
    engine, solver = spec["options"]["engine"], spec["options"]["solver"]
    simulate(law, t[:3], x[:3], engine, solver)
    t0 = time.perf_counter()
    F_pred = simulate(law, t, x, engine, solver)
    cost = time.perf_counter() - t0
    return stage_result(
        all_metrics(F, F_pred, x),
        cost,
        dict(columns, n_samples=int(x.size)),
        decimate(spec.get("trace_points", 0), time=t, displacement=x, force=F, predicted=F_pred),
    )
