r"""Elasto-plastic leaf spring model (EPLS), seed §2.3, Tables 3.1 and 3.3.

Both formulations share one picture.  The layered-beam envelopes are the loading curve
``F_L(x)`` (``|F|`` grows) and the unloading curve ``F_UL(x)``: the seed's lines through the
origin ``k_L·x`` and ``k_UL·x`` by default, or monotone tabulated curves
(:mod:`exleaf.envelope`: piecewise linear, tension the mirror image of compression); the force
always lies in the band between them.  After a turning point TP = (x_tp, F_tp) the spring
acts as a solid beam, ``F = F_tp + k·(x − x_tp)``, and it ends on the *envelope ahead* of it:
``E_d(x) = F_L(x)`` while the motion goes away from the origin (``d·x > 0``, ``d = ±1`` the
direction of motion), ``F_UL(x)`` while it goes towards it.  So a branch that unloads through
``x = 0`` heads, on the far side, for the loading curve of that side: tension mirrors
compression, in both formulations (``E_d`` is the band edge in the direction of motion).

Elastic-linear (Table 3.1)
    The solid line is followed until it meets the envelope, then the envelope:
    ``F = clip(F_tp + k·(x − x_tp), band(x))``.  Written incrementally this is the return
    mapping ``F_{n+1} = clip(F_n + k·Δx, band(x_{n+1}))``; both forms agree exactly because
    every envelope segment is flatter than ``k`` (checked by :class:`~exleaf.params.EPLSParams`),
    so once on the envelope the solid line stays beyond it: the law is rate independent.

Elastic-nonlinear (Table 3.3)
    The solid line holds until the frictional yield force ``F_y`` (Eq. 3.4): ``F_y = f_y·F_tp``
    when unloading and ``F_y = F_tp / f_y`` when loading, reached at
    ``x_y = x_tp + (F_y − F_tp)/k``.  Past it, with ``u = d·(x − x_y) ≥ 0`` the distance travelled
    in the direction of motion, the force approaches the envelope ahead, written through the
    force gap ``G(u) ≥ 0`` that remains to it::

        F(x) = E_d(x) − d·G(u),   G(0) = g = d·(E_d(x_y) − F_y)

    ``g > 0`` is the gap at yield, measured in the direction the force moves.  The seed does not
    give the stiffness change δk of the transition; exleaf offers two (``transition``):

    ``"linear"`` (default): a stiffness that falls *linearly with displacement* from ``k`` to
    the envelope slope over a width ``w``.  For a straight envelope of slope ``k_e``,
    ``K(u) = k − (k − k_e)·u/w`` integrates to ``F = F_y + d·(k·u − (k − k_e)·u²/(2w))``, whose
    gap to ``k_e·x`` is ``G(u) = g − (k − k_e)·u + (k − k_e)·u²/(2w)``; requiring that it closes
    at ``u = w`` with zero slope gives ``w = 2g/(k − k_e)`` and ``G(u) = g·(1 − u/w)²``.
    exleaf uses exactly this gap on any envelope, with ``k_e = s_y`` the envelope's slope at the
    yield point: ``F`` and its slope are continuous at ``u = 0`` (slope ``E_d' + 2g/w = k``
    there) and at ``u = w`` (on the envelope, its slope), and for the seed's lines it is the
    ramp above.  It is evaluated in the equal form
    ``F = F_y + d·(k·u − (k − s_y)·u²/(2w)) + B(x)``, ``B`` the envelope's departure from its
    tangent at the yield point (the sum of its slope changes passed, :func:`_bend`), which is
    exactly 0 on one straight segment: the seed's lines give the seed's numbers to the last bit.

    ``"exponential"``: an approach to the envelope with one length ``λ`` (``transition_length``),
    the stiffness falling as slip spreads leaf by leaf: ``G(u) = g·exp(−u/λ)``.  ``F`` is
    continuous (``G(0) = g``); its slope jumps at yield from ``k`` to ``E_d' + g/λ``; ``F`` moves
    monotonically (``d·dF/du = E_d' + G/λ > 0``) and meets the envelope asymptotically (the gap
    falls by ``e`` every ``λ``) without crossing it.

    Either way the force is a function of ``x`` and the turning point alone, so the law is rate
    independent: any sampling of a path whose turning points are samples gives the same force.

    Edge cases: a turning point inside the band (minor loop) uses the same formulas with its
    own ``F_tp``; if the solid line meets the envelope before ``F_y`` (``g ≤ 0``), the branch is
    elastic-linear.  Hence elastic-linear is the elastic-nonlinear law with a yield fraction
    small enough that ``g ≤ 0`` on every branch, and the transition shrinks continuously to
    that limit.  At the other end, ``f_y = 1`` has no elastic branch: the transition starts at
    the turning point (the linear one with the slope ``k``).  Every force is finally clipped to
    the band, which collapses at ``x = 0``.

Lift-off (``lift_off``): a spring resting on hangers carries no tension; it gives ``F = 0`` for
``x > 0``, while the state keeps the force of the law, so the history goes on and a return
into compression continues from it.

State vector (5 floats, fields named by :class:`State`): ``[x_prev, F_prev, x_tp, F_tp, d]``,
``d`` the direction of the current branch (+1: ``x`` increasing), ``F_prev`` the law's force
(before lift-off).  The initial state puts the spring at rest on the loading envelope, moving
towards further compression.

The branch algebra lives here once: :func:`branch_coefficients` works out, per turning point,
the coefficients of the branch that leaves it (:class:`BranchCoefficients`), and
:func:`branch_force` evaluates a branch.  The compiled Exudyn connector
(:mod:`exleaf.exudyn.connector`) reads the coefficients through
:meth:`EPLS.branch_coefficients` and the law's :attr:`EPLS.constants`.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numba import njit

from ..envelope import curve_knots, curve_value, curve_values
from ..params import EPLSParams
from .base import ForceLaw, check_history


class State(IntEnum):
    """Positions in the EPLS state vector."""

    X_PREV = 0  #: last committed displacement [m]
    F_PREV = 1  #: law force there [N] (before lift-off)
    X_TP = 2  #: displacement of the last turning point [m]
    F_TP = 3  #: force at the last turning point [N]
    DIRECTION = 4  #: direction of the current branch, +1 (x increasing) or -1


STATE_SIZE = len(State)

#: A displacement [m] out of reach: the yield point of a branch without transition.
NO_TRANSITION = 1e30


class Constants(NamedTuple):
    """The numbers of an EPLS law, in the order the compiled kernels take them."""

    k: float  #: solid-beam stiffness [N/m]
    fy: float  #: yield fraction (1.0 for elastic-linear, unused there)
    nonlinear: bool  #: elastic-nonlinear formulation
    exponential: bool  #: exponential transition (else the linear stiffness ramp)
    length: float  #: its decay length [m] (1.0 when unused)
    lift_off: bool  #: no tension: F = 0 for x > 0
    xL: np.ndarray  #: loading curve knots [m] (:func:`exleaf.envelope.curve_knots`)
    FL: np.ndarray  #: ... forces [N]
    sL: np.ndarray  #: ... segment slopes [N/m]
    xU: np.ndarray  #: unloading curve knots [m]
    FU: np.ndarray  #: ... forces [N]
    sU: np.ndarray  #: ... segment slopes [N/m]


class BranchCoefficients(NamedTuple):
    """The branch leaving a turning point, as :func:`branch_coefficients` gives it.

    On it ``F = k·x + b`` (solid) until ``u = d·(x − x_y) > 0``, then
    ``F = E_d(x) − d·g·G(u)`` with ``G = (1 − u/w)²`` up to ``u = w`` and 0 beyond (linear
    transition) or ``G = exp(−u/λ)`` (exponential); always clipped to the band.  Without a
    transition ``x_y`` lies :data:`NO_TRANSITION` ahead.
    """

    b: float  #: offset of the solid line [N]
    x_y: float  #: yield displacement [m]
    F_y: float  #: frictional yield force [N]
    g: float  #: force gap from the yield point to the envelope ahead [N]
    w: float  #: width of the linear transition [m] (infinite for the exponential one)
    s_y: float  #: slope of the envelope ahead at the yield point [N/m]


def make_state(x_prev, F_prev, x_tp, F_tp, direction) -> np.ndarray:
    """An EPLS state vector from its named fields (:class:`State`)."""
    s = np.empty(STATE_SIZE)
    s[State.X_PREV], s[State.F_PREV] = x_prev, F_prev
    s[State.X_TP], s[State.F_TP], s[State.DIRECTION] = x_tp, F_tp, direction
    return s


@njit(cache=True, inline="always")
def _ahead(x, d, xL, FL, sL, xU, FU, sU):
    """``(E_d(x), s)``: the envelope ahead (loading if the motion leaves the origin) and the
    slope of its segment that the motion enters at ``x``."""
    if d * x > 0.0:
        return curve_value(x, xL, FL, sL), sL[_segment_ahead(x, d, xL)]
    if x == 0.0:
        return 0.0, sL[_segment_ahead(x, d, xL)]
    return curve_value(x, xU, FU, sU), sU[_segment_ahead(x, d, xU)]


@njit(cache=True, inline="always")
def _segment_ahead(x, d, xs):
    i = (np.searchsorted(xs, x, side="right") if d > 0.0 else np.searchsorted(xs, x)) - 1
    return min(max(i, 0), xs.size - 2)


@njit(cache=True, inline="always")
def _kink(xi, before, after, x, x_y, d):
    """Contribution of a slope change ``before -> after`` (in the direction of motion) at ``xi``
    to the envelope's departure from its tangent at ``x_y`` (0 unless ``xi`` lies between)."""
    if d * (xi - x_y) > 0.0 and d * (x - xi) > 0.0:
        return (after - before) * (x - xi)
    return 0.0


