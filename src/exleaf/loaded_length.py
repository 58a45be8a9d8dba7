"""Loaded length and stiffness of a simply supported spring (seed §4, Eqs. 3.6–3.8).

Eq. 3.6 gives the stiffness of a simply supported beam loaded at the seat, a from the front
support and b from the rear, ``L = a + b``::

    k = 6 L E I / (a b (b**2 + a**2 - L**2))

With ``L = a + b`` the bracket is ``-2 a b``, so ``k = -3 L E I / (a**2 b**2)``; the minus sign
is the seed's (force and deflection of opposite sign in Gere's convention).  exleaf keeps
stiffnesses positive, so only the ratio matters: Eq. 3.8 is ``k2 / k1 = (L2 / L1)·(a1 b1)**2 /
(a2 b2)**2``.
"""

from __future__ import annotations

from .params import Layout


def beam_stiffness(a: float, b: float, EI: float) -> float:
    """Eq. 3.6 exactly as printed (signed).

    Parameters
    ----------
    a, b : float
        Spacings from the load to the supports [m].
    EI : float
        Bending stiffness [N·m²].

    Returns
    -------
    float
        ``6 L EI / (a b (b² + a² − L²))`` [N/m]; negative for a real beam (seed's sign).

    Examples
    --------
    The seed's worked example, layout 1 (a, b = 2, 1):

    >>> beam_stiffness(2.0, 1.0, 1.0)
    -2.25
    """
    L = a + b
    return 6.0 * L * EI / (a * b * (b * b + a * a - L * L))


def scale_stiffness(k1: float, layout1: Layout, layout2: Layout) -> float:
    """Eq. 3.8: the stiffness at ``layout2`` of a spring that has ``k1`` at ``layout1``.

    Parameters
    ----------
    k1 : float
        Stiffness at the reference layout [N/m] (either sign).
    layout1, layout2 : Layout
        Reference and target hanger layouts.

    Returns
    -------
    float
        Stiffness at the target layout [N/m], same sign as ``k1``.
    """
    a1, b1, L1 = layout1.a, layout1.b, layout1.loaded_length
    a2, b2, L2 = layout2.a, layout2.b, layout2.loaded_length
    return k1 * (b1 * a1 * L2 * (b1 ** 2 + a1 ** 2 - L1 ** 2)) / (b2 * a2 * L1 * (b2 ** 2 + a2 ** 2 - L2 ** 2))


def stiffness_ratio(a: float, b: float, layout_ref: Layout) -> float:
    """``k(a, b) / k(layout_ref)`` for spans that may change continuously (hanger module)."""
    return scale_stiffness(1.0, layout_ref, Layout(a, b))
