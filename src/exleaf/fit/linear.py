"""The linear spring-damper baseline fitted to a record: ``F = k·x + c·v``.

One fit for every caller (campaign identification, the suspension and vehicle studies), so a
linear baseline means the same thing everywhere.  The fit is non-negative least squares
(:func:`scipy.optimize.nnls`): the best ``k, c >= 0`` for the record.  A plain least-squares
fit with a negative damping clipped to zero afterwards keeps the stiffness that went with the
negative damping, which is no longer the best stiffness once ``c = 0``; with ``c > 0`` both
give the same numbers.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

from ..errors import ExleafError
from ..params import Layout, LinearParams


def fit_linear_spring_damper(t, x, F, layout: Layout | None = None, source: str = "") -> LinearParams:
    """Stiffness and viscous damping of ``F = k·x + c·v`` by least squares with ``k, c >= 0``.

    Parameters
    ----------
    t : array_like
        Sample times [s], strictly increasing.
    x : array_like
        Displacement [m], compression negative.
    F : array_like
        Force [N], compression negative.
    layout : Layout, optional
        Hanger layout of the record (default: :class:`LinearParams`' default layout).
    source : str
        Provenance for the parameters.

    Returns
    -------
    LinearParams
        ``k`` [N/m] and ``c`` [N·s/m]; the velocity ``v`` is the central difference of ``x``
        (:func:`numpy.gradient`).

    Raises
    ------
    ExleafError
        Arrays of different lengths, fewer than two samples, or no positive stiffness (a
        record in the wrong sign convention).
    """
    t, x, F = (np.asarray(a, dtype=float) for a in (t, x, F))
    if not (t.shape == x.shape == F.shape) or x.ndim != 1 or x.size < 2:
        raise ExleafError("a linear fit needs time, displacement and force of equal length (>= 2 samples)")
    v = np.gradient(x, t)
    (k, c), _ = nnls(np.column_stack([x, v]), F)
    if k <= 0:
        raise ExleafError("linear fit found no positive stiffness (record in compression-negative convention?)")
    kw = {} if layout is None else {"layout": layout}
    return LinearParams(k=float(k), c=float(c), source=source, **kw)