@njit(cache=True, inline="always")
def _bend(x, x_y, d, xL, sL, xU, sU):
    """``E_d(x) − E_d(x_y) − s_y·(x − x_y)``: how far the envelope ahead departs from its tangent
    at the yield point, as the sum of its slope changes between ``x_y`` and ``x``; exactly 0 on
    one straight segment.  The envelope ahead is the unloading curve while ``d·x < 0`` and the
    loading curve beyond the origin, so the origin is a slope change too."""
    C = 0.0
    for j in range(1, xU.size - 1):
        if d * xU[j] < 0.0:
            C += _kink(xU[j], sU[j - 1] if d > 0.0 else sU[j], sU[j] if d > 0.0 else sU[j - 1], x, x_y, d)
    for j in range(1, xL.size - 1):
        if d * xL[j] > 0.0:
            C += _kink(xL[j], sL[j - 1] if d > 0.0 else sL[j], sL[j] if d > 0.0 else sL[j - 1], x, x_y, d)
    zU, zL = xU.size // 2, xL.size // 2  # the origin's index in the knot arrays
    C += _kink(0.0, sU[zU - 1] if d > 0.0 else sU[zU], sL[zL] if d > 0.0 else sL[zL - 1], x, x_y, d)
    return C


@njit(cache=True, inline="always")
def _yield_point(x_tp, F_tp, d, k, fy, nonlinear, exponential, xL, FL, sL, xU, FU, sU):
    """``(x_y, F_y, g, w, s_y, transition)`` of the branch leaving ``(x_tp, F_tp)`` in direction ``d``.

    ``transition`` is False when the solid line meets the envelope before the yield force
    (or the law is elastic-linear); then the other values are meaningless.
    """
    if nonlinear:
        loading = d * x_tp > 0.0 or x_tp == 0.0
        F_y = F_tp / fy if loading else F_tp * fy
        x_y = x_tp + (F_y - F_tp) / k
        E_y, s_y = _ahead(x_y, d, xL, FL, sL, xU, FU, sU)
        gap = d * (E_y - F_y)
        if gap > 0.0:
            w = np.inf if exponential else 2.0 * gap / (k - s_y)
            return x_y, F_y, gap, w, s_y, True
    return 0.0, 0.0, 0.0, 0.0, 0.0, False


