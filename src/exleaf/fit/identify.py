"""Identification of EPLS properties from a measured force–displacement record.

The seed extracts the properties by picking points on the plotted loop (§2.3.2, §3.1,
Figs 3.12 and 3.20).  exleaf does the same steps automatically, from any record kind (outer
loop, sine cycles, random input; densely logged or a few samples per reversal; with or
without noise), and then refines them:

1. Noise: per channel, the smallest normalised spread of the record's differences of orders
   2–16, and up to 96 on a record so coarse that the spread still falls at the 16th
   (:func:`exleaf.fit.noise.noise_std`), which curvature of a coarsely logged record does not
   inflate; after the fit it is bounded by the law's residual.
2. The displacement path: made monotone between reversals larger than the noise
   (:func:`exleaf.fit.noise.monotone_path`), so sensor noise does not create loops; a
   noise-free record is used as it is (nothing smoothed).
3. Loop features (:mod:`exleaf.fit.features`): ``k_L``, ``k_UL``, ``k``, ``f_y`` from the
   major branches, as the seed picks them by hand.
4. Refinement: the law is simulated from the first turning point on (the measured turning
   point is the initial state) and all properties are adjusted together by bounded least
   squares on the force residual of the whole record, from the best of the features and a
   small grid of starts (a record logged at a few samples per reversal has features too
   coarse to trust).
5. Settling (:func:`_settle_yield`): a yield fraction above 0.5 that the record does not
   determine (its standard error above :data:`~exleaf.fit.report.UNDETERMINED` of its value,
   or its coordinate at the upper bound) is settled at the limit its fit approached, ``f_y = 1``, the model without an elastic
   branch, if the record supports that as well (the sum of squared force residuals rises by
   at most ``s²``, one residual variance: within one standard error); the other parameters
   are refitted.  Left free, the least squares would stop anywhere in that flat valley,
   wherever rounding took it.  The report's ``settled`` says what was done.
   A fit that still leaves a parameter undetermined is refitted with a weak prior
   (:data:`PRIOR`) on every coordinate towards the loop features (step 3): a band edge the
   record never reaches then stays at its feature instead of drifting with rounding.
6. Curved envelopes (``envelope="curve"``) start from the fitted lines and from a fixed grid
   of yield fractions and transition lengths; every coordinate carries the weak prior towards
   the fitted lines, so a knot force the record does not reach stays where the lines put it.
7. Report (:mod:`exleaf.fit.report`): NRMSE and dissipated-energy error, noise, standard
   errors from the least-squares Jacobian, parameters at a bound.

The result is an :class:`~exleaf.params.EPLSParams` and a :class:`~exleaf.fit.report.FitReport`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.optimize import least_squares

from ..analysis.metrics import energy_error, nrmse, turning_indices
from ..analysis.transforms import logit
from ..errors import ExleafError
from ..laws.epls import EPLS, make_state
from ..params import EPLS_MODELS, TABLE_3_4, TRANSITIONS, Layout
from .coordinates import Coordinates, knots_over
from .features import branches, initial_estimates
from .noise import bounded_by_residual, monotone_path, noise_std
from .report import UNDETERMINED, FitReport, standard_errors

ENVELOPES = ("line", "curve")

#: knots of a curved envelope unless told otherwise
DEFAULT_KNOTS = 6

#: starting points tried besides the loop features: k/k_L, f_y, transition length / span
_START_GRID = {"k_ratio": (1.5, 2.5, 4.0), "yield_fraction": (0.6, 0.8, 0.9, 0.97), "length": (0.01, 0.03, 0.1)}

#: how many of the best starts the least squares runs from (the best result is kept)
_SOLVED_STARTS = 4

#: ... of a curved-envelope fit
_SOLVED_CURVE_STARTS = 3

#: convergence tolerances of every least-squares solve: tight, so that a determined optimum is
#: reached to well below 1e-6 relative whatever the linear-algebra kernel's rounding
_TOLERANCES = {"ftol": 1e-12, "xtol": 1e-12, "gtol": 1e-12}

#: weight of a fit's prior (towards the fitted lines, or the loop features): moving a coordinate by one unit
#: (a factor e on a slope or a gap's odds) costs as much as an RMS force error of this fraction
#: of the record's force range
PRIOR = 1e-4

#: the yield fraction a settled fit holds: no elastic branch
SETTLED_YIELD = 1.0


def _check_options(model, envelope, transition, knots):
    if model not in EPLS_MODELS:
        raise ExleafError(f"unknown model {model!r}; known: {', '.join(EPLS_MODELS)}")
    if envelope not in ENVELOPES:
        raise ExleafError(f"unknown envelope {envelope!r}; known: {', '.join(ENVELOPES)}")
    if transition not in TRANSITIONS:
        raise ExleafError(f"unknown transition {transition!r}; known: {', '.join(TRANSITIONS)}")
    if transition == "exponential" and model != "elastic-nonlinear":
        raise ExleafError("an exponential transition needs the elastic-nonlinear model")
    if not (isinstance(knots, int) and 2 <= knots <= 20):
        raise ExleafError(f"knots must be a whole number from 2 to 20, got {knots!r}")


def _check_record(time, displacement, force):
    x = np.asarray(displacement, dtype=float)
    F = np.asarray(force, dtype=float)
    t = np.asarray(time, dtype=float)
    if not (x.shape == F.shape == t.shape) or x.ndim != 1:
        raise ExleafError("time, displacement and force must be 1-D and of equal length")
    if x.size < 20:
        raise ExleafError(f"record too short for identification ({x.size} samples, need >= 20)")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(F)) and np.all(np.isfinite(t))):
        raise ExleafError("record contains NaN or infinite values")
    if np.ptp(x) <= 0:
        raise ExleafError("record has no loop: the displacement never changes")
    return x, F


def _sanitised(est, notes):
    """Loop features moved inside the model's domain (k > k_L >= k_UL > 0)."""
    est = dict(est)
    for key in ("k_L", "k_UL", "k"):
        if est[key] <= 0:
            raise ExleafError(f"identification found a non-positive {key} ({est[key]:.4g}); is the record in compression-negative convention?")
    if est["k_UL"] > est["k_L"]:
        notes.append(f"fitted k_UL {est['k_UL']:.4g} exceeded k_L {est['k_L']:.4g}; both set to their mean")
        est["k_L"] = est["k_UL"] = 0.5 * (est["k_L"] + est["k_UL"])
    est["k_UL"] = min(est["k_UL"], est["k_L"] * (1 - 1e-6))
    if est["k"] <= 1.05 * est["k_L"]:
        notes.append(f"solid-beam slope {est['k']:.4g} not above k_L; started from 1.5 k_L")
        est["k"] = 1.5 * est["k_L"]
    return est


