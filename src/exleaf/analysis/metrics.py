"""Error and energy metrics for force histories.

All functions take the reference (measured) force first and the prediction second, both in
newtons, sampled at the same instants.  Dimensionless results are fractions (0.03 is 3 %).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import ExleafError


def _pair(F_ref, F_pred):
    F_ref = np.asarray(F_ref, dtype=float)
    F_pred = np.asarray(F_pred, dtype=float)
    if F_ref.shape != F_pred.shape or F_ref.ndim != 1 or F_ref.size < 2:
        raise ExleafError("metrics need two 1-D force histories of the same length (>= 2 samples)")
    return F_ref, F_pred


def force_range(F) -> float:
    """``max(F) - min(F)`` [N]."""
    F = np.asarray(F, dtype=float)
    return float(F.max() - F.min())


def nrmse(F_ref, F_pred) -> float:
    """Root-mean-square error divided by the reference's force range (dimensionless)."""
    F_ref, F_pred = _pair(F_ref, F_pred)
    r = force_range(F_ref)
    if r <= 0:
        raise ExleafError("reference force is constant: NRMSE undefined")
    return float(np.sqrt(np.mean((F_pred - F_ref) ** 2)) / r)


def max_error(F_ref, F_pred) -> float:
    """Largest absolute error divided by the reference's force range (dimensionless)."""
    F_ref, F_pred = _pair(F_ref, F_pred)
    return float(np.max(np.abs(F_pred - F_ref)) / force_range(F_ref))


def turning_indices(x, tol: float = 0.0) -> np.ndarray:
    """Indices where the displacement reverses, ignoring wiggles smaller than ``tol`` [m].

    A zig-zag filter: a reversal is confirmed once the path has come back from its running
    extreme by more than ``tol``; the turning point is the extreme itself.

    Parameters
    ----------
    x : array_like
        Displacement history [m].
    tol : float
        Reversal threshold [m]; 0 keeps every strict reversal.

    Returns
    -------
    numpy.ndarray
        Sorted sample indices of the turning points (the first and last samples excluded).
    """
    return _turning(np.ascontiguousarray(x, dtype=float), float(tol)).astype(int)


@njit(cache=True)
def _turning(x, tol):
    """The zig-zag filter of :func:`turning_indices`, compiled (a long record has 10⁵–10⁶ samples)."""
    idx = np.empty(x.size, dtype=np.int64)
    n = 0
    direction, hi, lo, ext = 0, 0, 0, 0
    for i in range(1, x.size):
        if direction == 0:
            hi = i if x[i] > x[hi] else hi
            lo = i if x[i] < x[lo] else lo
            if x[i] - x[lo] > tol:
                direction, ext = 1, i
            elif x[hi] - x[i] > tol:
                direction, ext = -1, i
        elif direction > 0:
            if x[i] > x[ext]:
                ext = i
            elif x[ext] - x[i] > tol:
                idx[n] = ext
                n += 1
                direction, ext = -1, i
        else:
            if x[i] < x[ext]:
                ext = i
            elif x[i] - x[ext] > tol:
                idx[n] = ext
                n += 1
                direction, ext = 1, i
    return idx[:n]


def peak_error(F_ref, F_pred, x) -> float:
    """Largest force error at the displacement turning points, divided by the force range.

    The seed notes the deviation "at the point at which the loading direction is changed"
    (§2.4.1); this metric measures exactly there.  Falls back to :func:`max_error` if the
    path has no turning point.
    """
    F_ref, F_pred = _pair(F_ref, F_pred)
    idx = turning_indices(x, tol=0.01 * float(np.ptp(x)))
    if idx.size == 0:
        return max_error(F_ref, F_pred)
    return float(np.max(np.abs(F_pred[idx] - F_ref[idx])) / force_range(F_ref))


def work(x, F) -> float:
    """Work done on the spring, ``∫ F dx`` [J], trapezoidal rule.

    With the convention that force and displacement share a sign (``F = k·x``), this is the
    energy the actuator puts into the spring; over a closed cycle it is the energy dissipated.
    """
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    return float(np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(x)))


def loop_area(x, F) -> float:
    """Area enclosed by a closed polygon ``(x, F)`` [J] (shoelace formula, signed).

    Counter-clockwise in the (x, F) plane is positive.  For a closed cycle this equals
    :func:`work` up to the sign convention; it is computed independently, as a check.
    """
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    return float(0.5 * np.sum(x * np.roll(F, -1) - np.roll(x, -1) * F))