@njit(cache=True)
def branch_coefficients(x_tp, F_tp, d, k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU):
    """:class:`BranchCoefficients` fields ``(b, x_y, F_y, g, w, s_y)`` of the branch leaving
    ``(x_tp, F_tp)`` in direction ``d`` (the turning-point arithmetic of :func:`branch_force`,
    done once per branch)."""
    x_y, F_y, gap, w, s_y, transition = _yield_point(x_tp, F_tp, d, k, fy, nonlinear, exponential, xL, FL, sL, xU, FU, sU)
    b = F_tp - k * x_tp
    if transition:
        return b, x_y, F_y, gap, w, s_y
    return b, x_tp + d * NO_TRANSITION, 0.0, 0.0, 1.0, 0.0


@njit(cache=True, inline="always")
def branch_force(x, x_tp, F_tp, d, k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU):
    """Force [N] of the law (before lift-off) at ``x`` on the branch that left the turning
    point ``(x_tp, F_tp)`` in direction ``d``."""
    e1 = curve_value(x, xL, FL, sL)
    e2 = curve_value(x, xU, FU, sU)
    lo = min(e1, e2)
    hi = max(e1, e2)
    F = F_tp + k * (x - x_tp)
    x_y, F_y, gap, w, s_y, transition = _yield_point(x_tp, F_tp, d, k, fy, nonlinear, exponential, xL, FL, sL, xU, FU, sU)
    if transition:
        u = d * (x - x_y)
        if u > 0.0:
            if exponential:
                F = (e1 if d * x > 0.0 else e2) - d * gap * np.exp(-u / length)
            elif u >= w:
                F = e1 if d * x > 0.0 else e2
            else:  # the ramp, written from the yield point (see the module docstring)
                F = F_y + d * (k * u - (k - s_y) * u * u / (2.0 * w)) + _bend(x, x_y, d, xL, sL, xU, sU)
    if F < lo:
        return lo
    if F > hi:
        return hi
    return F


