r"""Compiled connector of the tabulated exponential law (:mod:`exleaf.laws.fancher`; Fancher et al.,
SAE 800905).

The pattern is that of the compiled Masing connector (:mod:`.masing_connector`): a symbolic (C++)
force expression reads named symbolic values, and the registry's post-step function, which
Exudyn calls for accepted steps only, commits the history.  Rejected steps and repeated Newton
iterations never see a changed value, so the history is the core law's on the accepted step
ends.

What the expression reads
-------------------------
Four named Reals: the direction ``d`` of the current branch, its anchor ``x_a`` and constant
``G``, and the last committed deflection ``x_prev``.  The expression is written twice, for
``d = −1`` (the loading table ahead, the unloading table after a reversal) and ``d = +1``, and
``IfThenElse(d < 0, ...)`` picks one (Exudyn evaluates one side only); in each,
``IfThenElse(d·(x − x_prev) < 0, reversed, forward)``.

- Closed form: the anchor is the turning point, ``G = F_tp − E(x_tp)``, and the branch is
  ``F = E(x) + G·e^{−d(x − x_a)/β}``, ``E`` a balanced ``IfThenElse`` tree over the table's knots
  (the segment and anchor of :func:`exleaf.laws.fancher.table_value`).
- Integrated: with ``s(x)`` the slope of the segment ahead of ``x`` in direction ``d``, the
  lag ``dF/du = (E − F)/β`` integrates over any number of table segments to

  .. math:: F(x) = E(x) - dβ\,s(x) + G\,e^{-d(x - x_a)/β}
            + dβ \sum_{K} Δs_K\,e^{-d(x - K)/β},

  ``G = F_a − E(x_a) + dβ·s(x_a)``, the sum over the knots ``K`` passed since the anchor
  (``d·(K − x_a) > 0``, ``d·(x − K) >= 0``; ``Δs_K`` the slope's jump there, in the direction
  of motion).  One ``IfThenElse`` pair per knot; the exponentials of knots not passed are not
  evaluated.

The reversed branch leaves ``(x_prev, F(x_prev))`` in direction ``−d`` on the other table and is
written from the published ``x_prev`` the same way.

What the post-step commits
--------------------------
The usual step moves on along the branch short of the next knot of the table ahead: the
registry's fast path publishes ``x_prev`` alone.  At a knot, where the approach's stiffness has
changed by :data:`STIFFNESS_CHANGE` since the last event (the exponential's share of ``dF/dx``
decays along the branch: with the Jacobian left as it was at the reversal, modified Newton needs
a second iteration in most steps), and at a reversal
(:meth:`CompiledFancher.commit_event`) the core law's step (:func:`exleaf.laws.fancher.fancher_step`)
runs on the committed state, and the branch is published again: the integrated form is anchored
at the committed point (so at most the knots of one step enter the sum), the closed form keeps
its turning point.  A knot is a kink of the force (the registry's Jacobian flag), a reversal a
turning point.

What it costs
-------------
Measured by ``exleaf bench --steps 50000 --repeats 3`` (CPU time, one process, the bench spring's
lines as 8-knot tables, decay length 4 mm): closed form 2.41× native, integrated 2.75× (its
expression carries the knots' terms), beside compiled EPLS 2.16× (elastic-linear) and 2.40×
(elastic-nonlinear) in the same run; the Python force function 16.6×.  Newton iterations per
step: 1.19 (closed form) and 1.27 (integrated), 1.9 and 1.6 before the stiffness events.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from numba import njit

from ..laws.fancher import Fancher, fancher_step, segment_ahead, table_value
from .compiled_base import CompiledSpring

#: Farther than any deflection [m] (no knot ahead).
_FAR = 1e30
#: Relative change of the tangent stiffness along the exponential approach that counts as a
#: kink (the registry's Jacobian flag), as for the compiled networks
#: (:data:`exleaf.exudyn.network_connector.STIFFNESS_CHANGE`).
STIFFNESS_CHANGE = 0.02


def can_compile_fancher(law) -> bool:
    """True for the tabulated exponential law (:class:`exleaf.laws.fancher.Fancher`)."""
    return isinstance(law, Fancher)


@njit(cache=True)
def _branch_constant(x_a, F_a, d, integrated, beta, xs, Fs, ss):
    """``G`` of the branch through ``(x_a, F_a)`` in direction ``d`` on the table ``(xs, Fs, ss)``."""
    G = F_a - table_value(x_a, xs, Fs, ss)
    if integrated:
        G += d * beta * ss[segment_ahead(x_a, d, xs)]
    return G


@njit(cache=True)
def _branch_force(x, x_a, G, d, integrated, beta, xs, Fs, ss):
    """The published branch's force [N] at ``x``, with no knot between ``x_a`` and ``x``."""
    F = table_value(x, xs, Fs, ss) + G * np.exp(-d * (x - x_a) / beta)
    if integrated:
        F -= d * beta * ss[segment_ahead(x, d, xs)]
    return F


