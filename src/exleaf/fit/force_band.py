"""The force band that encloses a network's training samples (:class:`~exleaf.laws.network.ForceBand`).

Fitted without a linear-algebra library (:func:`exact_polyfit`), so the same samples give the
same band on every machine whatever its BLAS kernels.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ExleafError
from ..laws.network import ForceBand


def exact_polyfit(x, y, degree: int) -> np.ndarray:
    """Least-squares polynomial coefficients (highest power first, as :func:`numpy.polyfit`),
    from the normal equations in ``x / max|x|`` summed with :func:`math.fsum` and solved by
    elimination with partial pivoting: no linear-algebra library, so the same samples give
    the same bits whatever the machine's kernels."""
    scale = float(np.max(np.abs(x))) or 1.0
    u = np.asarray(x, dtype=float) / scale
    powers = [u**j for j in range(2 * degree + 1)]
    n = degree + 1
    A = [[math.fsum(powers[i + j]) for j in range(n)] + [math.fsum(powers[i] * y)] for i in range(n)]
    for col in range(n):
        pivot = max(range(col, n), key=lambda r: abs(A[r][col]))
        A[col], A[pivot] = A[pivot], A[col]
        for r in range(col + 1, n):
            f = A[r][col] / A[col][col]
            A[r] = [a - f * b for a, b in zip(A[r], A[col])]
    c = [0.0] * n
    for i in range(n - 1, -1, -1):
        c[i] = (A[i][n] - math.fsum(A[i][j] * c[j] for j in range(i + 1, n))) / A[i][i]
    return np.array([c[j] / scale**j for j in range(n - 1, -1, -1)])


def enclosing_band(records, degree: int = 2) -> ForceBand:
    """The band between two polynomials in ``x`` that holds every sample of the records.

    A polynomial of ``degree`` is fitted to all samples; the samples above it (the branch
    nearer the origin in the third quadrant) and below it get a polynomial each, which is
    then shifted until no sample lies outside.  Where the loop is wider than elsewhere the
    band is loose, never tight: it bounds the force, it does not model it.

    Parameters
    ----------
    records : sequence of Record
    degree : int
        Polynomial degree of both bounds (2: room for progressive envelopes).

    Returns
    -------
    ForceBand
    """
    x = np.concatenate([r.displacement for r in records])
    F = np.concatenate([r.force for r in records])
    if x.size <= 2 * (degree + 1):
        raise ExleafError(f"a force band of degree {degree} needs more than {2 * (degree + 1)} samples")
    middle = exact_polyfit(x, F, degree)
    above = F >= np.polyval(middle, x)
    bounds = []
    for side, pick in ((-1, ~above), (1, above)):
        c = exact_polyfit(x[pick], F[pick], degree) if pick.sum() > degree else middle.copy()
        gap = F - np.polyval(c, x)
        c[-1] += gap.max() if side > 0 else gap.min()
        bounds.append(c)
    return ForceBand(*bounds)
