"""The inputs of the network laws computed from records (the training side), and their checks.

The smoothed velocity of ``nn-velocity``, the turning points of ``nn-rate-independent`` and
the loading flags of ``nn-recurrent`` (:mod:`exleaf.laws.network`); the laws reproduce them step
by step with the numba kernels here.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..errors import ExleafError
from .base import check_history


def smoothed_velocity(x, t, window: int = 4) -> np.ndarray:
    """Causal velocity input [m/s]: trailing ``window``-point average of backward differences.

    The record is taken to start at rest (the raw velocity before the first sample is zero),
    exactly as :class:`VelocityNetwork` starts from its initial state.

    Parameters
    ----------
    x : array_like
        Displacement [m].
    t : array_like
        Time [s], strictly increasing.
    window : int
        Number of backward differences averaged (4: the seed's §5.1.1; 1: none).

    Returns
    -------
    numpy.ndarray
    """
    x, t = check_history(x, t)
    window = check_window(window)
    raw = np.zeros_like(x)
    raw[1:] = np.diff(x) / np.diff(t)
    v = raw.copy()
    for k in range(1, min(window, x.size)):  # same summation order as the step-by-step law
        v[k:] += raw[:-k]
    return v / window


def turning_point_inputs(x, F, reversal_tolerance: float = 0.0):
    """Last turning point before each sample, from a measured record (teacher forcing).

    The same rule as :class:`TurningPointNetwork`, with the measured force in place of the
    network's own.

    Parameters
    ----------
    x : array_like
        Displacement [m].
    F : array_like
        Measured force [N].
    reversal_tolerance : float
        Back-motion [m] from the branch extreme that counts as a reversal.

    Returns
    -------
    x_tp, F_tp : numpy.ndarray
        Turning point displacement [m] and force [N] in effect at each sample.
    """
    x = np.ascontiguousarray(x, dtype=float)
    F = np.ascontiguousarray(F, dtype=float)
    if x.shape != F.shape:
        raise ExleafError("displacement and force histories differ in length")
    tol = check_tolerance(reversal_tolerance)
    return _turning_points(x, F, tol)


@njit(cache=True)
def _turning_points(x, F, tol):
    n = x.size
    x_tp = np.empty(n)
    F_tp = np.empty(n)
    s = np.empty(5)
    s[0] = x[0]
    s[1] = 0.0
    s[2] = 0.0
    s[3] = 0.0
    s[4] = 1.0 if x[0] > 0.0 else -1.0
    for i in range(n):
        xe, Fe, xt, Ft, d = s[0], s[1], s[2], s[3], s[4]
        xt, Ft, d, ahead = tp_update(x[i], xe, Fe, xt, Ft, d, tol)
        x_tp[i] = xt
        F_tp[i] = Ft
        if ahead:
            xe, Fe = x[i], F[i]
        s[0], s[1], s[2], s[3], s[4] = xe, Fe, xt, Ft, d
    return x_tp, F_tp


@njit(cache=True, inline="always")
def tp_update(x, x_ext, F_ext, x_tp, F_tp, d, tol):
    """Reversal rule: returns ``(x_tp, F_tp, d, ahead)``; ``ahead`` if ``x`` is the new extreme."""
    if d * (x - x_ext) < -tol:
        return x_ext, F_ext, -d, True
    return x_tp, F_tp, d, d * (x - x_ext) >= 0.0


def recurrent_inputs(x, F, k0: float):
    """Inputs and branch of the recurrent pair along a measured record (teacher forcing).

    Returns
    -------
    U : numpy.ndarray
        ``n x 3``: ``x_n`` [m], ``|x_n - x_{n-1}|`` [m], measured ``F_{n-1}`` [N]
        (``k0·x_0`` before the first sample).
    loading : numpy.ndarray of bool
        Branch of each sample.
    """
    x = np.ascontiguousarray(x, dtype=float)
    F = np.ascontiguousarray(F, dtype=float)
    x_prev = np.concatenate([[x[0]], x[:-1]])
    F_prev = np.concatenate([[k0 * x[0]], F[:-1]])
    loading = _loading_flags(x, x_prev)
    return np.column_stack([x, np.abs(x - x_prev), F_prev]), loading


@njit(cache=True)
def _loading_flags(x, x_prev):
    out = np.empty(x.size, dtype=np.bool_)
    flag = True
    for i in range(x.size):
        flag = is_loading(x[i], x_prev[i], flag)
        out[i] = flag
    return out


@njit(cache=True, inline="always")
def is_loading(x, x_prev, previous):
    dx = x - x_prev
    if dx == 0.0:
        return previous
    return dx * (x + x_prev) > 0.0  # |x| grows


def check_window(window) -> int:
    if isinstance(window, bool) or int(window) != window or int(window) < 1:
        raise ExleafError(f"velocity window must be a positive integer, got {window!r}")
    return int(window)


def check_tolerance(tol) -> float:
    tol = float(tol)
    if not np.isfinite(tol) or tol < 0:
        raise ExleafError(f"reversal tolerance must be a non-negative length in m, got {tol}")
    return tol