@njit(cache=True)
def _next_knot(x, d, xs):
    """``d·K`` of the first kink ``K`` of the table strictly ahead of ``x`` in direction ``d``
    (its interior knots; the first and last knots are not kinks), or :data:`_FAR`."""
    best = _FAR
    for j in range(1, xs.size - 1):
        ahead = d * xs[j]
        if ahead > d * x and ahead < best:
            best = ahead
    return best


class CompiledFancher(CompiledSpring):
    """The compiled force of one tabulated exponential spring and the history it reads (module notes).

    Offers the interface the connector's registry uses for compiled springs: :attr:`hot`
    (``[d·x_prev, d, d·next knot]``), :attr:`set_x_prev`, :meth:`commit_event`, :meth:`reader`,
    :meth:`publish_from_state` and :attr:`state` (the core law's state vector).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spring : LeafSpring
        The connector; its law is a :class:`~exleaf.laws.fancher.Fancher`.
    s0 : array_like
        Initial law state ``[x_prev, F_prev, x_tp, F_tp, d]``.
    read_output : callable
        Reads the connector's deflection output (explicit solvers).
    uid : int
        Unique number for the symbol names of this spring.
    turned, kinked : int
        What :meth:`commit_event` returns at a turning point and at a knot of the table ahead
        (the registry's flags).
    """

    def __init__(self, mbs, spring, s0, read_output, uid: int, turned: int, kinked: int):
        esym = exu.symbolic
        law = spring.law
        self.law = law
        self._args = law.kernel_args
        self._integrated = bool(law.kernel_args[0])
        self._beta = float(law.kernel_args[1])
        self._turned, self._kinked = turned, kinked
        name = f"exleafFancher{uid}"
        self.x_prev_symbol = esym.Real(f"{name}xprev", 0.0)
        self.d_symbol = esym.Real(f"{name}d", -1.0)
        self.x_a_symbol = esym.Real(f"{name}xa", 0.0)
        self.G_symbol = esym.Real(f"{name}G", 0.0)
        self.set_x_prev = self.x_prev_symbol.SetValue
        self.hot = [0.0, -1.0, _FAR, self.set_x_prev]
        self.publish_from_state(s0)
        self._install(mbs, spring, read_output, lambda x, t: self._expression(x))

    # -- tables -----------------------------------------------------------------------------------
    def _table(self, d: float):
        """``(xs, Fs, ss)`` of the table ahead in direction ``d``."""
        _, _, xL, FL, sL, xU, FU, sU = self._args
        return (xL, FL, sL) if d < 0.0 else (xU, FU, sU)

    # -- the expression ---------------------------------------------------------------------------
    def _expression(self, x):
        esym = exu.symbolic
        ite = esym.IfThenElse
        zero = esym.Real(0.0)
        beta = self._beta
        integrated = self._integrated
        x_prev, x_a, G = self.x_prev_symbol, self.x_a_symbol, self.G_symbol

        def table(x, xs, Fs, ss, lo=0, hi=None):
            # exleaf.laws.fancher.table_value: segment i for xs[i] < x <= xs[i+1], anchored at xs[i]
            hi = len(ss) - 1 if hi is None else hi
            if lo == hi:
                return float(Fs[lo]) + float(ss[lo]) * (x - float(xs[lo]))
            mid = (lo + hi + 1) // 2
            return ite(x <= float(xs[mid]), table(x, xs, Fs, ss, lo, mid - 1), table(x, xs, Fs, ss, mid, hi))

        def slope(x, d, xs, ss, lo=0, hi=None):
            # exleaf.laws.fancher.segment_ahead: at a knot, the segment ahead in direction d
            hi = len(ss) - 1 if hi is None else hi
            if lo == hi:
                return esym.Real(float(ss[lo]))
            mid = (lo + hi + 1) // 2
            left = (x < float(xs[mid])) if d > 0.0 else (x <= float(xs[mid]))
            return ite(left, slope(x, d, xs, ss, lo, mid - 1), slope(x, d, xs, ss, mid, hi))

        def branch(x, d, x_anchor, G_anchor, xs, Fs, ss):
            F = table(x, xs, Fs, ss) + G_anchor * esym.exp((x - x_anchor) * (-d / beta))
            if not integrated:
                return F
            F = F - (d * beta) * slope(x, d, xs, ss)
            for j in range(1, len(xs) - 1):  # the knots passed since the anchor
                jump = (ss[j] - ss[j - 1]) if d > 0.0 else (ss[j - 1] - ss[j])
                if jump == 0.0:
                    continue
                K = float(xs[j])
                passed = (x >= K) if d > 0.0 else (x <= K)
                after_anchor = (x_anchor < K) if d > 0.0 else (x_anchor > K)
                term = (d * beta * float(jump)) * esym.exp((x - K) * (-d / beta))
                F = F + ite(passed, ite(after_anchor, term, zero), zero)
            return F

        def constant(x, d, F, xs, Fs, ss):
            # _branch_constant written out
            G_new = F - table(x, xs, Fs, ss)
            return G_new + (d * beta) * slope(x, d, xs, ss) if integrated else G_new

        def along(d):
            ahead, behind = self._table(d), self._table(-d)
            forward = branch(x, d, x_a, G, *ahead)
            F_prev = branch(x_prev, d, x_a, G, *ahead)  # no knot between x_a and x_prev
            turned = branch(x, -d, x_prev, constant(x_prev, -d, F_prev, *behind), *behind)
            return ite((x - x_prev) * d < 0.0, turned, forward)

        return ite(self.d_symbol < 0.0, along(-1.0), along(1.0))

    # -- publishing -------------------------------------------------------------------------------
    def publish_from_state(self, state) -> None:
        """Publish the law state ``[x_prev, F_prev, x_tp, F_tp, d]``."""
        x_prev, F_prev, x_tp, F_tp, d = (float(v) for v in state)
        self._tp = (x_tp, F_tp)
        if self._integrated:
            self._publish_branch(d, x_prev, F_prev)
        else:
            self._publish_branch(d, x_tp, F_tp)
        self._move(x_prev)

    def _publish_branch(self, d: float, x_a: float, F_a: float) -> None:
        integrated, beta = self._args[0], self._args[1]
        self._d, self._x_a = d, x_a
        self._G = float(_branch_constant(x_a, F_a, d, integrated, beta, *self._table(d)))
        self.d_symbol.SetValue(d)
        self.x_a_symbol.SetValue(x_a)
        self.G_symbol.SetValue(self._G)
        self.hot[1] = d

    def _move(self, x: float) -> None:
        d = self._d
        self.hot[0] = d * x
        xs, _, ss = self._table(d)
        event = self._knot = float(_next_knot(x, d, xs))
        # where the approach's stiffness has changed by STIFFNESS_CHANGE: an event too
        beta = self._beta
        transient = self._G / beta * np.exp(-d * (x - self._x_a) / beta)  # its share of dF/dx, times -d
        stiffness = abs(float(ss[segment_ahead(x, d, xs)]) - d * transient)
        drop = STIFFNESS_CHANGE * stiffness
        if abs(transient) > drop > 0.0:
            event = min(event, d * x - beta * np.log1p(-drop / abs(transient)))
        self.hot[2] = event
        self.set_x_prev(x)

    # -- committing -------------------------------------------------------------------------------
    @property
    def x_prev(self) -> float:
        """The last committed deflection [m]."""
        return self.hot[1] * self.hot[0]

    @property
    def state(self) -> np.ndarray:
        """The committed law state ``[x_prev, F_prev, x_tp, F_tp, d]`` (the core law's vector)."""
        integrated, beta = self._args[0], self._args[1]
        x = self.x_prev
        F = float(_branch_force(x, self._x_a, self._G, self._d, integrated, beta, *self._table(self._d)))
        return np.array([x, F, self._tp[0], self._tp[1], self._d])

    def commit_event(self, x: float, ahead: float) -> int:
        """Commit ``x`` (``ahead = d·x``) when it did not simply move on short of the next knot.

        The core law's step from the committed state; past a knot the integrated form is
        anchored again at ``x`` (the closed form keeps its turning point), at a reversal the
        branch leaving the turning point is published; at a change of stiffness only ``x_prev``.

        Returns
        -------
        int
            The turning-point flag at a reversal, the kink flag at a knot or a change of the
            approach's stiffness, else 0.
        """
        hot = self.hot
        if ahead == hot[0]:
            return 0
        s = self.state
        F = fancher_step(x, s, *self._args)
        turned = s[4] != self._d
        self._tp = (float(s[2]), float(s[3]))
        if turned or (self._integrated and ahead >= self._knot):  # the sum holds only a step's knots
            if self._integrated:
                self._publish_branch(float(s[4]), x, float(F))
            else:
                self._publish_branch(float(s[4]), self._tp[0], self._tp[1])
        self._move(x)
        return self._turned if turned else self._kinked


__all__ = ["CompiledFancher", "can_compile_fancher"]
