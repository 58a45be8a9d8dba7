"""Parameter covariance of a least-squares fit whose residual is autocorrelated (HAC).

The white-noise covariance ``s²·(JᵀJ)⁺`` (:func:`exleaf.fit.covariance.covariance_from_jacobian`)
holds when the residual ``r`` [N] is independent from sample to sample.  A law's residual on a
record is mostly its lack of fit, which is smooth along the record: neighbouring samples err
alike, so the record holds fewer independent pieces of evidence than samples, and the white
covariance is too narrow.  The heteroskedasticity-and-autocorrelation-consistent (HAC)
covariance of Newey and West (1987) keeps the sandwich form

``cov(θ) = n/(n − p) · (JᵀJ)⁺ · S · (JᵀJ)⁺``,  ``S = Σ_{|ℓ|≤L} w_ℓ Σ_t g_t g_{t−ℓ}ᵀ``,  ``g_t = J_t r_t``

with the Bartlett weights ``w_ℓ = 1 − |ℓ|/(L + 1)`` (which keep ``S`` positive semi-definite)
and ``n/(n − p)`` the same degrees-of-freedom correction as the white one, to which it reduces
for ``L = 0`` and a residual of constant variance.  ``S`` is
:func:`statsmodels.stats.sandwich_covariance.S_hac_simple`.

The bandwidth ``L`` [samples] is Andrews' (1991) plug-in rule for the Bartlett kernel with an
AR(1) model of the residual: ``L = 1.1447·(α·n)^(1/3)``, ``α = 4ρ²/(1 − ρ²)²`` with ``ρ`` the
residual's lag-one autocorrelation (at most ``n − 1``).  It grows with the residual's memory,
where the fixed Newey–West rule ``4·(n/100)^(2/9)`` does not look at the residual at all.

The estimator is consistent for a stationary, weakly dependent residual on a long record.  A
lack of fit that repeats with the record's cycles is neither, and on a record of a few cycles
the scores ``g_t`` sum to zero at the solution, so a bandwidth near ``n`` drives ``S`` to
zero: the HAC covariance is the within-record part of the uncertainty only
(:mod:`exleaf.fit.record_spread` has the record-to-record part).
"""

from __future__ import annotations

import math

import numpy as np
from statsmodels.stats.sandwich_covariance import S_hac_simple, weights_bartlett

#: relative singular value below which a direction of θ counts as not determined by the record
RANK_TOLERANCE = 1e-10


def normal_inverse(jac, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """``(scale·(JᵀJ)⁺, lost)``: the pseudo-inverse of the normal matrix and, per coordinate, whether
    it takes part in a direction the record does not determine (singular value of ``J`` below
    :data:`RANK_TOLERANCE` of the largest).  Shared by the white and the HAC covariance.

    Parameters
    ----------
    jac : numpy.ndarray
        Jacobian of the residual, shape ``(n, p)``.
    scale : float
        Factor of the pseudo-inverse (the white covariance's ``s²``), applied before the last
        product.
    """
    jac = np.asarray(jac, dtype=float)
    p = jac.shape[1]
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    keep = sv > sv.max() * RANK_TOLERANCE if sv.size and sv.max() > 0 else np.zeros(sv.size, bool)
    v = vt[keep].T
    lost = np.any(np.abs(vt[~keep]) > 1e-9, axis=0) if np.any(~keep) else np.zeros(p, bool)
    return scale * (v / sv[keep] ** 2) @ v.T, lost


def undetermined(cov: np.ndarray, lost: np.ndarray) -> np.ndarray:
    """``cov`` with the rows and columns of the ``lost`` coordinates set to ``inf`` (in place)."""
    cov[lost, :] = math.inf
    cov[:, lost] = math.inf
    return cov


def andrews_bandwidth(residual) -> int:
    """Andrews' AR(1) plug-in bandwidth of the Bartlett kernel [samples] (module docstring).

    Parameters
    ----------
    residual : array_like
        The residual in sample order, shape ``(n,)``.

    Returns
    -------
    int
        ``floor(1.1447·(α·n)^(1/3))``, between 0 and ``n − 1``; 0 for a residual without
        lag-one autocorrelation or with fewer than three samples.
    """
    r = np.asarray(residual, dtype=float)
    n = r.size
    if n < 3 or not np.any(r != r[0]):
        return 0
    c = r - r.mean()
    rho = float(np.dot(c[1:], c[:-1]) / np.dot(c, c))
    rho = min(max(rho, -0.999), 0.999)
    alpha = 4.0 * rho**2 / (1.0 - rho**2) ** 2
    return int(min(math.floor(1.1447 * (alpha * n) ** (1.0 / 3.0)), n - 1))


def hac_covariance(jac, residual, lags: int | None = None) -> np.ndarray:
    """Newey–West (Bartlett) sandwich covariance of a least-squares solution (module docstring).

    Parameters
    ----------
    jac : numpy.ndarray
        Jacobian of the residual, shape ``(n, p)`` [residual unit per unit of θ].
    residual : numpy.ndarray
        Residual at the solution, shape ``(n,)``, in sample order.
    lags : int, optional
        Bandwidth ``L`` [samples]; default :func:`andrews_bandwidth` of the residual.

    Returns
    -------
    numpy.ndarray
        ``(p, p)`` covariance of θ; a direction the record does not determine (singular value
        below :data:`RANK_TOLERANCE` of the largest) makes the rows and columns of the
        coordinates it involves ``inf``, as the white covariance does.
    """
    jac = np.asarray(jac, dtype=float)
    r = np.asarray(residual, dtype=float)
    n, p = jac.shape
    if r.shape != (n,):
        raise ValueError(f"residual of shape {r.shape} for a Jacobian of {n} rows")
    L = andrews_bandwidth(r) if lags is None else int(lags)
    if not 0 <= L < max(n, 1):
        raise ValueError(f"bandwidth must lie in [0, {n - 1}], got {lags!r}")
    bread, lost = normal_inverse(jac)
    meat = S_hac_simple(jac * r[:, None], nlags=L, weights_func=weights_bartlett)
    cov = n / max(n - p, 1) * bread @ meat @ bread
    return undetermined(0.5 * (cov + cov.T), lost)


__all__ = ["RANK_TOLERANCE", "andrews_bandwidth", "hac_covariance", "normal_inverse", "undetermined"]
