r"""Sensor noise of a record, estimated so that signal cannot be mistaken for noise.

A record's displacement and force carry white sensor noise of standard deviation σ on top
of a signal.  The p-th difference of white noise has standard deviation
``σ·sqrt(C(2p, p))``; the p-th difference of a signal sampled at ``ω·Δt < π`` shrinks roughly
like ``(2·sin(ω·Δt/2))^p`` relative to that gain.  So the normalised robust spread of the
p-th difference,

    s_p = 1.4826·MAD(Δ^p y) / sqrt(C(2p, p)),

is about σ at every order where noise dominates, and larger where signal does; the
minimum over orders is an estimate that curvature inflates only when the record is so
coarse that even high orders still see it (:func:`noise_std`).  Second differences alone
(``s_2``) read a coarsely logged curve as noise: 0.73 mm on a noise-free record logged at
seven samples per reversal, where ``min_p s_p`` gives 0.02 µm by the 16th order.

A record logged at about three samples per reversal still carries signal up to the Nyquist
frequency, only weaker than at low frequencies: there the spread keeps falling with the order
up to the 16th (51 µm on a noise-free record) and beyond it (0.4 µm at the 48th, 0.02 µm at
the 96th).  So where the spread is still falling at the 16th order (:data:`LEVEL_OFF`) the
orders go on up to :data:`MAX_ORDER`, as far as the record is long enough for them (a third
of its samples); where noise dominates earlier, further orders would add only the scatter of
their minimum.  The roundoff of a difference, normalised like the noise, stays near the
machine precision times the signal at any order.

On a record coarser still (about two samples per reversal) the displacement alone cannot tell
signal from noise.  Then the fitted law bounds the noise from above
(:func:`bounded_by_residual`): whatever the law cannot explain is at most noise.
"""

from __future__ import annotations

from math import comb, sqrt

import numpy as np
from scipy.optimize import isotonic_regression

from ..analysis.metrics import turning_indices

#: highest difference order used by :func:`noise_std`
MAX_ORDER = 96

#: orders used on every record; the higher ones only where the spread is still falling here
BASE_ORDER = 16

#: "still falling": the spread at :data:`BASE_ORDER` below this fraction of four orders earlier
LEVEL_OFF = 0.7


#: samples per chunk, and chunks, of :func:`long_noise_std` on a long record
NOISE_CHUNK, NOISE_CHUNKS = 20_000, 4


def long_noise_std(y, chunk: int = NOISE_CHUNK, chunks: int = NOISE_CHUNKS) -> float:
    """:func:`noise_std` of a record, from ``chunks`` contiguous chunks of ``chunk`` samples
    spread over it (the median of their estimates) when it is longer than those together;
    the same as :func:`noise_std` on a shorter record.

    White noise is the same in every chunk, and the estimator's cost grows with the samples
    times the difference orders (96 orders of 600 000 samples: seconds per channel).
    """
    y = np.asarray(y, dtype=float)
    if y.size <= chunks * chunk:
        return noise_std(y)
    starts = np.linspace(0, y.size - chunk, chunks).astype(int)
    return float(np.median([noise_std(y[a : a + chunk]) for a in starts]))


def robust_std(r) -> float:
    """Standard deviation of Gaussian data from the median absolute deviation."""
    r = np.asarray(r, dtype=float)
    if r.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(r - np.median(r))))


def order_spreads(y, max_order: int = MAX_ORDER) -> np.ndarray:
    """``s_p`` for ``p`` from 1 to ``max_order`` (the module docstring), in the units of ``y``.

    Orders above a third of the samples, or leaving fewer than eight differences, are omitted
    (their few differences would scatter).
    """
    diff = np.asarray(y, dtype=float)
    out = []
    for p in range(1, min(max_order, diff.size // 3, diff.size - 8) + 1):
        diff = np.diff(diff)
        out.append(robust_std(diff) / sqrt(float(comb(2 * p, p))))
    return np.array(out)


def noise_std(y) -> float:
    """White-noise standard deviation of a sampled signal ``y``, ``min_p s_p`` (module docstring).

    Never smaller than the noise (up to sampling scatter of a few per cent); larger only on
    records so coarse that the signal still dominates the highest difference.

    Parameters
    ----------
    y : array_like
        Samples of one channel (displacement [m] or force [N]).

    Returns
    -------
    float
        Estimated noise standard deviation, in the units of ``y``; 0 for fewer than 10 samples.
    """
    s = order_spreads(y)
    if s.size >= BASE_ORDER and s[BASE_ORDER - 1] >= LEVEL_OFF * s[BASE_ORDER - 5]:
        s = s[:BASE_ORDER]  # levelled off: the noise is resolved
    return float(s[1:].min()) if s.size > 1 else 0.0


def bounded_by_residual(sigma, residual, gain: float = 1.0) -> float:
    """``min(sigma, robust_std(residual) / gain)``: the residual of a fitted law is at most noise.

    Parameters
    ----------
    sigma : float
        An estimate from the channel alone (:func:`noise_std`).
    residual : array_like
        Force residual of the fitted law [N].
    gain : float
        Force per unit of the channel's noise (1 for force; the smallest stiffness [N/m] the
        residual can see for displacement noise).
    """
    return float(min(sigma, robust_std(residual) / gain))


def monotone_path(x, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """The displacement made monotone between turning points: noise reversals removed.

    Turning points are the reversals larger than ``tol`` (:func:`exleaf.analysis.metrics.turning_indices`);
    between two of them the path is replaced by its least-squares monotone fit (isotonic
    regression).  A record that is already monotone between its reversals, as every noise-free
    record is, comes back unchanged: nothing is smoothed that the noise does not call for.

    Parameters
    ----------
    x : array_like
        Displacement [m].
    tol : float
        Smallest reversal kept [m] (a few noise standard deviations).

    Returns
    -------
    path : numpy.ndarray
        The monotone-between-reversals displacement [m].
    turning : numpy.ndarray
        Indices of its turning points.
    """
    x = np.asarray(x, dtype=float)
    tps = turning_indices(x, tol=tol)
    anchors = [0] + [int(i) for i in tps] + [x.size - 1]
    path = x.copy()
    for a, b in zip(anchors[:-1], anchors[1:]):
        if b - a < 2:
            continue
        increasing = x[b] >= x[a]
        fit = isotonic_regression(x[a : b + 1], increasing=increasing).x
        if a > 0:  # never step back past the turning point the branch leaves
            fit = np.maximum(fit, path[a]) if increasing else np.minimum(fit, path[a])
            fit[0] = path[a]
        path[a : b + 1] = fit
    return path, tps