def _starts(est, model, transition, span):
    """The loop features and the grid of alternative starting values (:data:`_START_GRID`)."""
    ratios = (est["k"] / est["k_L"],) + _START_GRID["k_ratio"]
    fys = (est.get("yield_fraction"),) + _START_GRID["yield_fraction"] if model == "elastic-nonlinear" else (None,)
    lengths = tuple(f * span for f in _START_GRID["length"]) if transition == "exponential" else (None,)
    for ratio, fy, length in itertools.product(ratios, fys, lengths):
        v = {"k_L": est["k_L"], "k_UL": est["k_UL"], "k": ratio * est["k_L"]}
        if fy is not None:
            v["yield_fraction"] = fy
        if length is not None:
            v["transition_length"] = length
        yield v


class _Problem:
    """The force residual on the record from its first turning point, as a function of
    ``z = [θ, δ]``: the coordinates θ of the law and the measured force at that turning point's
    correction ``δ`` (in 1 % of the force range).  The law starts at the turning point; a
    single noisy sample there would offset the whole first branch, so its force is fitted too.
    With ``prior`` (coordinates θ_ref; ``prior_of`` says what they are) the objective also
    holds the rows ``PRIOR·range(F)·sqrt(n)·(θ − θ_ref)``.
    """

    def __init__(self, coords, path, F, i0, d_before, layout, prior=None, prior_of=""):
        self.coords, self.layout = coords, layout
        self.x = path[i0:]
        self.F = F[i0:]
        self.d_before = d_before
        self.force_unit = 0.01 * float(np.ptp(F))
        self.lower = np.append(coords.lower, -np.inf)
        self.upper = np.append(coords.upper, np.inf)
        self.prior = None if prior is None else np.asarray(prior, dtype=float)
        self.prior_of = prior_of
        self.prior_weight = PRIOR * float(np.ptp(F)) * np.sqrt(self.F.size)

    def simulate(self, params, delta=0.0):
        F0 = self.F[0] + delta * self.force_unit
        return EPLS(params).simulate(self.x, state=make_state(self.x[0], F0, self.x[0], F0, self.d_before))

    def residual(self, z):
        return self.simulate(self.coords.params(z[:-1], self.layout), z[-1]) - self.F

    def objective(self, z):
        r = self.residual(z)
        if self.prior is None:
            return r
        return np.concatenate([r, self.prior_weight * (z[:-1] - self.prior)])

    def cost(self, z) -> float:
        """Sum of squares of :meth:`objective`."""
        return float(np.sum(self.objective(z) ** 2))

    def reported(self, z) -> dict:
        return self.coords.reported(z[:-1])

    def jacobian(self, z) -> np.ndarray:
        """Central-difference Jacobian of the residual [N per unit of z], steps kept inside the bounds."""
        cols = []
        for i in range(z.size):
            h = 1e-4 * max(1.0, abs(z[i]))
            up, dn = z.copy(), z.copy()
            up[i] = min(z[i] + h, self.upper[i])
            dn[i] = max(z[i] - h, self.lower[i])
            cols.append((self.residual(up) - self.residual(dn)) / (up[i] - dn[i]))
        return np.column_stack(cols)

    def solve(self, z0, polish: bool = True):
        """Bounded least squares from ``z0`` (the solution's ``z``); ``polish``: with
        :data:`_TOLERANCES`, else with scipy's default tolerances."""
        return least_squares(
            self.objective, z0, bounds=(self.lower, self.upper), method="trf", x_scale=1.0, diff_step=1e-4, **(_TOLERANCES if polish else {})
        ).x

    def best_of(self, starts, count):
        """The best of the solutions from the ``count`` best of ``starts`` (ranked by
        :meth:`cost`), polished."""
        ranked = sorted(starts, key=self.cost)[:count]
        return self.solve(min((self.solve(z0, polish=False) for z0 in ranked), key=self.cost))