@njit(cache=True, inline="always")
def step(x, x_prev, F_prev, x_tp, F_tp, d, k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU):
    """One sample: returns ``(F, x_tp, F_tp, d)`` after moving from ``x_prev`` to ``x``
    (``F`` the law's force, before lift-off)."""
    dx = x - x_prev
    if dx == 0.0:
        return F_prev, x_tp, F_tp, d
    dn = 1.0 if dx > 0.0 else -1.0
    if dn != d:
        x_tp = x_prev
        F_tp = F_prev
        d = dn
    return branch_force(x, x_tp, F_tp, d, k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU), x_tp, F_tp, d


@njit(cache=True)
def _simulate(x, state, k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU):
    out = np.empty(x.size)
    x_prev, F_prev, x_tp, F_tp, d = state[0], state[1], state[2], state[3], state[4]
    for i in range(x.size):
        F, x_tp, F_tp, d = step(x[i], x_prev, F_prev, x_tp, F_tp, d, k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU)
        out[i] = 0.0 if lift_off and x[i] > 0.0 else F
        x_prev = x[i]
        F_prev = F
    return out


@njit(cache=True)
def _force(x, state, k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU):
    F, x_tp, F_tp, d = step(
        x, state[0], state[1], state[2], state[3], state[4], k, fy, nonlinear, exponential, length, lift_off, xL, FL, sL, xU, FU, sU
    )
    new = np.empty(5)
    new[0] = x
    new[1] = F
    new[2] = x_tp
    new[3] = F_tp
    new[4] = d
    return (0.0 if lift_off and x > 0.0 else F), new


