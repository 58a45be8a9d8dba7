r"""Identification of the Exudyn friction law (:mod:`exleaf.laws.friction`) from a record.

Four parameters, ``k`` [N/m], ``x_off`` [m], ``F_f`` [N] and ``k_s`` [N/m], fitted by least squares
on the force residual ``F_law(x) − F_record`` over the whole record.

How
---
The force is linear in ``k`` and in ``k·x_off``: for a given slider (``F_f``, ``k_s``) the
friction history ``f(x)`` is fixed, and ``k`` and the intercept follow from one linear least
squares.  So the search runs over the two slider coordinates ``(ln F_f, ln k_s)`` alone (the
linear pair eliminated, *variable projection*), by :func:`scipy.optimize.least_squares` from
deterministic starts: the friction force from the half-width of the band that the record's
straight-line residual spans, times :data:`FRICTION_STARTS`, and the sticking stiffness as
multiples :data:`STICKING_STARTS` of the fitted ``k``.  The best start is refined and the
smallest cost wins.  The friction history starts at ``−F_f`` at the first sample (the law's
initial state, as if just loaded); the law is rate independent, so the record's times are only
checked.

Standard errors are those of the full four-parameter problem at the solution
(:func:`exleaf.fit.report.standard_errors`, central differences of the residual).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from ..analysis.metrics import energy_error, nrmse, turning_indices
from ..errors import ExleafError
from ..laws.friction import FIELDS, MODEL, ExudynFriction, FrictionParams, friction_history
from .noise import bounded_by_residual, noise_std
from .report import FitReport, standard_errors

#: Starts of the friction force, as fractions of the half-width of the straight-line residual's band.
FRICTION_STARTS = (0.5, 1.0)
#: Starts of the sticking stiffness, as multiples of the straight-line stiffness.
STICKING_STARTS = (1.0, 4.0, 16.0, 64.0)
#: The slider's coordinates stay within these factors of their start scale (a finite search box).
LOG_SPAN = math.log(1e4)


def _check(time, displacement, force):
    try:
        t = np.asarray(time, dtype=float)
        x = np.asarray(displacement, dtype=float)
        F = np.asarray(force, dtype=float)
    except (TypeError, ValueError):
        raise ExleafError("time, displacement and force must be numeric arrays") from None
    if not (t.ndim == x.ndim == F.ndim == 1) or not (t.size == x.size == F.size):
        raise ExleafError("time, displacement and force must be 1-D arrays of one length")
    if x.size < 8:
        raise ExleafError(f"a record of {x.size} samples is too short to identify a friction spring (need 8)")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x)) and np.all(np.isfinite(F))):
        raise ExleafError("record contains NaN or infinite values")
    if np.any(np.diff(t) <= 0):
        raise ExleafError("time must increase strictly")
    if not np.ptp(x) > 0:
        raise ExleafError("record has no displacement range")
    return x, F


class _Problem:
    """The residual in the slider coordinates ``z = (ln F_f, ln k_s)``, the linear pair eliminated."""

    def __init__(self, x, F):
        self.x, self.F = x, F
        self.A = np.column_stack([x, np.ones_like(x)])

    def linear(self, friction):
        """``(k, c)`` of ``F − f ≈ k·x + c`` and the residual."""
        coef, *_ = np.linalg.lstsq(self.A, self.F - friction, rcond=None)
        return coef, self.A @ coef + friction - self.F

    def friction(self, z):
        F_f, k_s = math.exp(z[0]), math.exp(z[1])
        return friction_history(self.x, -F_f, F_f, k_s)

    def residual(self, z):
        return self.linear(self.friction(z))[1]

    def cost(self, z) -> float:
        r = self.residual(z)
        return float(r @ r)

    def params(self, z, source: str) -> FrictionParams:
        coef, _ = self.linear(self.friction(z))
        k, c = float(coef[0]), float(coef[1])
        if not k > 0:
            raise ExleafError(f"the record gives no positive stiffness (fitted k = {k:g} N/m)")
        return FrictionParams(k, -c / k, math.exp(z[0]), math.exp(z[1]), source)


def full_residual(x, F, theta):
    """Force residual [N] of the law ``theta = [k, x_off, F_f, k_s]`` on the record ``(x, F)``."""
    k, x_off, F_f, k_s = theta
    return k * (x - x_off) + friction_history(x, -F_f, F_f, k_s) - F


def _errors(x, F, params: FrictionParams) -> dict:
    theta = params.vector()
    r0 = full_residual(x, F, theta)
    jac = np.empty((x.size, theta.size))
    for i in range(theta.size):
        h = 1e-6 * max(abs(theta[i]), 1e-3 if FIELDS[i] == "offset" else 1e-12)
        up, dn = theta.copy(), theta.copy()
        up[i] += h
        dn[i] -= h
        jac[:, i] = (full_residual(x, F, up) - full_residual(x, F, dn)) / (2 * h)
    return standard_errors(lambda th: dict(zip(FIELDS, (float(v) for v in th))), theta, jac, r0)


def identify_friction(time, displacement, force, refine: bool = True, source: str | None = None):
    """Identify the Exudyn friction law from a record (module notes).

    Parameters
    ----------
    time : array_like
        Sample times [s] (only checked: the law is rate independent).
    displacement : array_like
        Seat displacement [m], compression negative.
    force : array_like
        Spring force [N], compression negative.
    refine : bool
        Run the least squares (without it: the best start).
    source : str, optional
        Text for the parameters' ``source`` field.

    Returns
    -------
    params : FrictionParams
    report : FitReport

    Raises
    ------
    ExleafError
        Bad arrays, a record without a loop, or no positive stiffness.
    """
    x, F = _check(time, displacement, force)
    problem = _Problem(x, F)
    span = float(np.ptp(x))
    tps = turning_indices(x, tol=0.05 * span)
    if tps.size < 1:
        raise ExleafError("record has no loop: the displacement never reverses")
    coef, r_line = problem.linear(np.zeros_like(x))
    k_line = float(coef[0])
    if not k_line > 0:
        raise ExleafError(f"the record gives no positive stiffness (straight line k = {k_line:g} N/m)")
    half_band = max(float(np.percentile(np.abs(r_line), 90)), 1e-9 * float(np.ptp(F)) + 1e-300)
    starts = [np.array([math.log(a * half_band), math.log(m * k_line)]) for a in FRICTION_STARTS for m in STICKING_STARTS]
    starts.sort(key=problem.cost)
    z = starts[0]
    refined = False
    if refine:
        lo = np.array([math.log(half_band) - LOG_SPAN, math.log(k_line) - LOG_SPAN])
        hi = np.array([math.log(half_band) + LOG_SPAN, math.log(k_line) + LOG_SPAN])
        best = None
        for z0 in starts[:3]:
            sol = least_squares(
                problem.residual,
                np.clip(z0, lo, hi),
                bounds=(lo, hi),
                method="trf",
                x_scale=1.0,
                diff_step=1e-7,
                xtol=1e-12,
                ftol=1e-12,
                gtol=1e-12,
                max_nfev=400,
            )
            cost = float(sol.fun @ sol.fun)
            if best is None or cost < best[1]:
                best = (sol.x, cost)
        if best[1] < problem.cost(z):
            z, refined = best[0], True
    src = source or f"identified by exleaf ({MODEL}) from a record of {x.size} samples"
    params = problem.params(z, src)
    F_fit = ExudynFriction(params).simulate(x)
    residual = F_fit - F
    errors = _errors(x, F, params)
    parameters = {n: {"value": getattr(params, n), "std_error": errors[n]} for n in FIELDS}
    at_bound = []
    if refine:
        lo_hi = (math.log(half_band) - LOG_SPAN, math.log(half_band) + LOG_SPAN, math.log(k_line) - LOG_SPAN, math.log(k_line) + LOG_SPAN)
        if min(abs(z[0] - lo_hi[0]), abs(z[0] - lo_hi[1])) < 1e-6:
            at_bound.append("friction_force")
        if min(abs(z[1] - lo_hi[2]), abs(z[1] - lo_hi[3])) < 1e-6:
            at_bound.append("sticking_stiffness")
    sigma_x, sigma_F = noise_std(x), noise_std(F)
    report = FitReport(
        model=MODEL,
        envelope="line",
        transition="jenkins",
        parameters=parameters,
        nrmse=nrmse(F, F_fit),
        energy_error=energy_error(F, F_fit, x),
        rms_residual=float(np.sqrt(np.mean(residual**2))),
        n_samples=int(x.size),
        n_turning_points=int(tps.size),
        n_major_branches=int(max(tps.size - 1, 0)),
        noise_displacement=bounded_by_residual(sigma_x, residual, gain=params.stiffness),
        noise_force=bounded_by_residual(sigma_F, residual),
        at_bound=at_bound,
        refined=refined,
        notes=[f"sticking range 2·F_f/k_s = {params.stick_range:.3g} m of a {span:.3g} m displacement range"],
        identified_range={"displacement": [float(np.min(x)), float(np.max(x))], "force": [float(np.min(F)), float(np.max(F))]},
    )
    return params, report


__all__ = ["FRICTION_STARTS", "STICKING_STARTS", "full_residual", "identify_friction"]