def _undetermined(problem, z) -> bool:
    """Whether a reported parameter's standard error exceeds ``UNDETERMINED`` of its value."""
    values = problem.reported(z)
    errors = standard_errors(problem.reported, z, problem.jacobian(z), problem.residual(z))
    return any(not errors[n] <= UNDETERMINED * abs(v) for n, v in values.items())


def _settle_yield(line, problem, z, problem_of, settled):
    """Step 5 of the module docstring: the ``(coordinates, problem, z)`` to go on with; a
    settled yield fraction is recorded in ``settled["yield_fraction"]`` with the rule."""
    values = line.values(z[:-1])
    fy = float(values["yield_fraction"])
    se = standard_errors(problem.reported, z, problem.jacobian(z), problem.residual(z))["yield_fraction"]
    at_upper = "yield_fraction" in line.at_bound(z[:-1]) and fy > 0.5
    if (se <= UNDETERMINED * fy and not at_upper) or fy <= 0.5:
        return line, problem, z
    fixed = Coordinates(line.model, "line", line.transition, span=line.span, fixed_yield=SETTLED_YIELD)
    fixed_problem = problem_of(fixed)
    z_fixed = fixed_problem.solve(np.append(fixed.theta(values), z[-1]))
    cost_free, cost_fixed = problem.cost(z), fixed_problem.cost(z_fixed)
    s2 = cost_free / max(problem.F.size - z.size, 1)
    if cost_fixed - cost_free > s2:
        return line, problem, z
    n = problem.F.size
    why = (
        "at the upper bound of its coordinate"
        if at_upper
        else f"not determined by the record (std error {'inf' if math.isinf(se) else f'{se:.2g}'} on {fy:.3g})"
    )
    settled["yield_fraction"] = (
        f"{why}: "
        f"set to {SETTLED_YIELD:g}, the limit the fit approached (no elastic branch), which fits within one "
        f"standard error, and the other parameters refitted; rms force error {np.sqrt(cost_free / n):.4g} N "
        f"free, {np.sqrt(cost_fixed / n):.4g} N settled"
    )
    return fixed, fixed_problem, z_fixed


