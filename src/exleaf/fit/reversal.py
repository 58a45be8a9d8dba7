"""Identification of the Masing law's reversal curve (:mod:`exleaf.laws.masing`).

The band is given (the envelopes of an identified EPLS); what is fitted is the reversal curve
``R(u) = A·(1 − exp(−u/λ)) + A₂·(1 − exp(−u/λ₂)) + B·u`` shared by every branch (a fast and
a slow part, :mod:`exleaf.laws.masing`): bounded least squares on the force
of one or more records, each record's residual divided by its force range so a long record
does not outweigh a short one.  The records must hold reversals that show the curve's fast
part: a record sampled a few times per millimetre after a reversal, or small cycles (the outer
loop alone samples its reversals too coarsely to fix ``λ``).  ``B`` is kept no softer than the
band's steepest envelope over the records: with a softer ``B`` a branch whose exponential parts
are spent before it meets the envelope drifts along inside the band (a resumed old branch then
misses the stack by kilonewtons on study 05's random record).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from ..analysis.metrics import nrmse
from ..errors import ExleafError
from ..laws.epls import EPLS
from ..laws.masing import DEPTH, Masing, MasingParams
from ..params import EPLSParams


def identify_reversal(band: EPLSParams, records, source: str = "", depth: int = DEPTH):
    """Fit the reversal curve of a Masing law in the band of ``band`` to force records.

    Parameters
    ----------
    band : EPLSParams
        The EPLS whose envelopes bound the force.
    records : sequence of (displacement, force)
        Deflection [m] and force [N] arrays (compression negative), each starting at rest on
        the loading envelope (as a record loaded from the free spring does).
    source : str
        Text for the parameters' ``source``.
    depth : int
        Turning-point stack depth of the law.

    Returns
    -------
    params : MasingParams
    fit_nrmse : list of float
        The fitted law's force NRMSE on each record.
    """
    data = [(np.asarray(x, dtype=float), np.asarray(F, dtype=float)) for x, F in records]
    if not data or any(x.ndim != 1 or x.shape != F.shape or x.size < 3 for x, F in data):
        raise ExleafError("identify_reversal needs records of equal-length displacement and force arrays")
    span = max(float(np.ptp(x)) for x, _ in data)
    x_all = np.concatenate([x for x, _ in data])
    e1, e2 = EPLS(band).envelopes(x_all)
    gap = float(np.max(np.abs(e1 - e2)))
    slope = float(np.max(np.abs(e1)) / max(float(np.max(np.abs(x_all))), 1e-12))
    if span <= 0 or gap <= 0:
        raise ExleafError("the records do not move, or the band has no width there")
    # scaled unknowns: A / gap, lambda / span, A_2 / gap, lambda_2 / span, B / envelope slope
    scale = np.array([gap, span, gap, span, slope])

    def params_of(z, text=""):
        A, lam, A2, lam2, B = (float(v) for v in z * scale)
        return MasingParams(band, A, lam, B, depth, text, slow_force=A2, slow_length=lam2)

    def law(z):
        return Masing(params_of(z))

    def residual(z):
        m = law(z)
        return np.concatenate([(m.simulate(x) - F) / np.ptp(F) for x, F in data])

    # B no softer than the band's steepest envelope: a branch whose exponential parts are spent
    # still closes on the envelope ahead instead of drifting along inside the band.  The fast
    # part's length stays below the slow part's, so the two parts cannot swap.
    grid = np.linspace(float(np.min(x_all)), float(np.max(x_all)), 401)
    steepest = max(float(np.max(np.abs(np.gradient(e, grid)))) for e in EPLS(band).envelopes(grid))
    lower = np.array([0.0, 1e-4, 0.0, 0.02, steepest / slope])
    upper = np.array([1.0, 0.02, 10.0, 2.0, max(20.0, 2.0 * steepest / slope)])
    starts = [
        np.clip(z0, lower, upper)
        for z0 in (
            [0.05, 0.003, 0.0, 0.1, 2.5],
            [0.2, 0.003, 0.5, 0.1, 1.5],
            [0.2, 0.01, 1.0, 0.2, 1.0],
            [0.05, 0.003, 2.0, 0.2, 0.5],
            [0.5, 0.01, 0.5, 0.5, 1.5],
        )
    ]
    x_scale = np.array([0.1, 0.01, 0.5, 0.1, 1.0])
    best = min((least_squares(residual, z0, bounds=(lower, upper), x_scale=x_scale) for z0 in starts), key=lambda r: r.cost)
    # polished with tight tolerances, so the optimum does not depend on the kernel's rounding
    best = least_squares(residual, best.x, bounds=(lower, upper), x_scale=x_scale, ftol=1e-12, xtol=1e-12, gtol=1e-12)
    params = params_of(best.x, source)
    fitted = Masing(params)
    return params, [nrmse(F, fitted.simulate(x)) for x, F in data]
