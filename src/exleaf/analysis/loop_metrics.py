"""Loop measures of a rig record's last cycle: width, slopes, area, transition length.

Used by the leaf-stack tests and the rig study to check the "Must show" items of the rig.
Branches run between the turning points of :func:`exleaf.analysis.metrics.turning_indices`.
"""

from __future__ import annotations

import numpy as np

from .metrics import turning_indices


def last_cycle(x, F):
    """Loading (x decreasing) and unloading branches of the last full cycle.

    Returns
    -------
    (x_load, F_load, x_unload, F_unload), each branch ordered by increasing x.
    """
    x = np.asarray(x, dtype=float)
    F = np.asarray(F, dtype=float)
    tp = turning_indices(x)
    ends = np.concatenate([[0], tp, [len(x) - 1]])
    branches = [(ends[i], ends[i + 1]) for i in range(len(ends) - 1)]
    load = [b for b in branches if x[b[1]] < x[b[0]]][-1]
    unload = [b for b in branches if x[b[1]] > x[b[0]]][-1]
    xl, Fl = x[load[0] : load[1] + 1][::-1], F[load[0] : load[1] + 1][::-1]
    xu, Fu = x[unload[0] : unload[1] + 1], F[unload[0] : unload[1] + 1]
    return xl, Fl, xu, Fu


def loop_width(x, F, at=None) -> tuple:
    """Force width of the last loop at a displacement (default mid-stroke).

    Returns
    -------
    (width [N], mean force [N]): ``F_unload - F_load`` (positive for a proper loop, since
    loading is the more negative force) and the mean of both at that displacement.
    """
    xl, Fl, xu, Fu = last_cycle(x, F)
    if at is None:
        at = 0.5 * (np.min(x) + np.max(x))
    fl, fu = np.interp(at, xl, Fl), np.interp(at, xu, Fu)
    return float(fu - fl), float(0.5 * (fu + fl))


def loop_area(x, F) -> float:
    """Enclosed area of the last loop [J] (energy dissipated per cycle)."""
    xl, Fl, xu, Fu = last_cycle(x, F)
    grid = np.linspace(max(xl[0], xu[0]), min(xl[-1], xu[-1]), 400)
    return float(np.trapezoid(np.interp(grid, xu, Fu) - np.interp(grid, xl, Fl), grid))


def branch_slopes(x, F, solid_fraction: float = 0.01, layered=(0.3, 0.7)) -> dict:
    """Slopes of the last cycle's branches [N/m].

    ``solid_*``: secant over the first ``solid_fraction`` of the stroke after each reversal;
    ``layered_*``: line fit over the given fractions of the stroke of each branch.
    """
    xl, Fl, xu, Fu = last_cycle(x, F)
    stroke = np.max(x) - np.min(x)
    out = {}
    for name, xb, Fb, start in (("unload", xu, Fu, 0), ("load", xl, Fl, -1)):
        x0, F0 = xb[start], Fb[start]
        x1 = x0 + solid_fraction * stroke if start == 0 else x0 - solid_fraction * stroke
        out[f"solid_{name}"] = float((np.interp(x1, xb, Fb) - F0) / (x1 - x0))
        lo, hi = np.min(xb) + layered[0] * stroke, np.min(xb) + layered[1] * stroke
        m = (xb >= lo) & (xb <= hi)
        out[f"layered_{name}"] = float(np.polyfit(xb[m], Fb[m], 1)[0])
    return out


def secant_stiffness(x, F) -> float:
    """Mean slope of the last loop [N/m]: line fit through both branches."""
    xl, Fl, xu, Fu = last_cycle(x, F)
    return float(np.polyfit(np.concatenate([xl, xu]), np.concatenate([Fl, Fu]), 1)[0])


def transition_length(x, F, ratio: float = 1.5) -> dict:
    """Stroke fraction after each reversal until the branch's slope falls below ``ratio`` times
    its layered slope (the end of the solid-to-layered transition).

    Returns
    -------
    dict with ``unload`` and ``load`` fractions of the stroke.
    """
    xl, Fl, xu, Fu = last_cycle(x, F)
    stroke = np.max(x) - np.min(x)
    slopes = branch_slopes(x, F)
    out = {}
    for name, xb, Fb in (("unload", xu, Fu), ("load", xl[::-1], Fl[::-1])):
        k = np.diff(Fb) / np.diff(xb)
        below = np.nonzero(k < ratio * slopes[f"layered_{name}"])[0]
        out[name] = float(abs(xb[below[0]] - xb[0]) / stroke) if below.size else 1.0
    return out
