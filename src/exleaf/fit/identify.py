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
   coarse to trust).  Curved envelopes (``envelope="curve"``) start from the fitted lines.
5. Report (:mod:`exleaf.fit.report`): NRMSE and dissipated-energy error, noise, standard
   errors from the least-squares Jacobian, parameters at a bound.

The result is an :class:`~exleaf.params.EPLSParams` and a :class:`~exleaf.fit.report.FitReport`.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import least_squares

from ..errors import ExleafError
from .coordinates import Coordinates, knots_over
from .features import branches, initial_estimates
from .noise import bounded_by_residual, monotone_path, noise_std
from .report import FitReport, standard_errors
from ..laws.epls import EPLS, make_state
from ..analysis.metrics import energy_error, nrmse, turning_indices
from ..params import EPLS_MODELS, TABLE_3_4, TRANSITIONS, Layout

ENVELOPES = ("line", "curve")

#: knots of a curved envelope unless told otherwise
DEFAULT_KNOTS = 6

#: starting points tried besides the loop features: k/k_L, f_y, transition length / span
_START_GRID = {"k_ratio": (1.5, 2.5, 4.0), "yield_fraction": (0.6, 0.8, 0.9, 0.97),
               "length": (0.01, 0.03, 0.1)}

#: how many of the best starts the least squares runs from (the best result is kept)
_SOLVED_STARTS = 4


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
            raise ExleafError(f"identification found a non-positive {key} ({est[key]:.4g}); "
                              "is the record in compression-negative convention?")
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
    """

    def __init__(self, coords, path, F, i0, d_before, layout):
        self.coords, self.layout = coords, layout
        self.x = path[i0:]
        self.F = F[i0:]
        self.d_before = d_before
        self.force_unit = 0.01 * float(np.ptp(F))
        self.lower = np.append(coords.lower, -np.inf)
        self.upper = np.append(coords.upper, np.inf)

    def simulate(self, params, delta=0.0):
        F0 = self.F[0] + delta * self.force_unit
        return EPLS(params).simulate(self.x, state=make_state(self.x[0], F0, self.x[0], F0, self.d_before))

    def residual(self, z):
        return self.simulate(self.coords.params(z[:-1], self.layout), z[-1]) - self.F

    def cost(self, z) -> float:
        return float(np.sum(self.residual(z) ** 2))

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

    def solve(self, z0):
        return least_squares(self.residual, z0, bounds=(self.lower, self.upper),
                             method="trf", x_scale=1.0, diff_step=1e-4)


def _energy_error(F, F_fit, path, i0) -> float:
    """:func:`exleaf.analysis.metrics.energy_error` of the fit (from sample ``i0`` on) over the record's
    cycles; the record before ``i0`` is kept (as measured) so that the first turning point can
    bound a cycle."""
    return energy_error(F, np.concatenate([F[:i0], F_fit]), path)


def identify(time, displacement, force, model: str = "elastic-linear", layout: Layout | None = None,
             refine: bool = True, source: str | None = None, envelope: str = "line",
             transition: str = "linear", knots: int = DEFAULT_KNOTS):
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
        notes.append(f"displacement noise {sigma_x:.3g} m: simulated on the displacement made monotone "
                     "between reversals larger than the noise")
    tps = turning_indices(path, tol=max(8.0 * sigma_x, 0.05 * span))
    if tps.size < 2:
        raise ExleafError(f"record has no loop: found {tps.size} turning point(s), need at least 2")
    all_branches = branches(path, tps)
    est, methods, n_major = initial_estimates(path, F, all_branches, sigma_F, model, notes)
    est = _sanitised(est, notes)
    i0, d_before = int(all_branches[1].start), all_branches[0].direction

    line = Coordinates(model, "line", transition, span=span)
    problem = _Problem(line, path, F, i0, d_before, layout)
    features = dict(est)
    if transition == "exponential":
        features["transition_length"] = 0.03 * span
        methods["transition_length"] = "started from 3 % of the displacement span"
    z = np.append(line.theta(features), 0.0)
    refined = False
    if refine:
        starts = sorted((np.append(line.theta(v), 0.0) for v in _starts(est, model, transition, span)),
                        key=problem.cost)
        best = min((problem.solve(z0) for z0 in starts[:_SOLVED_STARTS]), key=lambda s: s.cost)
        if best.cost < problem.cost(z):
            z, refined = best.x, True
    coords = line
    if envelope == "curve":
        coords = Coordinates(model, "curve", transition, knots=knots_over(path, knots), span=span)
        problem = _Problem(coords, path, F, i0, d_before, layout)
        z = np.append(coords.theta(line.values(z[:-1])), z[-1])
        if refine:
            z = problem.solve(z).x
        methods["k"] = methods["k"] + "; curved envelopes started from the fitted lines"
    src = source or f"identified by exleaf ({model}) from a record of {x.size} samples"
    theta = z[:-1]
    params = coords.params(theta, layout, src)
    F_fit = problem.simulate(params, z[-1])
    residual = F_fit - problem.F
    errors = standard_errors(problem.reported, z, problem.jacobian(z), residual)
    softest = min(params.k_UL, params.envelope.unloading.slopes().min()) if params.envelope else params.k_UL
    parameters = {}
    for name, value in coords.reported(theta).items():
        parameters[name] = {"value": value, "std_error": errors[name]}
        if name in methods:
            parameters[name].update(initial=float(features[name]), method=methods[name]
                                    + ("; refined by least squares" if refined else ""))
    report = FitReport(
        model=model, envelope=envelope, transition=transition if model == "elastic-nonlinear" else "none",
        parameters=parameters, nrmse=nrmse(problem.F, F_fit),
        energy_error=_energy_error(F, F_fit, path, i0),
        rms_residual=float(np.sqrt(np.mean(residual ** 2))),
        n_samples=int(x.size), n_turning_points=int(tps.size), n_major_branches=int(n_major),
        noise_displacement=bounded_by_residual(sigma_x, residual, gain=softest),
        noise_force=bounded_by_residual(sigma_F, residual),
        at_bound=coords.at_bound(theta) if refine else [], refined=refined, notes=notes,
        identified_range={"displacement": [float(np.min(x)), float(np.max(x))],
                          "force": [float(np.min(F)), float(np.max(F))]})
    return params, report
