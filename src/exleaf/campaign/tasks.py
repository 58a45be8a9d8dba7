"""What a campaign run does: the task functions executed by the workers.

The stages (one per rung of the validation ladder) are registered in
:mod:`exleaf.campaign.stages`; an ``evaluate`` task runs one.  The readers of a run spec
that stages and tasks share are in :mod:`exleaf.experiments.run_spec`.

Three *tasks* run on the workers (:data:`TASKS`): ``identify`` (model parameters from an
identification record), ``evaluate`` (one stage run) and ``optimise`` (parameter
identification by optimisation of a metric over one or several stage runs).  :func:`execute`
wraps them: it never raises; a failure comes back as ``status = "failed"`` with its error.
"""

from __future__ import annotations

import math
import os
import socket
import time
import traceback
from dataclasses import replace

import numpy as np

from ..analysis.metrics import nrmse
from ..analysis.transforms import expit, logit
from ..errors import ExleafError
from ..experiments.run_spec import MODEL_PARAMETERS, record_arrays
from ..fit.linear import fit_linear_spring_damper
from ..laws.registry import make_law
from ..params import EPLS_MODELS, MODELS, EPLSParams, Layout, LinearParams, params_from_dict
from .stages import get_stage

#: The metrics of :func:`exleaf.analysis.metrics.all_metrics`, in table order (fractions; energy_error signed).
METRICS = ("nrmse", "peak_error", "max_error", "energy_error", "relative_error", "transition_error")

# -- tasks -----------------------------------------------------------------------------------


def identify_task(spec: dict) -> dict:
    """Model parameters from the identification record.

    EPLS formulations: :func:`exleaf.fit.identify.identify` (loop features, then least squares).
    ``linear``: the least-squares spring-damper ``F = k·x + c·v`` (``v`` differentiated from the
    record), i.e. the stiffness and the *equivalent viscous damping* of the identification
    record; being rate dependent, it carries the loop's energy to other rates wrongly, which
    is what a linear baseline is there to show.
    """
    t, x, F = record_arrays(spec)
    model = spec["model"]["name"]
    layout = Layout(spec["layout"]["a"], spec["layout"]["b"])
    source = f"identified by exleaf campaign from {spec['record']['name']}"
    t0 = time.perf_counter()
    if model in EPLS_MODELS:
        from ..fit.identify import identify

        params, report = identify(t, x, F, model=model, layout=layout, refine=spec.get("refine", True), source=source)
        fit = report.nrmse
    elif model == "linear":
        params = fit_linear_spring_damper(t, x, F, layout=layout, source=source)
        fit = nrmse(F, params.k * x + params.c * np.gradient(x, t))
    else:
        raise ExleafError(f"cannot identify model {model!r}; identifiable: {', '.join(MODELS)}")
    cost = time.perf_counter() - t0
    columns = {n: getattr(params, n) for n in MODEL_PARAMETERS[model]}
    return {"params": params.to_dict(), "cost_s": cost, "row": dict(columns, fit_nrmse=fit, n_samples=int(x.size))}


def evaluate_task(spec: dict) -> dict:
    return get_stage(spec["stage"]).run(spec)


def _transforms(names, base):
    """Unconstrained coordinates z for the fitted parameters: log for stiffnesses, logit for f_y."""
    v0 = np.array([float(getattr(base, n)) for n in names])

    def values(z):
        out = {}
        for n, v, zi in zip(names, v0, z):
            if n == "yield_fraction":
                out[n] = float(expit(logit(v) + zi))
            else:
                out[n] = float(v * np.exp(zi))
        return out

    return values


