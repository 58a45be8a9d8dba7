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
5. Settling (:mod:`exleaf.fit.settle`); rules a and b each only if the record supports its limit as well
   as the free fit (the sum of squared force residuals rises by at most ``s²``, one residual
   variance: within one standard error); the other parameters are then refitted.  Left free,
   the least squares would stop anywhere in that flat valley, wherever rounding took it.  The
   report's ``settled`` says what was done.

   a. A yield fraction above 0.5 that the record does not determine (its standard error above
      :data:`~exleaf.fit.report.UNDETERMINED` of its value, or its coordinate at the upper
      bound) is settled at the limit its fit approached, ``f_y = 1``, the model without an
      elastic branch.
   b. An exponential transition whose length the record does not determine (the same test, or
      its coordinate at the lower bound) is too short to see: it is settled at its short end,
      the lower bound of its coordinate
      (:data:`~exleaf.fit.coordinates.SHORTEST_LENGTH` of the displacement span).
   c. A fit that still leaves a parameter undetermined is refitted with a weak prior
      (:data:`PRIOR`) on every coordinate towards the loop features (step 3): a band edge the
      record never reaches then stays at its feature instead of drifting with rounding.
6. Curved envelopes (``envelope="curve"``) start from the fitted lines and from a fixed grid
   of yield fractions and transition lengths; every coordinate carries the weak prior towards
   the fitted lines, so a knot force the record does not reach stays where the lines put it.
   A transition length settled on the lines stays settled; one the curved fit does not
   determine is settled by rule 5b (the force residual compared, not the prior's rows).
   A curved fit whose dissipated energy per cycle misses the record's by more than
   :data:`ENERGY_MISS` while the record's band stands clear of its force noise
   (:data:`BAND_CLEAR`) is refitted from the same starts with the energy per cycle as one more
   row of the least squares (:data:`ENERGY_WEIGHT`), and the refit is kept if it misses less.
7. Report (:mod:`exleaf.fit.report`): NRMSE and dissipated-energy error, noise, standard
   errors from the least-squares Jacobian, parameters at a bound; a fit that still misses the
   energy by more than :data:`ENERGY_MISS` with the band clear of the noise is a *poor fit*
   (``FitReport.poor_fit``; ``exleaf identify`` exits 2 unless ``--accept-poor-fit``).

A record of more than :data:`LONG_RECORD` samples (a densely logged rig record: 600 000
samples for ten minutes at 1 kHz) is fitted on a reduced record (:func:`reduced_indices`):
about :data:`REDUCED_SAMPLES` evenly spaced samples of the monotone path and every reversal
of it, on which the law gives exactly the whole path's force at every kept sample; its noise
comes from four chunks of the record (:func:`exleaf.fit.noise.long_noise_std`).  The fit's
NRMSE, energy error and residual are then those of the whole record, and the standard errors
are scaled to its samples.  Shorter records, every committed rig record among them (at most
2 002 samples), are fitted as they are.  The least squares runs on one BLAS thread
(:mod:`exleaf.fit.blas`).

The result is an :class:`~exleaf.params.EPLSParams` and a :class:`~exleaf.fit.report.FitReport`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.optimize import least_squares

from ..analysis.metrics import nrmse, turning_indices, work
from ..analysis.transforms import logit
from ..errors import ExleafError
from ..laws.epls import EPLS, make_state
from ..params import EPLS_MODELS, TABLE_3_4, TRANSITIONS, Layout
from .blas import single_thread
from .coordinates import Coordinates, knots_over
from .features import branches, initial_estimates
from .noise import bounded_by_residual, long_noise_std, monotone_path, noise_std
from .report import UNDETERMINED, FitReport, standard_errors
from .settle import SETTLED_YIELD, settle_transition, settle_yield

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

#: a fit whose dissipated energy per cycle misses the record's by more than this fraction, while
#: the record's band stands clear of its force noise (:data:`BAND_CLEAR`), is a poor fit: a curved
#: fit is then refitted with the energy in the least squares (:data:`ENERGY_WEIGHT`), and one that
#: still misses is reported (:attr:`~exleaf.fit.report.FitReport.poor_fit`; ``exleaf identify``
#: exits non-zero unless ``--accept-poor-fit``)
ENERGY_MISS = 0.10

#: the record's band stands clear of its noise when its mean height (energy per cycle over the
#: cycle's displacement travel) is at least this many force-noise standard deviations
BAND_CLEAR = 5.0

#: weight of the energy row of a refit: missing the record's energy per cycle by a fraction ``e``
#: costs as much as an RMS force error of ``ENERGY_WEIGHT·e`` of the record's force range
ENERGY_WEIGHT = 0.1

#: a record of more samples than this is fitted on a reduced record (:func:`reduced_indices`);
#: every committed rig record has at most 2 002, and on them nothing changes
LONG_RECORD = 50_000

#: samples of the reduced record (besides every reversal of the path, which it always keeps)
REDUCED_SAMPLES = 6_000


def path_reversals(path) -> np.ndarray:
    """Indices where the path's direction changes: the first sample of each extreme (of its
    plateau, where the monotone path is flat there)."""
    dx = np.diff(path)
    moving = np.flatnonzero(dx != 0.0)
    if moving.size < 2:
        return np.empty(0, dtype=int)
    sign = np.sign(dx[moving])
    return moving[np.flatnonzero(sign[1:] != sign[:-1])] + 1


def reduced_indices(path, count: int = REDUCED_SAMPLES, keep=()) -> np.ndarray:
    """Sorted sample indices of a reduced record: every ``m``-th sample (``m`` so that about
    ``count`` remain), every reversal of ``path`` (:func:`path_reversals`), the ends and
    ``keep``.

    EPLS is rate independent and its force at a sample is a function of the displacement and
    of the turning point its branch left (:func:`exleaf.laws.epls.branch_force`): simulated
    on the reduced path, which holds every reversal, the law gives at each kept sample exactly
    the force it gives there on the whole path.  The reduced least squares is the whole
    record's on a uniform subsample (plus the reversals), so its optimum is the whole
    record's up to the sampling scatter of the residual, which shrinks as the record grows.
    """
    n = int(np.asarray(path).size)
    step = max(1, n // max(int(count), 1))
    idx = np.concatenate([np.arange(0, n, step), path_reversals(path), [0, n - 1], np.asarray(keep, dtype=int)])
    return np.unique(idx)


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


def check_record(time, displacement, force):
    """``(displacement, force)`` as float arrays [m], [N] of a record fit for identification, or an
    :class:`~exleaf.errors.ExleafError` naming what is wrong (shape, length, NaN, no loop)."""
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

    def __init__(self, coords, path, F, i0, d_before, layout, prior=None, prior_of="", energy=False):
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
        self.energy = False
        if energy:  # over the record's cycles, the record before i0 as measured (_energy_error)
            self.path, self.i0, self.cycles = np.asarray(path, dtype=float), int(i0), cycles(path)
            E_ref = cycle_energy(self.path, np.asarray(F, dtype=float), self.cycles) if self.cycles.size else 0.0
            self.energy = E_ref != 0.0
            if self.energy:
                self.energy_weight = ENERGY_WEIGHT * float(np.ptp(F)) * np.sqrt(self.F.size) / abs(E_ref)

    def simulate(self, params, delta=0.0):
        F0 = self.F[0] + delta * self.force_unit
        return EPLS(params).simulate(self.x, state=make_state(self.x[0], F0, self.x[0], F0, self.d_before))

    def residual(self, z):
        return self.simulate(self.coords.params(z[:-1], self.layout), z[-1]) - self.F

    def objective(self, z):
        r = self.residual(z)
        rows = [r]
        if self.energy:  # (E_fit − E_ref) from the residual: E is linear in the force
            rows.append([self.energy_weight * cycle_energy(self.path, np.concatenate([np.zeros(self.i0), r]), self.cycles)])
        if self.prior is not None:
            rows.append(self.prior_weight * (z[:-1] - self.prior))
        return rows[0] if len(rows) == 1 else np.concatenate(rows)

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


def cycles(path) -> np.ndarray:
    """``(start, stop)`` index pairs of the complete cycles of ``path``, as
    :func:`exleaf.analysis.metrics.cycle_bounds` finds them (compiled turning points)."""
    path = np.asarray(path, dtype=float)
    idx = turning_indices(path, tol=0.01 * float(np.ptp(path)))
    minima = [i for i in idx if (i > 0 and path[i] <= path[i - 1])]
    return np.array(list(zip(minima[:-1], minima[1:])), dtype=int).reshape(-1, 2)


def cycle_energy(path, F, bounds) -> float:
    """Mean ``∮ F dx`` [J] over the cycles ``bounds`` (trapezoidal, as
    :func:`exleaf.analysis.metrics.work`)."""
    w = np.concatenate([[0.0], np.cumsum(0.5 * (F[1:] + F[:-1]) * np.diff(path))])
    return float(np.mean(w[bounds[:, 1]] - w[bounds[:, 0]]))


def band_height(path, F, bounds) -> float:
    """The record's mean band height [N]: its energy per cycle over the cycles' mean travel."""
    travel = np.mean([np.ptp(path[a : b + 1]) for a, b in bounds])
    return abs(cycle_energy(path, F, bounds)) / travel if travel > 0 else 0.0


def _energy_error(F, F_fit, path, i0) -> float:
    """:func:`exleaf.analysis.metrics.energy_error` of the fit (from sample ``i0`` on) over the record's
    cycles; the record before ``i0`` is kept (as measured) so that the first turning point can
    bound a cycle.  The same cycles and sums, with the compiled :func:`~exleaf.analysis.metrics.turning_indices`."""
    path = np.asarray(path, dtype=float)
    F_pred = np.concatenate([F[:i0], F_fit])
    idx = turning_indices(path, tol=0.01 * float(np.ptp(path)))
    minima = [i for i in idx if (i > 0 and path[i] <= path[i - 1])]
    bounds = list(zip(minima[:-1], minima[1:]))
    if not bounds:
        return float("nan")
    e_ref = float(np.mean([work(path[a : b + 1], F[a : b + 1]) for a, b in bounds]))
    e_pred = float(np.mean([work(path[a : b + 1], F_pred[a : b + 1]) for a, b in bounds]))
    if not np.isfinite(e_ref) or e_ref == 0:
        return float("nan")
    return float((e_pred - e_ref) / abs(e_ref))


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
    """Identify EPLS properties from a record (on one linear-algebra thread,
    :func:`exleaf.fit.blas.single_thread`).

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
    with single_thread():
        return _identify(time, displacement, force, model, layout, refine, source, envelope, transition, knots)


def _identify(time, displacement, force, model, layout, refine, source, envelope, transition, knots):
    _check_options(model, envelope, transition, knots)
    x, F = check_record(time, displacement, force)
    layout = layout or TABLE_3_4["normal"]
    notes: list[str] = []
    span = float(np.ptp(x))
    long = x.size > LONG_RECORD
    sigma_x, sigma_F = (long_noise_std(x), long_noise_std(F)) if long else (noise_std(x), noise_std(F))

    path, _ = monotone_path(x, tol=6.0 * sigma_x)
    if np.any(path != x):
        notes.append(f"displacement noise {sigma_x:.3g} m: simulated on the displacement made monotone between reversals larger than the noise")
    tps = turning_indices(path, tol=max(8.0 * sigma_x, 0.05 * span))
    whole = None
    if long:  # fitted on a reduced record; reported on the whole one (reduced_indices)
        keep = reduced_indices(path, REDUCED_SAMPLES, tps)
        whole = (path, F, keep)
        path, F, tps = path[keep], F[keep], np.searchsorted(keep, tps)
        notes.append(
            f"long record ({x.size} samples): fitted on {keep.size} of them (every "
            f"{max(1, x.size // REDUCED_SAMPLES)}th and every reversal), reported on all"
        )
    if tps.size < 2:
        raise ExleafError(f"record has no loop: found {tps.size} turning point(s), need at least 2")
    all_branches = branches(path, tps)
    est, methods, n_major = initial_estimates(path, F, all_branches, sigma_F, model, notes)
    est = _sanitised(est, notes)
    i0, d_before = int(all_branches[1].start), all_branches[0].direction

    def problem_of(coords, prior=None, prior_of="", energy=False):
        return _Problem(coords, path, F, i0, d_before, layout, prior, prior_of, energy)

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
            problem, z = settle_yield(problem, z, problem_of, settled)
            problem, z = settle_transition(problem, z, problem_of, settled)
            line = problem.coords
        if _undetermined(problem, z):
            problem = problem_of(line, line.theta(features), "its loop feature")
            z = problem.solve(z)
    coords = line
    if envelope == "curve":
        coords = Coordinates(model, "curve", transition, knots_over(path, knots), span, line.fixed_yield, line.fixed_length)
        lines = line.values(z[:-1])
        z = np.append(coords.theta(lines), z[-1])
        problem = problem_of(coords, z[:-1] if refine else None, "the fitted lines")
        if refine:
            z_lines = z
            z = problem.best_of(_curve_starts(coords, z_lines, span), _SOLVED_CURVE_STARTS)
            if model == "elastic-nonlinear":  # the lines' prior, in the settled coordinates
                problem, z = settle_transition(problem, z, lambda c: problem_of(c, c.theta(lines), "the fitted lines"), settled)
                coords = problem.coords
                z_lines = np.append(coords.theta(lines), z_lines[-1])
            miss = _energy_error(F, problem.simulate(coords.params(z[:-1], layout), z[-1]), path, i0)
            record_cycles = cycles(path)
            if abs(miss) > ENERGY_MISS and record_cycles.size and band_height(path, F, record_cycles) >= BAND_CLEAR * sigma_F:
                with_energy = problem_of(coords, z_lines[:-1], "the fitted lines", energy=True)
                z_e = with_energy.best_of(_curve_starts(coords, z_lines, span) + [z], _SOLVED_CURVE_STARTS)
                miss_e = _energy_error(F, with_energy.simulate(coords.params(z_e[:-1], layout), z_e[-1]), path, i0)
                if abs(miss_e) < abs(miss):
                    notes.append(
                        f"the force fit missed the dissipated energy by {100 * miss:+.1f} %: refitted with "
                        f"the energy per cycle in the least squares (weight {ENERGY_WEIGHT:g}), "
                        f"{100 * miss_e:+.1f} %"
                    )
                    z, problem = z_e, with_energy
        methods["k"] = methods["k"] + "; curved envelopes started from the fitted lines"
    src = source or f"identified by exleaf ({model}) from a record of {x.size} samples"
    theta = z[:-1]
    params = coords.params(theta, layout, src)
    F_fit = problem.simulate(params, z[-1])
    residual = F_fit - problem.F
    errors = standard_errors(problem.reported, z, problem.jacobian(z), residual)
    fitted = problem
    if whole is not None:
        path, F, keep = whole
        scale = math.sqrt(residual.size / (F.size - keep[i0]))  # JᵀJ grows with the samples
        errors = {n: e * scale for n, e in errors.items()}
        i0 = int(keep[i0])
        problem = problem_of(coords)
        F_fit = problem.simulate(params, z[-1])
        residual = F_fit - problem.F
    if fitted.prior is not None:
        values = coords.reported(theta)
        for name, se in errors.items():
            if not se <= UNDETERMINED * abs(values[name]) and name not in settled:
                settled[name] = (
                    f"not determined by the record: settled by a weak prior towards "
                    f"{fitted.prior_of} (weight {PRIOR:g} of the force range per unit coordinate)"
                )
    if coords.fixed_yield is not None and "yield_fraction" in methods:
        methods["yield_fraction"] += f"; settled at {SETTLED_YIELD:g} (see settled)"
    if coords.fixed_length is not None:
        methods["transition_length"] += "; settled at its short end (see settled)"
    softest = min(params.k_UL, params.envelope.unloading.slopes().min()) if params.envelope else params.k_UL
    parameters = {}
    for name, value in coords.reported(theta).items():
        parameters[name] = {"value": value, "std_error": errors[name]}
        if name in methods:
            parameters[name].update(initial=float(features[name]), method=methods[name] + ("; refined by least squares" if refined else ""))
    energy = _energy_error(F, F_fit, path, i0)
    poor = ""
    record_cycles = cycles(path)
    if refine and record_cycles.size and abs(energy) > ENERGY_MISS:
        band = band_height(path, F, record_cycles)
        if band >= BAND_CLEAR * sigma_F:
            poor = (
                f"dissipated energy per cycle {100 * energy:+.1f} % off the record's, whose band "
                f"(mean height {band:.4g} N) stands clear of its force noise ({sigma_F:.3g} N)"
            )
    report = FitReport(
        model=model,
        envelope=envelope,
        transition=transition if model == "elastic-nonlinear" else "none",
        parameters=parameters,
        nrmse=nrmse(problem.F, F_fit),
        energy_error=energy,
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
    report.poor_fit = poor
    return params, report
