"""Branches of a record and the loop features the seed picks by hand (§2.3.2, §3.1).

- Branches: the record between consecutive turning points; a branch moves away from the
  origin (loading) or towards it (unloading).  Only *major* branches (travel at least half
  the largest) give features, so minor loops inside the band do no harm.
- ``k_L``, ``k_UL``: least-squares lines through the origin on the far half of the major
  loading and unloading branches (the layered beam; seed Fig. 3.20's points 7–11 and 1–6).
- ``k``: slope of the line through the turning point fitted to the first part of each major
  branch (the solid beam; seed: the line through points 6 and 11), median over branches.
- ``f_y`` (elastic-nonlinear): on each major branch, the first sample that leaves the solid
  line through the turning point by more than the noise; ``f_y = F_y / F_tp`` when
  unloading, ``F_tp / F_y`` when loading (Eq. 3.4), median over branches.

On a record logged at a few samples per reversal a feature may have too few samples; then it
gets a stated guess, and the least-squares refinement (:mod:`exleaf.fit.identify`) decides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ExleafError


@dataclass(frozen=True)
class Branch:
    """The record from one turning point to the next.

    Attributes
    ----------
    start, stop : int
        Index of the turning point the branch leaves, and of its last sample.
    direction : float
        +1 if the displacement increases along the branch, else -1.
    loading : bool
        True if the branch moves away from the origin (``|F|`` grows).
    travel : float
        Displacement travelled [m].
    """

    start: int
    stop: int
    direction: float
    loading: bool
    travel: float


def branches(x, turning) -> list[Branch]:
    """The branches of ``x`` [m] between the turning-point indices ``turning`` (and the ends)."""
    anchors = [0] + [int(i) for i in turning] + [x.size - 1]
    out = []
    for a, b in zip(anchors[:-1], anchors[1:]):
        if b - a < 2:
            continue
        d = 1.0 if x[b] > x[a] else -1.0
        loading = d * x[a] > 0 or (x[a] == 0 and d * x[b] > 0)
        out.append(Branch(a, b, d, bool(loading), float(abs(x[b] - x[a]))))
    return out


def _fit_through_origin(x, F) -> float:
    return float(np.dot(x, F) / np.dot(x, x))


def _envelope_slope(x, F, bs) -> float:
    xs, fs = [], []
    for b in bs:
        s = np.abs(x[b.start : b.stop + 1] - x[b.start])
        far = s >= 0.5 * b.travel
        xs.append(x[b.start : b.stop + 1][far])
        fs.append(F[b.start : b.stop + 1][far])
    return _fit_through_origin(np.concatenate(xs), np.concatenate(fs))


def _solid_slopes(x, F, major, sigma_F) -> list[float]:
    F_range = float(np.ptp(F))
    slopes = []
    for b in major:
        xb = x[b.start : b.stop + 1] - x[b.start]
        fb = F[b.start : b.stop + 1] - F[b.start]
        s = np.abs(xb)
        # smallest window that rises clearly above the force noise, at least 3 % of the travel
        for frac in (0.03, 0.05, 0.08, 0.12):
            m = (s > 0) & (s <= frac * b.travel)
            if m.sum() >= 3 and np.max(np.abs(fb[m])) >= max(10 * sigma_F, 0.02 * F_range):
                slopes.append(_fit_through_origin(xb[m], fb[m]))
                break
    return slopes


def _yield_fractions(x, F, major, k, sigma_F) -> list[float]:
    fys = []
    thr = max(4 * sigma_F, 0.01 * float(np.ptp(F)))
    for b in major:
        xb = x[b.start : b.stop + 1]
        fb = F[b.start : b.stop + 1]
        solid = fb[0] + k * (xb - xb[0])
        off = np.nonzero(np.abs(fb - solid) > thr)[0]
        if off.size == 0 or fb[0] == 0:
            continue
        F_y = solid[off[0]]
        ratio = F_y / fb[0] if not b.loading else fb[0] / F_y
        if 0 < ratio < 1:
            fys.append(ratio)
    return fys


def initial_estimates(x, F, all_branches, sigma_F, model, notes):
    """Loop features of a record (the module docstring).

    Parameters
    ----------
    x, F : numpy.ndarray
        Noise-free displacement path [m] and measured force [N].
    all_branches : list of Branch
        From :func:`branches`; the first (before the first turning point) is not used.
    sigma_F : float
        Force noise [N].
    model : str
        EPLS formulation.
    notes : list of str
        Receives a line for every guess made.

    Returns
    -------
    estimates : dict
        ``k``, ``k_L``, ``k_UL`` [N/m] (and ``yield_fraction``).
    methods : dict
        How each estimate was found.
    n_major : int
        Number of major branches.
    """
    later = all_branches[1:]
    major = [b for b in later if b.travel >= 0.5 * max(br.travel for br in later)]
    loading = [b for b in major if b.loading]
    unloading = [b for b in major if not b.loading]
    if not loading or not unloading:
        raise ExleafError("record has no complete loop: it needs a major loading and a major unloading branch after the first turning point")
    est = {"k_L": _envelope_slope(x, F, loading), "k_UL": _envelope_slope(x, F, unloading)}
    methods = {
        "k_L": f"line through origin, far half of {len(loading)} loading branch(es)",
        "k_UL": f"line through origin, far half of {len(unloading)} unloading branch(es)",
    }
    slopes = _solid_slopes(x, F, major, sigma_F)
    if slopes:
        est["k"] = float(np.median(slopes))
        methods["k"] = f"line through the turning point, first part of {len(slopes)} major branch(es)"
    else:
        est["k"] = 2.0 * est["k_L"]
        methods["k"] = "no clear solid-beam segment: guessed as 2 k_L"
        notes.append("no solid-beam segment stood above the noise; k started from 2 k_L")
    if model == "elastic-nonlinear":
        fys = _yield_fractions(x, F, major, est["k"], sigma_F)
        if fys:
            est["yield_fraction"] = float(np.median(fys))
            methods["yield_fraction"] = f"departure from the solid line, median of {len(fys)} branch(es) (Eq. 3.4)"
        else:
            est["yield_fraction"] = 0.9
            methods["yield_fraction"] = "no departure point found: started from 0.9"
            notes.append("no frictional yield point found; yield fraction started from 0.9")
    return est, methods, len(major)