class EPLS(ForceLaw):
    """The elasto-plastic leaf spring law, either formulation.

    Parameters
    ----------
    params : EPLSParams
        Stiffnesses [N/m] or envelope curves, yield fraction, transition, lift-off.

    Examples
    --------
    Load to -10 mm on the loading envelope, then reverse: the spring acts as a solid beam.

    >>> from exleaf.params import EPLSParams
    >>> law = EPLS(EPLSParams("elastic-linear", k=3e6, k_L=1e6, k_UL=0.8e6))
    >>> s = law.initial_state(0.0)
    >>> F1, s = law.force(-0.010, s)
    >>> round(F1)                       # k_L * x
    -10000
    >>> F2, s = law.force(-0.0099, s)   # reversal: solid beam, slope k
    >>> round(F2)
    -9700
    >>> F3, s = law.force(-0.005, s)    # reached the unloading envelope k_UL * x
    >>> round(F3)
    -4000
    """

    state_size = STATE_SIZE

    def __init__(self, params: EPLSParams):
        self.params = params
        self.name = params.model
        nonlinear = params.model == "elastic-nonlinear"
        exponential = params.transition == "exponential"
        env = params.envelope
        loading = curve_knots(params.k_L if env is None else env.loading)
        unloading = curve_knots(params.k_UL if env is None else env.unloading)
        #: the law's numbers as the compiled kernels (and the Exudyn connector) take them
        self.constants = Constants(
            params.k,
            params.yield_fraction if nonlinear else 1.0,
            nonlinear,
            exponential,
            params.transition_length if exponential else 1.0,
            params.lift_off,
            *loading,
            *unloading,
        )

    @property
    def nonlinear(self) -> bool:
        """True for the elastic-nonlinear formulation (a transition after each yield point)."""
        return self.constants.nonlinear

    @property
    def curved(self) -> bool:
        """True if the envelopes are tabulated curves (not the seed's lines)."""
        return self.params.envelope is not None

    def envelopes(self, x):
        """Loading and unloading envelope forces ``(F_L(x), F_UL(x))`` [N] at ``x`` [m] (array)."""
        c = self.constants
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return curve_values(x, c.xL, c.FL, c.sL), curve_values(x, c.xU, c.FU, c.sU)

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        x0 = float(x0)
        c = self.constants
        F0 = curve_value(x0, c.xL, c.FL, c.sL)
        return make_state(x0, F0, x0, F0, 1.0 if x0 > 0.0 else -1.0)

    def force(self, x: float, state, t: float = 0.0):
        return _force(float(x), np.asarray(state, dtype=float), *self.constants)

    def branch(self, x, x_tp: float, F_tp: float, d: float) -> np.ndarray:
        """Force [N] along one branch from a turning point, for an array of ``x`` [m]
        (the law's force, before lift-off)."""
        return np.array([branch_force(float(xi), x_tp, F_tp, d, *self.constants) for xi in np.atleast_1d(x)])

    def branch_coefficients(self, x_tp: float, F_tp: float, d: float) -> BranchCoefficients:
        """The branch leaving the turning point ``(x_tp [m], F_tp [N])`` in direction ``d``."""
        return BranchCoefficients(*branch_coefficients(float(x_tp), float(F_tp), float(d), *self.constants))

    def simulate(self, x, t=None, state=None) -> np.ndarray:
        """Force history [N]; compiled loop, from ``state`` or the initial state at ``x[0]``."""
        x, _ = check_history(x, t)
        s0 = self.initial_state(x[0]) if state is None else np.asarray(state, dtype=float)
        return _simulate(x, s0, *self.constants)