def optimise_task(spec: dict) -> dict:
    """Fit model parameters so that a stage matches records: minimise the mean of a metric.

    The parameters live at the identification layout; each case (a stage run spec: record,
    layout, options) carries them to its own layout, so a fit over several layouts is a fit of
    the physics-based model *with* Eq. 3.8.  The optimiser (``scipy.optimize.minimize``,
    Nelder–Mead by default) works on log stiffnesses and the logit of the yield fraction, so
    every trial stays positive and in (0, 1); an impossible trial (``k <= k_L`` ...) scores
    ``PENALTY``.
    """
    from scipy.optimize import minimize

    stage = get_stage(spec["stage"])
    metric, names = spec["metric"], list(spec["fit"])
    base = params_from_dict(spec["inputs"]["params"])
    values = _transforms(names, base)
    cases = spec["cases"]
    penalty = 1e3
    evaluations = []

    def run_cases(z):
        trial = values(z)
        results = [stage.run({**case, "parameters": {**(case.get("parameters") or {}), **trial}, "trace_points": 0}) for case in cases]
        return trial, results

    def objective(z):
        try:
            _, results = run_cases(z)
        except ExleafError:
            evaluations.append(penalty)
            return penalty
        value = float(np.mean([r["metrics"][metric] for r in results]))
        value = value if math.isfinite(value) else penalty
        evaluations.append(value)
        return value

    t0 = time.perf_counter()
    z0 = np.zeros(len(names))
    start = objective(z0)
    options = {"maxfev": int(spec["max_evaluations"])}
    if spec["method"] == "Nelder-Mead":
        options["initial_simplex"] = np.vstack([z0, z0 + 0.1 * np.eye(len(names))])
        options.update(xatol=1e-5, fatol=1e-9)
    sol = minimize(objective, z0, method=spec["method"], options=options)
    best, results = run_cases(sol.x)
    cost = time.perf_counter() - t0
    fitted = replace(base, **best, source=f"{base.source}; optimised by exleaf campaign on {metric}")
    mean_metrics = {m: float(np.mean([r["metrics"][m] for r in results])) for m in results[0]["metrics"]}
    row = dict(
        {n: getattr(fitted, n) for n in MODEL_PARAMETERS[fitted.model]},
        objective_initial=start,
        objective_final=float(sol.fun),
        evaluations=len(evaluations),
        converged=bool(sol.success),
    )
    return {"metrics": mean_metrics, "params": fitted.to_dict(), "cost_s": cost, "row": row}


#: task name -> function(spec) -> dict
TASKS = {"identify": identify_task, "evaluate": evaluate_task, "optimise": optimise_task}


def _error_text(e: BaseException) -> str:
    if isinstance(e, ExleafError):
        return str(e)
    frame = traceback.extract_tb(e.__traceback__)[-1] if e.__traceback__ else None
    where = f" ({os.path.basename(frame.filename)}:{frame.lineno})" if frame else ""
    return f"{type(e).__name__}: {e}{where}"


def execute(payload: dict) -> dict:
    """Run one task on a worker; never raises (a failure is a result with its error).

    Parameters
    ----------
    payload : dict
        ``{"id": run id, "task": name in TASKS, "spec": dict}``.

    Returns
    -------
    dict
        ``id``, ``status`` ("ok"/"failed"), ``error``, ``metrics``, ``row``, ``params``,
        ``trace``, ``cost_s``, ``run_s`` (whole task) and where it ran (``host``, ``pid``).
    """
    t0 = time.perf_counter()
    out, error = {}, None
    try:
        out = TASKS[payload["task"]](payload["spec"]) or {}
    except Exception as e:  # the run fails, the campaign goes on
        error = _error_text(e)
    return {
        "id": payload["id"],
        "status": "failed" if error else "ok",
        "error": error,
        "metrics": out.get("metrics"),
        "row": out.get("row", {}),
        "params": out.get("params"),
        "trace": out.get("trace"),
        "cost_s": out.get("cost_s"),
        "run_s": time.perf_counter() - t0,
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }


def warm_up() -> None:
    """Import the identification and compile the EPLS and linear kernels (worker initialiser)."""

    x = np.array([0.0, -0.001, -0.0005])
    for p in (EPLSParams("elastic-nonlinear", 3.0, 2.0, 1.0, 0.9), EPLSParams("elastic-linear", 3.0, 2.0, 1.0), LinearParams(1.0)):
        make_law(p).simulate(x, np.arange(3.0))
