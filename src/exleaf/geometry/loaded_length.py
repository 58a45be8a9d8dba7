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

import numpy as np

from ..errors import ExleafError
from .layout import Layout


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
    return k1 * (b1 * a1 * L2 * (b1**2 + a1**2 - L1**2)) / (b2 * a2 * L1 * (b2**2 + a2**2 - L2**2))


def stiffness_ratio(a: float, b: float, layout_ref: Layout) -> float:
    """``k(a, b) / k(layout_ref)`` for spans that may change continuously (hanger module)."""
    return scale_stiffness(1.0, layout_ref, Layout(a, b))


def stiffness_ratio_array(a, b, layout_ref: Layout) -> np.ndarray:
    """:func:`stiffness_ratio` for arrays of spans [m]: ``(L/L_ref)·(a_ref·b_ref)²/(a·b)²``.

    With ``L = a + b`` the bracket of Eq. 3.6 is ``−2ab``, which gives this short form; the
    tests check that it agrees with the scalar one.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if np.any(~(a > 0)) or np.any(~(b > 0)):
        raise ExleafError("loaded length: a span became zero or negative (contact crossed the seat)")
    ar, br = layout_ref.a, layout_ref.b
    return ((a + b) / (ar + br)) * (ar * br) ** 2 / (a * b) ** 2


def leaf_graduation_factor(span, leaf_half_lengths) -> np.ndarray:
    """Leaf-graduation factor ``G = (3 n_f + 2 n_g) / (3 n)`` of a graduated multi-leaf spring.

    The textbook deflection of one side of a multi-leaf spring, a cantilever of length ``l``
    with ``n_f`` extra full-length leaves and ``n_g`` graduated leaves (the master leaf among
    them), all of one thickness ``t`` and width ``w``, is ``δ = 12 F l³ / ((3 n_f + 2 n_g) E w t³)``
    (e.g. https://formuladen.com/en/deflection-at-end-of-leaf-spring-formula/Formula-20815):
    a graduated leaf stiffens the side by 2/3 of what a full-length leaf does.  Divided by the
    ``n`` leaves at full length this is ``G``, from ``2/3`` when only the master leaf reaches the
    support to ``1 − 1/(3n)`` when every leaf does (the master, which ends there, counts as
    graduated, as in the formula).  On a real spring the leaf lengths are fixed while the
    supports move, so a leaf counts as full length at a support it extends beyond (half length
    longer than the span); one that ends at the support carries nothing there, like the master
    leaf in the formula, and counts as graduated.  Half lengths are taken along the leaf and
    compared with horizontal spans: a loaded spring is nearly flat, and the difference,
    ``s³/(6ρ²)`` on a leaf of camber radius ``ρ``, is about a millimetre at mid-stroke.

    Parameters
    ----------
    span : float or array
        Distance [m] from the seat to the support.
    leaf_half_lengths : sequence of float
        Half lengths [m] of the leaves, master leaf first (it is always graduated here).

    Returns
    -------
    numpy.ndarray
        ``G`` [-] at each span, between 2/3 and 1.

    Examples
    --------
    >>> float(leaf_graduation_factor(0.45, [0.6, 0.6, 0.5, 0.4]))   # n_f = 2 of n = 4
    0.8333333333333334
    """
    span = np.asarray(span, dtype=float)
    others = np.asarray(leaf_half_lengths, dtype=float)[1:]
    n = others.size + 1
    full = (others > span[..., None] + 1e-12).sum(axis=-1)
    return (3.0 * full + 2.0 * (n - full)) / (3.0 * n)


def clamped_stack_stiffness(a: float, b: float, bending_stiffness, clamp_half_length: float, n: int = 4001, breaks=()) -> float:
    """Seat stiffness of a spring whose seat clamps it rigidly, on point supports at ``a``, ``b``.

    Beam theory beyond Eq. 3.6 for a real spring: the clamp (half-length ``c``) holds the leaves
    straight on the seat and the bending stiffness varies along the spring (graduated leaves).
    Each side is a cantilever from the clamp edge to its support, tip compliance
    ``C(l) = ∫_c^l (l − s)² / EI(s) ds``; the seat, held level, moves both tips together, so the
    two act in parallel: ``k = 1/C(a) + 1/C(b)``.  For uniform ``EI`` and ``c = 0`` this is
    ``3EI(1/a³ + 1/b³)``, which Eq. 3.6's pinned seat matches only for ``a = b`` (then both
    are ``6EI/a³``).

    Parameters
    ----------
    a, b : float
        Spans from the seat to the supports [m].
    bending_stiffness : callable
        ``EI(s)`` [N·m²], vectorised, ``s`` [m] from the seat
        (e.g. :func:`exleaf.geometry.beam.layered_bending_stiffness`).
    clamp_half_length : float
        ``c`` [m], ``0 <= c < min(a, b)``.
    n : int
        Integration points per side.
    breaks : sequence of float
        Distances [m] from the seat where ``EI(s)`` steps or kinks (leaf ends, profile knots);
        see :func:`cantilever_compliance`.

    Returns
    -------
    float
        Stiffness [N/m] (positive).
    """
    return 1.0 / cantilever_compliance(a, bending_stiffness, clamp_half_length, n, breaks) + 1.0 / cantilever_compliance(
        b, bending_stiffness, clamp_half_length, n, breaks
    )


def cantilever_compliance(span: float, bending_stiffness, clamp_half_length: float, n: int = 4001, breaks=()) -> float:
    """Tip compliance [m/N] of one side of a clamped spring: ``∫_c^l (l − s)² / EI(s) ds``.

    The trapezoid rule on ``n`` points; a step of ``EI(s)`` between two points (a leaf's end)
    costs it an error of the order of the step times the point spacing (about 2e-5 with eleven
    leaves).  Given the ``breaks``, the interval is split there and each piece, where ``EI`` is
    smooth, gets its share of the points: the error falls to the rule's own, about
    ``(Δs/l)²/2`` (3e-8 here).

    Parameters
    ----------
    span : float
        ``l`` [m], seat to support.
    bending_stiffness : callable
        ``EI(s)`` [N·m²], vectorised.
    clamp_half_length : float
        ``c`` [m], ``0 <= c < l``.
    n : int
        Integration points.
    breaks : sequence of float
        Distances [m] from the seat where ``EI(s)`` steps or kinks; those outside ``(c, l)``
        are ignored.
    """
    c = float(clamp_half_length)
    if not 0.0 <= c < span:
        raise ExleafError(f"clamp half-length must lie in [0, span), got {c} m for a span of {span} m")
    edges = np.unique([c, span] + [float(x) for x in breaks if c < x < span])
    total = 0.0
    for lo, hi in zip(edges, edges[1:]):
        s = np.linspace(lo, hi, max(3, int(round(n * (hi - lo) / (span - c)))))
        if lo > c:
            s[0] = np.nextafter(lo, hi)  # EI just beyond a step, not at it
        if hi < span:
            s[-1] = np.nextafter(hi, lo)
        total += np.trapezoid((span - s) ** 2 / bending_stiffness(s), s)
    return float(total)


def scale_stiffness_clamped_stack(k1: float, layout1: Layout, layout2: Layout, bending_stiffness, clamp_half_length: float, breaks=()) -> float:
    """Eq. 3.8's use (carry a measured stiffness to another layout) with the clamped, graduated
    beam of :func:`clamped_stack_stiffness` in place of Eq. 3.6's uniform, pinned one.

    Parameters
    ----------
    k1 : float
        Stiffness at ``layout1`` [N/m] (either sign).
    layout1, layout2 : Layout
    bending_stiffness : callable
        ``EI(s)`` [N·m²]; only its shape along the spring matters.
    clamp_half_length : float
        [m].
    breaks : sequence of float
        Where ``EI(s)`` steps [m] (:func:`cantilever_compliance`).

    Returns
    -------
    float
        Stiffness at ``layout2`` [N/m], same sign as ``k1``.
    """
    k = [clamped_stack_stiffness(lay.a, lay.b, bending_stiffness, clamp_half_length, breaks=breaks) for lay in (layout1, layout2)]
    return k1 * k[1] / k[0]
