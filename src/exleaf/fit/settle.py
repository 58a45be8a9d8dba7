"""Settling rules of the identification (:mod:`exleaf.fit.identify`, step 5): a parameter the
record does not determine is held at the limit of the model its fit approached, if the record
supports that limit within one standard error, and the other parameters are refitted.

Left free, the least squares would stop anywhere in the flat valley of such a parameter,
wherever the rounding of the linear-algebra kernel took it.  Each rule writes what it did into
the report's ``settled`` (parameter name → the rule, with the rms force errors of both fits).
"""

from __future__ import annotations

import math

import numpy as np

from .coordinates import BOUND_MARGIN, SHORTEST_LENGTH, Coordinates
from .report import UNDETERMINED, standard_errors

#: the yield fraction a settled fit holds: no elastic branch
SETTLED_YIELD = 1.0


def _error_of(problem, z, name) -> float:
    return standard_errors(problem.reported, z, problem.jacobian(z), problem.residual(z))[name]


def _refit(problem, z, fixed, fixed_problem):
    """``(z_fixed, rms_free, rms_fixed, supported)``: the fit refitted in the coordinates ``fixed``
    from ``z``'s values, the rms force residuals [N] of both, and whether the fixed fit's sum of
    squared force residuals exceeds the free fit's by at most one residual variance ``s²`` (the
    free fit's sum over its degrees of freedom).  A prior's rows enter the refit, not this
    comparison: they are no data."""
    values = problem.coords.values(z[:-1])
    z_fixed = fixed_problem.solve(np.append(fixed.theta(values), z[-1]))
    ss_free, ss_fixed = (float(np.sum(p.residual(x) ** 2)) for p, x in ((problem, z), (fixed_problem, z_fixed)))
    n = problem.F.size
    s2 = ss_free / max(n - z.size, 1)
    return z_fixed, np.sqrt(ss_free / n), np.sqrt(ss_fixed / n), ss_fixed - ss_free <= s2


def _why(at_bound, se, value, bound):
    if at_bound:
        return f"at the {bound} bound of its coordinate"
    return f"not determined by the record (std error {'inf' if math.isinf(se) else f'{se:.2g}'} on {value:.3g})"


def settle_yield(problem, z, problem_of, settled):
    """The yield fraction's rule: one above 0.5 that the record does not determine (its standard
    error above :data:`~exleaf.fit.report.UNDETERMINED` of its value, or its coordinate at the
    upper bound) is set to :data:`SETTLED_YIELD` (no elastic branch).

    Parameters
    ----------
    problem : exleaf.fit.identify._Problem
        The free fit's problem (straight envelopes); ``z`` its solution.
    problem_of : callable
        Coordinates → the same problem in them.
    settled : dict
        The report's ``settled``; the rule is recorded under ``"yield_fraction"``.

    Returns
    -------
    tuple
        ``(problem, z)`` to go on with: the settled ones, or the given ones.
    """
    coords = problem.coords
    fy = float(coords.values(z[:-1])["yield_fraction"])
    se = _error_of(problem, z, "yield_fraction")
    at_upper = "yield_fraction" in coords.at_bound(z[:-1]) and fy > 0.5
    if (se <= UNDETERMINED * fy and not at_upper) or fy <= 0.5:
        return problem, z
    fixed = Coordinates(coords.model, coords.envelope, coords.transition, coords.knots, coords.span, SETTLED_YIELD, coords.fixed_length)
    fixed_problem = problem_of(fixed)
    z_fixed, rms_free, rms_fixed, supported = _refit(problem, z, fixed, fixed_problem)
    if not supported:
        return problem, z
    settled["yield_fraction"] = (
        f"{_why(at_upper, se, fy, 'upper')}: "
        f"set to {SETTLED_YIELD:g}, the limit the fit approached (no elastic branch), which fits within one "
        f"standard error, and the other parameters refitted; rms force error {rms_free:.4g} N "
        f"free, {rms_fixed:.4g} N settled"
    )
    return fixed_problem, z_fixed


def settle_transition(problem, z, problem_of, settled):
    """The transition length's rule: an exponential transition whose length the record does not
    determine (standard error above :data:`~exleaf.fit.report.UNDETERMINED` of its value, or its
    coordinate at the lower bound) is too short to see; it is set to its short end,
    :data:`~exleaf.fit.coordinates.SHORTEST_LENGTH` of the record's span, the lower bound of its
    coordinate: past the yield point the branch reaches the envelope within that length.

    Parameters and returns as :func:`settle_yield`; the rule is recorded under
    ``"transition_length"``.
    """
    coords = problem.coords
    if coords.transition != "exponential" or coords.fixed_length is not None or coords.model != "elastic-nonlinear":
        return problem, z
    length = float(coords.values(z[:-1])["transition_length"])
    se = _error_of(problem, z, "transition_length")
    i = coords.names.index("transition_length")
    at_lower = z[i] - coords.lower[i] < BOUND_MARGIN
    if se <= UNDETERMINED * length and not at_lower:
        return problem, z
    shortest = SHORTEST_LENGTH * coords.span
    fixed = Coordinates(coords.model, coords.envelope, coords.transition, coords.knots, coords.span, coords.fixed_yield, shortest)
    fixed_problem = problem_of(fixed)
    z_fixed, rms_free, rms_fixed, supported = _refit(problem, z, fixed, fixed_problem)
    if not supported:
        return problem, z
    settled["transition_length"] = (
        f"{_why(at_lower, se, length, 'lower')}: "
        f"set to {shortest:.3g} m, its short end ({SHORTEST_LENGTH:g} of the displacement span, the lower bound "
        f"of its coordinate), which fits within one standard error, and the other parameters refitted; "
        f"rms force error {rms_free:.4g} N free, {rms_fixed:.4g} N settled"
    )
    return fixed_problem, z_fixed