def _curve_starts(coords, z_lines, span):
    """Starts of a curved fit: the fitted lines, and the same with each yield fraction and
    transition length of :data:`_START_GRID` that the coordinates fit."""
    options = []
    if "yield_fraction" in coords.names:
        options.append((coords.names.index("yield_fraction"), [logit(f) for f in _START_GRID["yield_fraction"]]))
    if "transition_length" in coords.names:
        options.append((coords.names.index("transition_length"), [np.log(f * span) for f in _START_GRID["length"]]))
    starts = [z_lines]
    for combo in itertools.product(*[[None, *vals] for _, vals in options]):
        if all(c is None for c in combo):
            continue
        z0 = z_lines.copy()
        for (i, _), c in zip(options, combo):
            if c is not None:
                z0[i] = c
        starts.append(z0)
    return starts


def _energy_error(F, F_fit, path, i0) -> float:
    """:func:`exleaf.analysis.metrics.energy_error` of the fit (from sample ``i0`` on) over the record's
    cycles; the record before ``i0`` is kept (as measured) so that the first turning point can
    bound a cycle."""
    return energy_error(F, np.concatenate([F[:i0], F_fit]), path)


def identify(
    time,
    displacement,
    force,
    model: str = "elastic-linear",
    layout: Layout | None = None,
    refine: bool = True,
    source: str | None = None,
    envelope: str = "line",
    transition: str = "linear",
    knots: int = DEFAULT_KNOTS,
):
    """Identify EPLS properties from a record.

    Parameters
    ----------
    time : array_like
        Sample times [s] (only checked: EPLS is rate independent).
    displacement : array_like
        Seat displacement [m], compression negative.
    force : array_like
        Spring force [N], compression negative.
    model : {"elastic-linear", "elastic-nonlinear"}
        Formulation to identify.
    layout : Layout, optional
        Hanger layout of the record (default: the seed's normal layout).
    refine : bool
        Run the least-squares refinement on the whole record (without it: the loop features).
    source : str, optional
        Text for the parameters' ``source`` field.
    envelope : {"line", "curve"}
        The seed's lines through the origin, or monotone piecewise-linear curves with
        ``knots`` knots over the record's displacement range (:mod:`exleaf.envelope`).
    transition : {"linear", "exponential"}
        Elastic-nonlinear transition after yield (:mod:`exleaf.laws.epls`); the exponential
        one adds a transition length.
    knots : int
        Number of knots of a curved envelope.

    Returns
    -------
    params : EPLSParams
    report : FitReport

    Raises
    ------
    ExleafError
        Unknown option, bad arrays, or a record without a complete loop.
    """
    _check_options(model, envelope, transition, knots)
    x, F = _check_record(time, displacement, force)
    layout = layout or TABLE_3_4["normal"]
    notes: list[str] = []
    span = float(np.ptp(x))
    sigma_x, sigma_F = noise_std(x), noise_std(F)

    path, _ = monotone_path(x, tol=6.0 * sigma_x)
    if np.any(path != x):
        notes.append(f"displacement noise {sigma_x:.3g} m: simulated on the displacement made monotone between reversals larger than the noise")
    tps = turning_indices(path, tol=max(8.0 * sigma_x, 0.05 * span))
    if tps.size < 2:
        raise ExleafError(f"record has no loop: found {tps.size} turning point(s), need at least 2")
    all_branches = branches(path, tps)
    est, methods, n_major = initial_estimates(path, F, all_branches, sigma_F, model, notes)
    est = _sanitised(est, notes)
    i0, d_before = int(all_branches[1].start), all_branches[0].direction

    def problem_of(coords, prior=None, prior_of=""):
        return _Problem(coords, path, F, i0, d_before, layout, prior, prior_of)

    line = Coordinates(model, "line", transition, span=span)
    problem = problem_of(line)
    features = dict(est)
    if transition == "exponential":
        features["transition_length"] = 0.03 * span
        methods["transition_length"] = "started from 3 % of the displacement span"
    z = np.append(line.theta(features), 0.0)
    refined = False
    settled: dict[str, str] = {}
    if refine:
        starts = [np.append(line.theta(v), 0.0) for v in _starts(est, model, transition, span)]
        best = problem.best_of(starts, _SOLVED_STARTS)
        if problem.cost(best) < problem.cost(z):
            z, refined = best, True
        if model == "elastic-nonlinear":
            line, problem, z = _settle_yield(line, problem, z, problem_of, settled)
        if _undetermined(problem, z):
            problem = problem_of(line, line.theta(features), "its loop feature")
            z = problem.solve(z)
    coords = line
    if envelope == "curve":
        coords = Coordinates(model, "curve", transition, knots=knots_over(path, knots), span=span, fixed_yield=line.fixed_yield)
        z = np.append(coords.theta(line.values(z[:-1])), z[-1])
        problem = problem_of(coords, z[:-1] if refine else None, "the fitted lines")
        if refine:
            z = problem.best_of(_curve_starts(coords, z, span), _SOLVED_CURVE_STARTS)
        methods["k"] = methods["k"] + "; curved envelopes started from the fitted lines"
    src = source or f"identified by exleaf ({model}) from a record of {x.size} samples"
    theta = z[:-1]
    params = coords.params(theta, layout, src)
    F_fit = problem.simulate(params, z[-1])
    residual = F_fit - problem.F
    errors = standard_errors(problem.reported, z, problem.jacobian(z), residual)
    if problem.prior is not None:
        values = coords.reported(theta)
        for name, se in errors.items():
            if not se <= UNDETERMINED * abs(values[name]) and name not in settled:
                settled[name] = (
                    f"not determined by the record: settled by a weak prior towards "
                    f"{problem.prior_of} (weight {PRIOR:g} of the force range per unit coordinate)"
                )
    if coords.fixed_yield is not None and "yield_fraction" in methods:
        methods["yield_fraction"] += f"; settled at {SETTLED_YIELD:g} (see settled)"
    softest = min(params.k_UL, params.envelope.unloading.slopes().min()) if params.envelope else params.k_UL
    parameters = {}
    for name, value in coords.reported(theta).items():
        parameters[name] = {"value": value, "std_error": errors[name]}
        if name in methods:
            parameters[name].update(initial=float(features[name]), method=methods[name] + ("; refined by least squares" if refined else ""))
    report = FitReport(
        model=model,
        envelope=envelope,
        transition=transition if model == "elastic-nonlinear" else "none",
        parameters=parameters,
        nrmse=nrmse(problem.F, F_fit),
        energy_error=_energy_error(F, F_fit, path, i0),
        rms_residual=float(np.sqrt(np.mean(residual**2))),
        n_samples=int(x.size),
        n_turning_points=int(tps.size),
        n_major_branches=int(n_major),
        noise_displacement=bounded_by_residual(sigma_x, residual, gain=softest),
        noise_force=bounded_by_residual(sigma_F, residual),
        at_bound=coords.at_bound(theta) if refine else [],
        refined=refined,
        notes=notes,
        settled=settled,
        identified_range={"displacement": [float(np.min(x)), float(np.max(x))], "force": [float(np.min(F)), float(np.max(F))]},
    )
    return params, report
