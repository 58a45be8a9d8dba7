"""Record-to-record spread of identified EPLS parameters: the excitation part of their uncertainty.

A law that were the spring's true law would be identified with the same parameters from every
record of the spring (up to the records' noise).  A law that is not gets parameters that
depend on the excitation it was fitted to: each record pulls the law's errors to where that
record spends its time.  The spread of the parameters identified from the same spring's
records at the same layout with *different excitations* is therefore the part of the
parameter uncertainty that the law's lack of fit causes, which no single record's residual
shows (:mod:`exleaf.fit.hac` has the within-record part).

For nominal parameters θ̂ (those of a parameter file, identified from one record) and ``m``
other records, each record's residual (the identification's: :class:`exleaf.fit.identify._Problem`,
the law run from the record's first turning point with that force a fitted nuisance) is
minimised in the same coordinates θ (:mod:`exleaf.fit.coordinates`: the same knots, the same
held coordinates), from θ̂.  The deviations ``d_j = θ_j − θ̂`` give the between-record
covariance ``C_b = Σ d_j d_jᵀ / m``: the mean square about the nominal parameters (the draws
and the band are centred there, not on the records' mean), of rank at most ``m``.  A
coordinate a record does not reach (a knot outside its displacement range) keeps its nominal
value in that record's fit and so adds no spread.

The records must be of distinct excitations: a record that repeats another's displacement path
at another rate adds no excitation and, for a rate-independent spring, the same parameters.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from ..analysis.metrics import turning_indices
from ..errors import ExleafError
from .features import branches
from .identify import _Problem
from .noise import monotone_path, noise_std


def loop_start(displacement) -> tuple[np.ndarray, int, int]:
    """``(path, i0, d_before)``: the record's monotone displacement path, the index of its first
    turning point (where the identification's residual starts) and the branch direction before it.

    Raises
    ------
    ExleafError
        A record with fewer than two turning points.
    """
    x = np.asarray(displacement, dtype=float)
    span = float(np.ptp(x))
    path, _ = monotone_path(x, tol=6.0 * noise_std(x))
    tps = turning_indices(path, tol=max(8.0 * noise_std(x), 0.05 * span))
    if tps.size < 2:
        raise ExleafError(f"record has no loop: found {tps.size} turning point(s), need at least 2")
    found = branches(path, tps)
    return path, int(found[1].start), found[0].direction


def record_problem(coords, displacement, force, layout) -> _Problem:
    """The identification's residual of a record in the coordinates ``coords``.

    Parameters
    ----------
    coords : Coordinates
    displacement, force : array_like
        The record: seat displacement [m] and force [N], compression negative, equal length.
    layout : Layout
    """
    x = np.asarray(displacement, dtype=float)
    F = np.asarray(force, dtype=float)
    if x.shape != F.shape or x.ndim != 1:
        raise ExleafError("displacement and force must be 1-D and of equal length")
    path, i0, d_before = loop_start(x)
    return _Problem(coords, path, F, i0, d_before, layout)


def refit(problem: _Problem, z0) -> np.ndarray:
    """``z = [θ, δ]`` minimising the record's residual from ``z0`` (bounded, trust-region
    reflective, steps scaled by the Jacobian's columns)."""
    z0 = np.clip(np.asarray(z0, dtype=float), problem.lower, problem.upper)
    return least_squares(problem.residual, z0, bounds=(problem.lower, problem.upper), method="trf", x_scale="jac").x


def record_deviations(others, theta) -> np.ndarray:
    """The deviations ``θ_j − θ̂`` of the other records' solutions from the nominal ``theta``
    (each fitted from it; one row per record, ``(m, p)``)."""
    theta = np.asarray(theta, dtype=float)
    rows = [refit(o, np.append(theta, 0.0))[:-1] - theta for o in others]
    return np.array(rows).reshape(len(rows), theta.size)


def between_records(deviations) -> np.ndarray:
    """``C_b = Dᵀ D / m`` of the ``(m, p)`` deviations (module docstring); zeros for ``m = 0``."""
    d = np.asarray(deviations, dtype=float)
    return d.T @ d / d.shape[0] if d.shape[0] else np.zeros((d.shape[1], d.shape[1]))


__all__ = ["between_records", "loop_start", "record_deviations", "record_problem", "refit"]
