"""Parameter covariance of an identification, and parameter sets drawn from it.

A least-squares fit of the force residual ``r(θ)`` [N] in the unconstrained coordinates θ
(:mod:`exleaf.fit.coordinates`: log of a stiffness, logit of a fraction) has, to first order,
the covariance ``cov(θ) = s²·(JᵀJ)⁺`` with ``J = ∂r/∂θ`` and ``s² = Σr² / (n − p)``
(:mod:`exleaf.fit.report` gives its square roots carried to the reported parameters).  The
reported parameters ``q(θ)`` get the delta-method covariance ``G·cov(θ)·Gᵀ`` with
``G = ∂q/∂θ``.

That covariance takes the residual for white noise.  A law's residual on a rig record is mostly
its lack of fit, smooth along the record and different from record to record, so
:func:`epls_covariance` also offers two honest sources (``kind``): the HAC sandwich of
:mod:`exleaf.fit.hac` (the within-record part, consistent under an autocorrelated residual),
and that plus the spread of the parameters identified from the spring's records of other
excitations (:mod:`exleaf.fit.record_spread`, the excitation part).

Parameter sets are drawn in θ: ``θ_i ~ N(θ̂, cov(θ))``, a draw outside the coordinates' bounds
(or, for :func:`draw_epls`, one that explains the record worse than the 99 % quantile of its
linearised misfit allows: ``χ²_p`` for the white covariance, :func:`misfit_limit`) is refused
and drawn again, and each θ_i is mapped back to a parameter set.  Because every θ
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

from ..analysis.metrics import nrmse
from ..errors import ExleafError
from .coordinates import SHORTEST_LENGTH, Coordinates
from .hac import RANK_TOLERANCE, andrews_bandwidth, hac_covariance, normal_inverse, undetermined

#: sources of a parameter covariance (:func:`epls_covariance`)
COVARIANCE_KINDS = ("fit", "hac", "records")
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
    cov, lost = normal_inverse(jac, s2)
    return undetermined(cov, lost)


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
    cov_white : numpy.ndarray, optional
        The white-noise covariance of θ (``s²·(JᵀJ)⁺``), whatever ``cov_theta``'s source: the
        scale of ``misfit`` (None: ``cov_theta`` is that one).
    detail : dict, optional
        The source of ``cov_theta``: ``kind`` (:data:`COVARIANCE_KINDS`), with the HAC bandwidth
        [samples] and the number of other records where they apply, and for ``"records"`` the
        ``misfit_limit`` of :func:`draw_epls` (the largest misfit of the other records'
        parameter sets on this record, at least the white limit).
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
    cov_white: np.ndarray | None = None
    detail: dict | None = None

    @property
    def std_errors(self) -> dict:
        """``{name: standard error}`` (SI)."""
        return {n: float(np.sqrt(self.cov[i, i])) for i, n in enumerate(self.names)}

    def block(self) -> dict:
        """:func:`covariance_block` of this covariance."""
        return covariance_block(self.names, self.cov, self.coordinates.names, self.theta, self.cov_theta)


def check_covariance(kind) -> str:
    """``kind`` if it is one of :data:`COVARIANCE_KINDS`, else a one-line :class:`ExleafError`."""
    if kind not in COVARIANCE_KINDS:
        raise ExleafError(f"unknown covariance {kind!r}; known: {', '.join(COVARIANCE_KINDS)}")
    return kind


def epls_covariance(time, displacement, force, params, kind: str = "fit", others=()) -> ParameterCovariance:
    """Covariance of EPLS parameters (straight or curved envelopes) on the record they were identified from.

    The residual is the identification's (:func:`exleaf.fit.identify.identify`: the law run
    from the record's first turning point, whose measured force is a fitted nuisance), at
    ``params`` rather than refitted, so a parameter file gets the covariance of its own values.
    A yield fraction the identification settled at 1 (no elastic branch, the report's
    ``settled``) is held there: it has no variance and every draw keeps it.  The weak prior an
    identification may add for an undetermined coordinate is not part of the residual: the
    covariance is the record's alone.

    ``kind`` names the source of the uncertainty (:data:`COVARIANCE_KINDS`):

    * ``"fit"``: ``s²·(JᵀJ)⁺``, the residual taken as white noise
      (:func:`covariance_from_jacobian`);
    * ``"hac"``: the Newey–West sandwich with a Bartlett kernel and Andrews' AR(1) bandwidth
      (:func:`exleaf.fit.hac.hac_covariance`), consistent when the residual is autocorrelated
      (a lack of fit that is smooth along the record);
    * ``"records"``: the HAC covariance plus the record-to-record covariance of the parameters
      identified from ``others``, the same spring's records of other excitations
      (:mod:`exleaf.fit.record_spread`): the within-record and the excitation parts, taken as
      independent.

    Parameters
    ----------
    time, displacement, force : array_like
        The record: [s], seat displacement [m], force [N], compression negative.
    params : EPLSParams
        Elastic-linear or elastic-nonlinear parameters at a fixed loaded length, with the seed's
        straight envelopes or curved ones whose two curves share their knots.
    kind : str
        One of :data:`COVARIANCE_KINDS`.
    others : sequence of (displacement, force)
        For ``kind="records"``: the other records ([m], [N]), at least one.

    Returns
    -------
    ParameterCovariance

    Raises
    ------
    ExleafError
        A variable loaded length, curves on different knots, a record without a loop,
        parameters the record does not determine, an unknown ``kind`` or ``"records"`` without
        other records.
    """
    from .identify import SETTLED_YIELD  # the identification's own settling rule
    from .record_spread import between_records, record_deviations, record_problem

    check_covariance(kind)
    if kind == "records" and not len(others):
        raise ExleafError("covariance 'records' needs at least one other record of the spring")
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
    problem = record_problem(coords, x, F, params.layout)
    theta = coords.theta(coords.values_of(params))
    # the nuisance alone refitted at the given parameters (a file keeps no record of it)
    delta = least_squares(lambda d: problem.residual(np.append(theta, d)), [0.0], method="lm").x[0]
    z = np.append(theta, delta)
    jac, res = problem.jacobian(z), problem.residual(z)
    p = z.size - 1
    white = covariance_from_jacobian(jac, res)[:p, :p]
    detail = {"kind": kind}
    if kind == "fit":
        cov_theta = white
    else:
        lags = andrews_bandwidth(res)
        cov_theta = hac_covariance(jac, res, lags)[:p, :p]
        detail["bandwidth"] = lags
    cost0 = problem.cost(z)
    s2 = cost0 / max(problem.F.size - z.size, 1)

    def misfit(t):
        return (problem.cost(np.append(t, delta)) - cost0) / s2

    if kind == "records":
        dev = record_deviations([record_problem(coords, xo, Fo, params.layout) for xo, Fo in others], theta)
        cov_theta = cov_theta + between_records(dev)
        inside = np.clip(theta + dev, coords.lower + 1e-9, coords.upper - 1e-9)
        # the worst the spring's own records' parameter sets explain this record (never below
        # the white limit): a draw worse than every one of them is refuted by all the records
        detail.update(records=len(others), misfit_limit=max(float(max(misfit(t) for t in inside)), float(chi2.ppf(RECORD_LEVEL, p))))
    if not np.all(np.isfinite(cov_theta)):
        raise ExleafError("the record does not determine every EPLS coordinate: no covariance to draw from")
    names, cov = delta_method(coords.reported, theta, cov_theta)
    reported = coords.reported(theta)

    def record_nrmse(t):
        return nrmse(problem.F, problem.residual(np.append(t, delta)) + problem.F)

    values = np.array([reported[n] for n in names])
    return ParameterCovariance(coords, theta, cov_theta, names, values, cov, params.layout, misfit, record_nrmse, white, detail)


def misfit_limit(cov_theta, cov_white, level: float, samples: int = 200_000) -> float:
    """The ``level`` quantile of the linearised misfit of draws from ``N(θ̂, cov_theta)``.

    To first order the misfit of a draw (:attr:`ParameterCovariance.misfit`) is
    ``(θ − θ̂)ᵀ cov_white⁻¹ (θ − θ̂)``, which for draws from ``cov_theta`` is ``Σ λ_i z_i²``
    with ``z_i`` standard normal and ``λ_i`` the generalised eigenvalues of
    ``(cov_theta, cov_white)``; for ``cov_theta = cov_white`` it is ``χ²_p``, whose quantile is
    returned exactly.  Otherwise the quantile is estimated from ``samples`` draws of a fixed
    seed (so it is a function of the covariances alone).
    """
    from scipy.linalg import eigh

    a = np.asarray(cov_theta, dtype=float)
    b = np.asarray(cov_white, dtype=float)
    if a.shape == b.shape and np.array_equal(a, b):
        return float(chi2.ppf(level, a.shape[0]))
    lam = np.clip(eigh(0.5 * (a + a.T), 0.5 * (b + b.T), eigvals_only=True), 0.0, None)
    z = np.random.default_rng(0).standard_normal((samples, lam.size))
    return float(np.quantile((z**2) @ lam, level))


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
    the record within the ``level`` quantile of its linearised misfit (:func:`misfit_limit`:
    ``χ²_p`` with ``p`` coordinates for the white covariance; wider for a wider one; for the
    ``"records"`` covariance the misfit of the worst of the other records' own parameter sets,
    ``cov.detail["misfit_limit"]``, since the excitation part is far from linear): where the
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
        white = cov.cov_theta if cov.cov_white is None else cov.cov_white
        given = (cov.detail or {}).get("misfit_limit")
        limit = misfit_limit(cov.cov_theta, white, level) if given is None else float(given)

        def accept(t):
            return cov.misfit(t) <= limit

    thetas = draw_theta(cov.theta, cov.cov_theta, n, seed, c.lower, c.upper, accept)
    return [c.params(t, cov.layout, source) for t in thetas]


__all__ = [
    "COVARIANCE_KINDS",
    "MAX_REDRAWS",
    "RECORD_LEVEL",
    "ParameterCovariance",
    "check_covariance",
    "RANK_TOLERANCE",
    "covariance_block",
    "covariance_from_jacobian",
    "delta_method",
    "draw_epls",
    "draw_theta",
    "epls_covariance",
    "misfit_limit",
]
