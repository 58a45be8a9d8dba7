"""The EPLS band's envelopes as symbolic (C++) expressions, for the compiled connectors.

The seed's lines are one product; a curved envelope (:mod:`exleaf.envelope`) is a balanced
``IfThenElse`` tree over its knots, one comparison per level, exact (the same segment and
anchor as :func:`exleaf.envelope.curve_value`).  Used by the compiled EPLS connector
(:mod:`exleaf.exudyn.connector`) and the compiled Masing connector
(:mod:`exleaf.exudyn.masing_connector`), whose band is an EPLS band.
"""

from __future__ import annotations

import exudyn as exu


def symbolic_curve(x, xs, Fs, ss, lo=0, hi=None):
    """Symbolic piecewise-linear curve at ``x``: a balanced ``IfThenElse`` tree over the knots,
    segment ``i`` taken for ``xs[i] < x <= xs[i+1]`` as :func:`exleaf.envelope.curve_value` does."""
    hi = len(ss) - 1 if hi is None else hi
    if lo == hi:
        a = lo + 1 if xs[lo + 1] <= 0.0 else lo
        return float(Fs[a]) + float(ss[lo]) * (x - float(xs[a]))
    mid = (lo + hi + 1) // 2
    return exu.symbolic.IfThenElse(x <= float(xs[mid]), symbolic_curve(x, xs, Fs, ss, lo, mid - 1), symbolic_curve(x, xs, Fs, ss, mid, hi))


def symbolic_envelopes(law):
    """``(loading, unloading)``: functions of symbolic ``x`` giving the band's envelope forces [N]
    of the EPLS law ``law`` (:class:`exleaf.laws.epls.EPLS`): ``k_L·x`` and ``k_UL·x`` for the
    seed's lines, trees over the knots for curves."""
    c = law.constants
    if law.curved:
        return (lambda x: symbolic_curve(x, c.xL, c.FL, c.sL)), (lambda x: symbolic_curve(x, c.xU, c.FU, c.sU))
    k_L, k_UL = float(c.sL[0]), float(c.sU[0])
    return (lambda x: k_L * x), (lambda x: k_UL * x)
