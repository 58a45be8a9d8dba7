"""Calibration of a layout law from records at two or more layouts (the ``calibrated`` kind).

Kept apart from :mod:`exleaf.geometry.layout_law` because it runs the EPLS law, whose parameters
(:mod:`exleaf.params`) hold a layout law: importing EPLS there would close a cycle.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from ..analysis.metrics import nrmse
from ..errors import ExleafError
from ..geometry.layout import Layout
from ..geometry.layout_law import LayoutLaw, layout_of
from ..laws.epls import EPLS


def calibrate_layout_law(records, layouts, params, clamp_length: float | None = None, leaf_half_lengths: tuple = ()) -> LayoutLaw:
    """The ``calibrated`` law: the ineffective length that best carries ``params`` to every record.

    Parameters
    ----------
    records : sequence of (x, F)
        Displacement [m] and force [N] histories, one per layout (DataFrames with columns
        ``displacement`` and ``force`` also do).
    layouts : sequence of Layout
        Layout of each record; at least two different ones.
    params : EPLSParams
        Parameters at their own layout (usually identified from one of the records).
    clamp_length : float, optional
        Clamp length [m], if known: the result then also reports the factor ``f``.
    leaf_half_lengths : sequence of float, optional
        Leaf half lengths [m] of a graduated spring, master first: the law then weights the
        sides by their leaf-graduation factor (see :mod:`exleaf.geometry.layout_law`) and the
        ineffective length stands for the clamp alone.

    Returns
    -------
    LayoutLaw
        ``kind="calibrated"``: the ineffective length that minimises the sum over the records
        of the squared NRMSE of EPLS carried by the effective-length law (bounded search from
        0 to the shortest span).
    """
    layouts = [layout_of(v) for v in layouts]
    records = [
        (
            np.asarray(r["displacement"] if hasattr(r, "columns") else r[0], dtype=float),
            np.asarray(r["force"] if hasattr(r, "columns") else r[1], dtype=float),
        )
        for r in records
    ]
    if len(records) != len(layouts):
        raise ExleafError(f"calibration needs one layout per record: {len(records)} records, {len(layouts)} layouts")
    if len(set(layouts)) < 2:
        raise ExleafError(f"calibration of a layout law needs records at two or more different layouts, got {len(set(layouts))}")
    shortest = min(min(lay.a, lay.b) for lay in layouts + [params.layout])
    if clamp_length is not None:
        LayoutLaw("effective-length", clamp_length=clamp_length).check(Layout(shortest, shortest))

    def cost(inactive):
        law = LayoutLaw("calibrated", ineffective_length=inactive, leaf_half_lengths=leaf_half_lengths)
        total = 0.0
        for (x, F), lay in zip(records, layouts):
            carried = params.with_stiffness_ratio(law.scale(params.layout, lay), lay, "calibration")
            total += nrmse(F, EPLS(carried).simulate(x)) ** 2
        return total

    best = minimize_scalar(cost, bounds=(0.0, 1.9 * shortest), method="bounded", options={"xatol": 1e-6})
    names = ", ".join(f"{lay.a:g}/{lay.b:g} m" for lay in layouts)
    return LayoutLaw(
        "calibrated",
        clamp_length=clamp_length,
        ineffective_length=float(best.x),
        layouts=tuple(layouts),
        leaf_half_lengths=leaf_half_lengths,
        source=f"calibrated by exleaf from {len(records)} records at a/b = {names}",
    )