def cycle_bounds(x) -> list[tuple[int, int]]:
    """Complete displacement cycles: from one minimum turning point to the next.

    Returns
    -------
    list of (start, stop) index pairs, inclusive of both ends.
    """
    x = np.asarray(x, dtype=float)
    idx = turning_indices(x, tol=0.01 * float(np.ptp(x)))
    minima = [i for i in idx if (i > 0 and x[i] <= x[i - 1])]
    return list(zip(minima[:-1], minima[1:]))


def dissipated_energy_per_cycle(x, F) -> float:
    """Mean energy dissipated per complete cycle [J], ``∮ F dx`` averaged over cycles.

    Returns NaN if the path has no complete cycle.
    """
    bounds = cycle_bounds(x)
    if not bounds:
        return float("nan")
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    return float(np.mean([work(x[a : b + 1], F[a : b + 1]) for a, b in bounds]))


def energy_error(F_ref, F_pred, x) -> float:
    """Relative error of the energy dissipated per cycle, ``(E_pred − E_ref) / E_ref``.

    Both energies come from the same displacement cycles of ``x`` (:func:`cycle_bounds`).
    NaN when the path has no complete cycle.
    """
    F_ref, F_pred = _pair(F_ref, F_pred)
    e_ref = dissipated_energy_per_cycle(x, F_ref)
    e_pred = dissipated_energy_per_cycle(x, F_pred)
    if not np.isfinite(e_ref) or e_ref == 0:
        return float("nan")
    return float((e_pred - e_ref) / abs(e_ref))


def relative_error_metric(F_ref, F_pred, floor_fraction: float = 0.1) -> float:
    """Mean relative error with a floored denominator, in the spirit of Kat & Els (2012).

    Kat and Els ("Validation metric based on relative error", Mathematical and Computer
    Modelling of Dynamical Systems 18(5), 2012) base a validation metric on the point-wise
    relative error and address its failure near zero crossings of periodic signals.  exleaf
    implements its own variant, not their exact formula::

        e_i = |F_pred,i − F_ref,i| / max(|F_ref,i|, floor_fraction · max|F_ref|)
        metric = mean(e_i)

    The floor keeps the denominator away from zero where the reference crosses zero (a free
    spring, rebound), while loaded samples are judged by their true relative error.

    Parameters
    ----------
    F_ref, F_pred : array_like
        Reference and predicted force [N].
    floor_fraction : float
        Denominator floor as a fraction of the largest reference force magnitude.

    Returns
    -------
    float
        Mean relative error (dimensionless).
    """
    F_ref, F_pred = _pair(F_ref, F_pred)
    if not 0 < floor_fraction <= 1:
        raise ExleafError(f"floor_fraction must lie in (0, 1], got {floor_fraction}")
    floor = floor_fraction * float(np.max(np.abs(F_ref)))
    if floor == 0:
        raise ExleafError("reference force is zero everywhere: relative error undefined")
    den = np.maximum(np.abs(F_ref), floor)
    return float(np.mean(np.abs(F_pred - F_ref) / den))


def all_metrics(F_ref, F_pred, x) -> dict:
    """The standard metric set of exleaf's studies, as a dict of floats."""
    return {
        "nrmse": nrmse(F_ref, F_pred),
        "peak_error": peak_error(F_ref, F_pred, x),
        "max_error": max_error(F_ref, F_pred),
        "energy_error": energy_error(F_ref, F_pred, x),
        "relative_error": relative_error_metric(F_ref, F_pred),
        "transition_error": transition_error(F_ref, F_pred, x),
    }


def transition_mask(x, fraction: float = 0.3, tol_fraction: float = 0.02) -> np.ndarray:
    """Samples in the first ``fraction`` of each branch's travel after a turning point.

    This is where the solid-to-layered transition happens (seed Figs 3.14–3.17).
    """
    x = np.asarray(x, dtype=float)
    idx = turning_indices(x, tol=tol_fraction * float(np.ptp(x)))
    anchors = [0] + list(idx) + [x.size - 1]
    mask = np.zeros(x.size, dtype=bool)
    for a, b in zip(anchors[1:-1], anchors[2:]):
        travel = np.abs(x[a : b + 1] - x[a])
        mask[a : b + 1] |= travel <= fraction * travel.max()
    return mask


def transition_error(F_ref, F_pred, x, fraction: float = 0.3) -> float:
    """RMS force error over the transition samples (:func:`transition_mask`) / force range."""
    F_ref, F_pred = _pair(F_ref, F_pred)
    m = transition_mask(x, fraction)
    if not m.any():
        return float("nan")
    return float(np.sqrt(np.mean((F_pred[m] - F_ref[m]) ** 2)) / force_range(F_ref))
