"""The hanger split: the front hanger's share of the vertical seat force of a clamped seat.

:func:`fit_vertical_share` fits the share to records with hanger forces;
:func:`read_vertical_share` reads it where a description's ``beam`` block gives it (a number or a
hanger-split file).  :class:`exleaf.geometry.hanger.HangerGeometry` takes it as
``vertical_share``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ExleafError
from ..validate import check_keys, read_json_object


def fit_vertical_share(force, front_vertical, rear_vertical) -> tuple[float, float]:
    """The front hanger's share of the vertical seat force that fits measured hanger forces.

    Every split of a clamped seat gives ``front = share·V`` and ``rear = (1 − share)·V`` with
    ``V = −force`` (the vertical hanger forces carry the seat force whatever their inclination),
    so the least-squares share has a closed form.

    Parameters
    ----------
    force : array_like
        Seat force [N], compression negative.
    front_vertical, rear_vertical : array_like
        Measured vertical forces of the hangers [N] (positive carrying the spring).

    Returns
    -------
    share : float
    misfit : float
        NRMSE of the two fitted vertical forces (rms error / range of each, the larger).
    """
    V = -np.asarray(force, dtype=float)
    f, r = np.asarray(front_vertical, dtype=float), np.asarray(rear_vertical, dtype=float)
    if V.shape != f.shape or V.shape != r.shape or V.size < 2:
        raise ExleafError("fit_vertical_share needs seat and hanger force records of one length (>= 2 samples)")
    # front − share·V and rear − (1 − share)·V: residual [f, r − V] − share·[V, −V]
    share = float((np.dot(f, V) - np.dot(r - V, V)) / (2.0 * np.dot(V, V)))
    misfit = max(float(np.sqrt(np.mean((f - share * V) ** 2)) / np.ptp(f)), float(np.sqrt(np.mean((r - (1.0 - share) * V) ** 2)) / np.ptp(r)))
    return share, misfit


def read_vertical_share(value, base: Path):
    """A beam block's ``vertical_share``: a number, or a hanger-split file (relative to ``base``)
    holding ``{"vertical_share": ..., "source": ...}`` (as
    :func:`exleaf.experiments.vehicle_springs.spring_files` makes them)."""
    if value is None or not isinstance(value, str):
        return value
    d = read_json_object(Path(base) / value, "hanger split file")
    check_keys(d, {"name", "vertical_share", "fit_nrmse", "source"}, "hanger split file")
    if "vertical_share" not in d:
        raise ExleafError(f"hanger split file {value} has no 'vertical_share'")
    return d["vertical_share"]
