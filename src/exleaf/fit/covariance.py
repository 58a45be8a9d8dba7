"""Parameter covariance of an identification, and parameter sets drawn from it.

A least-squares fit of the force residual ``r(θ)`` [N] in the unconstrained coordinates θ
(:mod:`exleaf.fit.coordinates`: log of a stiffness, logit of a fraction) has, to first order,
the covariance ``cov(θ) = s²·(JᵀJ)⁺`` with ``J = ∂r/∂θ`` and ``s² = Σr² / (n − p)``
(:mod:`exleaf.fit.report` gives its square roots carried to the reported parameters).  The
reported parameters ``q(θ)`` get the delta-method covariance ``G·cov(θ)·Gᵀ`` with
``G = ∂q/∂θ``.

Parameter sets are drawn in θ: ``θ_i ~ N(θ̂, cov(θ))``, a draw outside the coordinates' bounds
(or, for :func:`draw_epls`, one that explains the record worse than the 99 % quantile of
``χ²_p`` allows) is refused and drawn again, and each θ_i is mapped back to a parameter set.  Because every θ
inside the bounds is a valid parameter set (``k > k_L > k_UL > 0``, ``0 < f_y < 1``), every
draw is a valid spring; the draws are a function of the seed alone.

:func:`epls_covariance` computes the covariance of an EPLS parameter set on the record it was
identified from (the residual of :func:`exleaf.fit.identify.identify` at those parameters),
so a parameter file written before the covariance was reported can still be drawn from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import chi2

from ..analysis.metrics import nrmse, turning_indices
from ..errors import ExleafError
from .coordinates import SHORTEST_LENGTH, Coordinates
from .features import branches
from .noise import monotone_path, noise_std

#: relative singular value below which a direction of θ counts as not determined by the record
RANK_TOLERANCE = 1e-10
#: quantile of χ²_p within which a drawn set must explain the record (:func:`draw_epls`)
RECORD_LEVEL = 0.99
#: most redraws of one draw outside the coordinates' bounds before giving up
MAX_REDRAWS = 1000


def covariance_from_jacobian(jac, residual) -> np.ndarray:
    """``s²·(JᵀJ)⁺`` of a least-squares solution (module docstring).

    Parameters
    ----------
    jac : numpy.ndarray
        Jacobian of the residual, shape ``(n, p)`` [residual unit per unit of θ].
    residual : numpy.ndarray
        Residual at the solution, shape ``(n,)``.

    Returns
    -------
    numpy.ndarray
        ``(p, p)`` covariance of θ; a direction the record does not determine (singular value
        below :data:`RANK_TOLERANCE` of the largest) makes the rows and columns of the
        coordinates it involves ``inf``.
    """
    jac = np.asarray(jac, dtype=float)
    residual = np.asarray(residual, dtype=float)
    n, p = jac.shape
    s2 = float(np.sum(residual**2)) / max(n - p, 1)
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    keep = sv > sv.max() * RANK_TOLERANCE if sv.size and sv.max() > 0 else np.zeros(sv.size, bool)
    v = vt[keep].T
    cov = s2 * (v / sv[keep] ** 2) @ v.T
    lost = np.any(np.abs(vt[~keep]) > 1e-9, axis=0) if np.any(~keep) else np.zeros(p, bool)
    cov[lost, :] = math.inf
    cov[:, lost] = math.inf
    return cov


def delta_method(function, theta, cov_theta, step: float = 1e-6):
    """Covariance of ``function(θ)`` (a dict of named values) to first order.

    Parameters
    ----------
    function : callable
        ``theta -> {name: value}``.
    theta : numpy.ndarray
        Coordinates at the solution.
    cov_theta : numpy.ndarray
        Their covariance.
    step : float
        Relative central-difference step in θ.

    Returns
    -------
    names : list of str
    cov : numpy.ndarray
        ``G·cov(θ)·Gᵀ`` in the values' units squared.
    """
    theta = np.asarray(theta, dtype=float)
    base = function(theta)
    names = list(base)
    grad = np.zeros((len(names), theta.size))
    for i in range(theta.size):
        h = step * max(1.0, abs(theta[i]))
        up, dn = theta.copy(), theta.copy()
        up[i] += h
        dn[i] -= h
        vu, vd = function(up), function(dn)
        grad[:, i] = [(vu[n] - vd[n]) / (2 * h) for n in names]
    with np.errstate(invalid="ignore"):
        finite = np.where(np.isfinite(cov_theta), cov_theta, 0.0)
        cov = grad @ finite @ grad.T
        lost = ~np.all(np.isfinite(cov_theta), axis=0)
        touched = np.any(np.abs(grad[:, lost]) > 0, axis=1) if lost.any() else np.zeros(len(names), bool)
    cov[touched, :] = math.inf
    cov[:, touched] = math.inf
    return names, cov


def covariance_block(names, cov, coordinate_names=None, theta=None, cov_theta=None) -> dict:
    """The ``covariance`` entry of a parameter file's ``fit`` block, JSON-ready.

    Returns
    -------
    dict
        ``{"parameters": names, "matrix": rows}`` (SI units squared; ``None`` where not
        determined), and with the coordinates ``"coordinates": {"names", "theta", "matrix"}``.
    """

    def rows(m):
        return [[float(v) if math.isfinite(v) else None for v in row] for row in np.asarray(m, dtype=float)]

    block = {"parameters": list(names), "matrix": rows(cov)}
    if coordinate_names is not None:
        block["coordinates"] = {"names": list(coordinate_names), "theta": [float(t) for t in theta], "matrix": rows(cov_theta)}
    return block


@dataclass(frozen=True)
class ParameterCovariance:
    """The covariance of one identified EPLS parameter set.

    Attributes
    ----------
    coordinates : Coordinates
        The θ of the fit (:mod:`exleaf.fit.coordinates`).
    theta : numpy.ndarray
        θ of the parameter set.
    cov_theta : numpy.ndarray
        Covariance of θ (the measured force at the first turning point, a nuisance of the fit,
        marginalised out).
    names : list of str
        Reported parameters (``k``, ``k_L``, ``k_UL``, ``yield_fraction`` ...).
    values : numpy.ndarray
        Their values (SI).
    cov : numpy.ndarray
        Their delta-method covariance (SI units squared).
    layout : Layout
        Layout of the parameter set.
    misfit : callable, optional
        ``θ -> (Σr²(θ) − Σr²(θ̂)) / s²``: how much worse than the fit a θ explains the record,
        in units of the residual variance (what :func:`draw_epls` checks).
    record_nrmse : callable, optional
        ``θ -> NRMSE`` of the law of θ on the record (:func:`exleaf.analysis.metrics.nrmse`).
    """

    coordinates: Coordinates
    theta: np.ndarray
    cov_theta: np.ndarray
    names: list
    values: np.ndarray
    cov: np.ndarray
    layout: object
    misfit: object = None
    record_nrmse: object = None

    @property
    def std_errors(self) -> dict:
        """``{name: standard error}`` (SI)."""
        return {n: float(np.sqrt(self.cov[i, i])) for i, n in enumerate(self.names)}

    def block(self) -> dict:
        """:func:`covariance_block` of this covariance."""
        return covariance_block(self.names, self.cov, self.coordinates.names, self.theta, self.cov_theta)


def epls_covariance(time, displacement, force, params) -> ParameterCovariance:
    """Covariance of EPLS parameters (straight or curved envelopes) on the record they were identified from.

    The residual is the identification's (:func:`exleaf.fit.identify.identify`: the law run
    from the record's first turning point, whose measured force is a fitted nuisance), at
    ``params`` rather than refitted, so a parameter file gets the covariance of its own values.
    A yield fraction the identification settled at 1 (no elastic branch, the report's
    ``settled``) is held there: it has no variance and every draw keeps it.  The weak prior an
    identification may add for an undetermined coordinate is not part of the residual: the
    covariance is the record's alone.

    Parameters
    ----------
    time, displacement, force : array_like
        The record: [s], seat displacement [m], force [N], compression negative.
    params : EPLSParams
        Elastic-linear or elastic-nonlinear parameters at a fixed loaded length, with the seed's
        straight envelopes or curved ones whose two curves share their knots.

    Returns
    -------
    ParameterCovariance

    Raises
    ------
    ExleafError
        A variable loaded length, curves on different knots, a record without a loop,
        or parameters the record does not determine.
    """
    from .identify import SETTLED_YIELD, _Problem  # the identification's own residual

    if params.continuous_length is not None:
        raise ExleafError("epls_covariance covers a fixed loaded length (give the law on xi = s(x) x)")
    envelope = params.envelope
    if envelope is not None and envelope.loading.displacement != envelope.unloading.displacement:
        raise ExleafError("epls_covariance needs the loading and unloading curves on the same knots (as identification makes them)")
    x = np.asarray(displacement, dtype=float)
    F = np.asarray(force, dtype=float)
    if x.shape != F.shape or x.ndim != 1 or np.asarray(time).shape != x.shape:
        raise ExleafError("time, displacement and force must be 1-D and of equal length")
    span = float(np.ptp(x))
    path, _ = monotone_path(x, tol=6.0 * noise_std(x))
    tps = turning_indices(path, tol=max(8.0 * noise_std(x), 0.05 * span))
    if tps.size < 2:
        raise ExleafError(f"record has no loop: found {tps.size} turning point(s), need at least 2")
    found = branches(path, tps)
    i0, d_before = int(found[1].start), found[0].direction
    transition = params.transition if params.model == "elastic-nonlinear" else "linear"
    # a yield fraction the identification settled at its limit (1: no elastic branch) is held
    settled = params.model == "elastic-nonlinear" and params.yield_fraction >= SETTLED_YIELD
    # ... and so is a transition length settled at its short end
    short = transition == "exponential" and params.transition_length <= SHORTEST_LENGTH * span * (1 + 1e-9)
    coords = Coordinates(
        params.model,
        "line" if envelope is None else "curve",
        transition,
        knots=None if envelope is None else envelope.loading.displacement,
        span=span,
        fixed_yield=params.yield_fraction if settled else None,
        fixed_length=params.transition_length if short else None,
    )
    problem = _Problem(coords, path, F, i0, d_before, params.layout)
    theta = coords.theta(coords.values_of(params))
    # the nuisance alone refitted at the given parameters (a file keeps no record of it)
    delta = least_squares(lambda d: problem.residual(np.append(theta, d)), [0.0], method="lm").x[0]
    z = np.append(theta, delta)
    cov_z = covariance_from_jacobian(problem.jacobian(z), problem.residual(z))
    p = z.size - 1
    cov_theta = cov_z[:p, :p]
    if not np.all(np.isfinite(cov_theta)):
        raise ExleafError("the record does not determine every EPLS coordinate: no covariance to draw from")
    names, cov = delta_method(coords.reported, theta, cov_theta)
    reported = coords.reported(theta)
    cost0 = problem.cost(z)
    s2 = cost0 / max(problem.F.size - z.size, 1)

    def misfit(t):
        return (problem.cost(np.append(t, delta)) - cost0) / s2

    def record_nrmse(t):
        return nrmse(problem.F, problem.residual(np.append(t, delta)) + problem.F)

    return ParameterCovariance(coords, theta, cov_theta, names, np.array([reported[n] for n in names]), cov, params.layout, misfit, record_nrmse)


def draw_theta(theta, cov_theta, n: int, seed: int, lower=None, upper=None, accept=None) -> np.ndarray:
    """``n`` draws of ``N(θ̂, cov(θ))`` inside ``[lower, upper]``, reproducible by ``seed``.

    Parameters
    ----------
    theta : numpy.ndarray
        Mean θ̂, shape ``(p,)``.
    cov_theta : numpy.ndarray
        Covariance, ``(p, p)``, symmetric positive semi-definite and finite.
    n : int
        Number of draws.
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    lower, upper : numpy.ndarray, optional
        Bounds of θ (open); a draw outside is refused and drawn again.
    accept : callable, optional
        ``θ -> bool``: a further test a draw must pass (else it is drawn again).

    Returns
    -------
    numpy.ndarray
        ``(n, p)`` draws.
    """
    theta = np.asarray(theta, dtype=float)
    cov = np.asarray(cov_theta, dtype=float)
    if not np.all(np.isfinite(cov)):
        raise ExleafError("cannot draw from a covariance with undetermined directions")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ExleafError(f"the number of draws must be a whole number >= 0, got {n!r}")
    w, v = np.linalg.eigh(0.5 * (cov + cov.T))
    root = v * np.sqrt(np.clip(w, 0.0, None))
    lower = np.full(theta.size, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    upper = np.full(theta.size, np.inf) if upper is None else np.asarray(upper, dtype=float)
    rng = np.random.default_rng(seed)
    out = np.empty((n, theta.size))
    for i in range(n):
        for _ in range(MAX_REDRAWS):
            t = theta + root @ rng.standard_normal(theta.size)
            if np.all(t > lower) and np.all(t < upper) and (accept is None or accept(t)):
                out[i] = t
                break
        else:
            raise ExleafError(f"no draw inside the bounds in {MAX_REDRAWS} tries: the covariance is too wide")
    return out


def draw_epls(cov: ParameterCovariance, n: int, seed: int, source: str = "", level: float | None = RECORD_LEVEL) -> list:
    """``n`` EPLS parameter sets drawn from ``cov``, reproducible by ``seed``.

    The draws are :func:`draw_theta` in the fit's coordinates (so every set is valid).  With
    ``level`` and a covariance that knows its record (``cov.misfit``), a draw must also explain
    the record within the ``level`` quantile of ``χ²_p`` (``p`` coordinates): where the
    record's residual is linear in θ this removes ``1 − level`` of the Gaussian's tails; where
    it is not (a direction the record barely determines, such as a yield fraction near 1), it
    removes the draws the record refutes, which the linearised covariance cannot see.

    Parameters
    ----------
    cov : ParameterCovariance
    n : int
        Number of parameter sets.
    seed : int
    source : str
        ``source`` text of the sets.
    level : float or None
        Quantile of the record check (None: no check).

    Returns
    -------
    list of EPLSParams
    """
    c = cov.coordinates
    accept = None
    if level is not None and cov.misfit is not None:
        limit = float(chi2.ppf(level, cov.theta.size))

        def accept(t):
            return cov.misfit(t) <= limit

    thetas = draw_theta(cov.theta, cov.cov_theta, n, seed, c.lower, c.upper, accept)
    return [c.params(t, cov.layout, source) for t in thetas]


__all__ = [
    "MAX_REDRAWS",
    "RECORD_LEVEL",
    "ParameterCovariance",
    "RANK_TOLERANCE",
    "covariance_block",
    "covariance_from_jacobian",
    "delta_method",
    "draw_epls",
    "draw_theta",
    "epls_covariance",
]
