r"""Compiled connector of the Masing law (:mod:`exleaf.laws.masing`).

The pattern is that of the compiled EPLS connector (:mod:`exleaf.exudyn.compiled_epls`), on the
base of :mod:`exleaf.exudyn.compiled_base`: a
symbolic (C++) force expression reads named symbolic values, and the registry's post-step
function, which Exudyn calls for accepted steps only, commits the history.

What the expression reads
-------------------------
The law's state is a stack of turning points (the envelope entry, then pairs of turning
points of minor loops; the top one starts the current branch ``F = F_tp + d·R(d·(x − x_tp))``).
In one step the deflection may pass the point where the current minor loop closes (the
turning point below the top: the force carries on along the branch below it), and that one's
too, and so on down the stack; or it may reverse, and the reversed branch may close the loop
the top branch began.  So the post-step publishes, for the stack as it stands after the last
accepted step, two *chains* of ``L = (depth − 1)/2`` levels:

- forward (the step moves on in ``d``): the branches ``(x_tp, F_tp)`` of levels ``0..L`` and
  the closure points ``c_1..c_L`` between them;
- reversed (the step turns back, direction ``−d``): level 0 is the branch leaving
  ``(x_prev, F(x_prev))``, written out in the expression from the published ``x_prev``; the
  branches of levels ``1..L`` and their closure points are those of the stack with that turning
  point pushed (a full stack forgets its oldest loop first, as the core law does).

The expression is ``clip(chain(x))``: ``chain`` takes level ``m`` unless ``dir·(x − c_{m+1}) ≥
0`` (Exudyn's lazy ``IfThenElse`` evaluates one branch only), ``clip`` holds the force in the
band (its envelopes written as :func:`~.symbolic_envelopes.symbolic_envelopes` writes them for
compiled EPLS).  Closures the law does not allow (past the stack, or onto the envelope entry
while a forgotten loop bars it) are published out of reach; a level that is the envelope
itself is published as a branch whose turning point lies far behind, so that its force is far
beyond the envelope ahead and the clip puts it there.

What the post-step commits
--------------------------
The usual step moves on along the current branch short of its next event: the registry's fast
path publishes ``x_prev`` only.  Events (:meth:`CompiledMasing.commit_event`): a reversal, the
closure point ``c_1``, and the point where the branch leaves the band, found once per branch by
bisection (a little short of it: an event taken too early is exact, it runs the core law).
There the post-step runs the core law's step (:meth:`exleaf.laws.masing.Masing.force`) on the
committed state and publishes the new chains (four named symbolic vectors of at most seven
entries; Exudyn aborts on indexing longer ones).  That the branch leaves the band only once
needs the reversal curve's final slope ``B`` no smaller than the envelopes' (its slope never
falls below ``B``): :func:`exleaf.fit.reversal.identify_reversal` keeps it so, and a law
without it is refused.

What it costs
-------------
The reversal curve's stiffness falls all along a branch, so the compiled Masing spring needs
more Newton iterations per step than compiled EPLS, and in the truck a spring has an event (mostly
reversals) every few steps: one compiled call (the core law's step, the chains, the band's
edge) and the vectors that changed.  Measured by ``python benchmarks/masing_connector_cost.py
--rounds 5`` (quarter vehicle of ``exleaf bench``) and in study 06 (the truck); the figures and
how to re-measure them: ``docs/exudyn_adapter.md``, "Measured costs".
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from numba import njit

from ..envelope import curve_value
from ..errors import ExleafError
from ..laws.epls import EPLS
from ..laws.masing import Masing, branch_force, masing_step, push_turning_point  # the core law's own kernels
from .compiled_base import CompiledSpring
from .symbolic_envelopes import symbolic_envelopes

#: Farther than any deflection [m] (closure points out of reach, the envelope's far turning point).
_FAR = 1e30
#: How far short of the band's edge [m] the fast path stops (an early event is exact).
_EDGE_MARGIN = 1e-9
#: Entries of a named symbolic vector (Exudyn aborts on indexing longer ones).
_VECTOR = 7


def can_compile_masing(law) -> bool:
    """True for a Masing law (the compiled connector checks its reversal stiffness itself)."""
    return isinstance(law, Masing)


@njit(cache=True)
def _inside(x, F, xL, FL, sL, xU, FU, sU):
    e1 = curve_value(x, xL, FL, sL)
    e2 = curve_value(x, xU, FU, sU)
    return min(e1, e2) < F < max(e1, e2)


@njit(cache=True)
def _top_force(x, s, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU):
    """The force at ``x`` of the stack ``s``'s top branch, clipped into the band (the core's ``F``)."""
    n = int(s[2])
    e1 = curve_value(x, xL, FL, sL)
    e2 = curve_value(x, xU, FU, sU)
    lo, hi = min(e1, e2), max(e1, e2)
    if n == 1:
        return lo if s[5] < 0.0 else hi
    i = 3 + 3 * (n - 1)
    return min(max(branch_force(x, s[i], s[i + 1], s[i + 2], A, lam, A2, lam2, B), lo), hi)


@njit(cache=True)
def _edge_ahead(x_tp, F_tp, d, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU):
    """``d·x`` [m] a little short of where the branch from ``(x_tp, F_tp)`` leaves the band."""
    step = lam
    inside = 0.0
    while True:
        x = x_tp + d * step
        if not _inside(x, branch_force(x, x_tp, F_tp, d, A, lam, A2, lam2, B), xL, FL, sL, xU, FU, sU):
            break
        inside = step
        step *= 2.0
        if step > 1e3:
            return _FAR
    outside = step
    for _ in range(200):
        middle = 0.5 * (inside + outside)
        if middle == inside or middle == outside:
            break
        x = x_tp + d * middle
        if _inside(x, branch_force(x, x_tp, F_tp, d, A, lam, A2, lam2, B), xL, FL, sL, xU, FU, sU):
            inside = middle
        else:
            outside = middle
    return d * x_tp + inside - _EDGE_MARGIN


@njit(cache=True)
def _chain(out, at, s, n, flag, d, levels, first):
    """Write one chain into ``out[at:]``: the branches ``(x_tp, F_tp)`` of levels ``first..L`` of
    the stack ``s`` (``n`` entries, top direction ``d``), then its closure points ``c_1..c_L``."""
    branches = np.empty((levels + 1, 2))
    closures = np.empty(levels)
    branches[0, 0], branches[0, 1] = s[3 + 3 * (n - 1)], s[4 + 3 * (n - 1)]
    if n == 1:
        branches[0, 0], branches[0, 1] = -d * _FAR, 0.0
    reachable = True
    for m in range(1, levels + 1):
        count = n - 2 * (m - 1)  # entries while the m-th closure is tested (the core's loop)
        reachable = reachable and count >= 3 and not (count == 3 and flag != 0.0)
        if reachable:
            closures[m - 1] = s[3 + 3 * (count - 2)]
            below = count - 3
            if below >= 1:
                branches[m, 0], branches[m, 1] = s[3 + 3 * below], s[4 + 3 * below]
            else:
                branches[m, 0], branches[m, 1] = -d * _FAR, 0.0
        else:
            closures[m - 1] = d * _FAR
            branches[m, 0], branches[m, 1] = -d * _FAR, 0.0
    for m in range(first, levels + 1):
        out[at], out[at + 1] = branches[m, 0], branches[m, 1]
        at += 2
    for m in range(levels):
        out[at] = closures[m]
        at += 1
    return at, closures[0]


@njit(cache=True)
def _published(s, levels, x_prev, F_prev, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU):
    """``(values, next event)`` of the stack ``s`` committed at ``x_prev``: the values
    ``[d, forward chain, reversed chain]`` and ``d·x`` of the forward closure point or of the
    band's edge ahead, whichever comes first."""
    out = np.empty(1 + 2 * (levels + 1) + levels + 2 * levels + levels)
    n = int(s[2])
    d = s[3 + 3 * (n - 1) + 2]
    out[0] = d
    at, c1 = _chain(out, 1, s, n, s[3], d, levels, 0)
    # the stack with (x_prev, F_prev) pushed, as the core law's reversal does it
    pushed = s.copy()
    n_pushed = push_turning_point(pushed, n, x_prev, F_prev, -d)
    _chain(out, at, pushed, n_pushed, pushed[3], -d, levels, 1)
    event = d * c1
    m = int(s[2])
    if m > 1:
        i = 3 + 3 * (m - 1)
        event = min(event, _edge_ahead(s[i], s[i + 1], d, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU))
    return out, event


@njit(cache=True)
def _commit(x, x_prev, stack, levels, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU):
    """The core law's step to ``x`` from the stack committed at ``x_prev``.

    Returns ``(what, new stack, values, next event)``: ``what`` is 0 when only ``x_prev``
    changed (``values`` then empty), 1 when the stack changed in the same direction (a closed
    loop, the envelope reached), 2 at a reversal; values and event as :func:`_published`.
    """
    s = stack.copy()
    s[0] = x_prev
    s[1] = _top_force(x_prev, s, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU)
    F, new = masing_step(x, s, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU)
    changed = False
    for j in range(2, s.size):
        if new[j] != s[j]:
            changed = True
            break
    if not changed:
        return 0, new, np.empty(0), 0.0
    values, event = _published(new, levels, x, F, A, lam, A2, lam2, B, xL, FL, sL, xU, FU, sU)
    n_old, n_new = int(s[2]), int(new[2])
    turned = new[3 + 3 * (n_new - 1) + 2] != s[3 + 3 * (n_old - 1) + 2]
    return (2 if turned else 1), new, values, event


class CompiledMasing(CompiledSpring):
    """The compiled force of one Masing spring and the history it reads (module notes).

    Offers the interface the connector's registry uses for compiled springs: :attr:`hot`
    (``[d·x_prev, d, next event]``), :attr:`set_x_prev`, :meth:`commit_event`, :meth:`reader`,
    :meth:`publish_from_state` and :attr:`state` (the core law's state vector).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spring : LeafSpring
        The connector; its law is a :class:`~exleaf.laws.masing.Masing`.
    s0 : array_like
        Initial law state.
    read_output : callable
        Reads the connector's deflection output (explicit solvers).
    uid : int
        Unique number for the symbol names of this spring.
    turned, kinked : int
        What :meth:`commit_event` returns at a turning point and where the branch changed
        otherwise (a closed loop, the envelope reached): the registry's flags.
    """

    def __init__(self, mbs, spring, s0, read_output, uid: int, turned: int, kinked: int):
        law = spring.law
        p = law.params
        band = EPLS(p.band)
        steepest = max(float(np.max(band.constants.sL)), float(np.max(band.constants.sU)))
        if p.reversal_stiffness < steepest * (1.0 - 1e-9):
            raise ExleafError(
                f"the compiled Masing connector needs reversal_stiffness >= the envelopes' steepest "
                f"slope ({steepest:.6g} N/m), got {p.reversal_stiffness:.6g} N/m: use the Python connector"
            )
        esym = exu.symbolic
        self.law = law
        self._args = law.kernel_args
        self._turned, self._kinked = turned, kinked
        self._levels = (p.depth - 1) // 2
        name = f"exleafMasing{uid}"
        self.x_prev_symbol = esym.Real(f"{name}xprev", 0.0)
        self.set_x_prev = self.x_prev_symbol.SetValue
        size = 1 + 6 * self._levels + 2
        self._chunks = [(i, min(i + _VECTOR, size)) for i in range(0, size, _VECTOR)]
        self._vectors = [esym.Vector(f"{name}v{j}", [0.0] * (b - a)) for j, (a, b) in enumerate(self._chunks)]
        self._set_vectors = [v.SetVector for v in self._vectors]
        self._shown = [None] * len(self._chunks)
        self.hot = [0.0, 1.0, _FAR, self.set_x_prev]
        self.publish_from_state(s0)
        self._install(mbs, spring, read_output, lambda x, t: self._expression(x, band))

    # -- the expression ---------------------------------------------------------------------------
    def _expression(self, x, band):
        esym = exu.symbolic
        ite = esym.IfThenElse
        A, lam, A2, lam2, B = self._args[:5]
        loading, unloading = symbolic_envelopes(band)
        L = self._levels
        v = [vec[i] for vec, (a, b) in zip(self._vectors, self._chunks) for i in range(b - a)]
        d = v[0]
        forward = [(v[1 + 2 * m], v[2 + 2 * m]) for m in range(L + 1)]
        at = 1 + 2 * (L + 1)
        forward_closures = v[at : at + L]
        at += L
        reversed_branches = [(v[at + 2 * m], v[at + 1 + 2 * m]) for m in range(L)]
        reversed_closures = v[at + 2 * L : at + 3 * L]
        x_prev = self.x_prev_symbol

        def clip(F, x):
            e1, e2 = loading(x), unloading(x)
            return esym.min(esym.max(F, esym.min(e1, e2)), esym.max(e1, e2))

        def branch(x, x_tp, F_tp, direction):
            # exleaf.laws.masing.masing_step's branch force; u written out (no shared subexpressions)
            def u():
                return direction * (x - x_tp)

            R = A * (1.0 - esym.exp(u() * (-1.0 / lam))) + B * u()
            if A2 > 0.0:
                R = R + A2 * (1.0 - esym.exp(u() * (-1.0 / lam2)))
            return F_tp + direction * R

        def chain(x, direction, branches, closures, m=0):
            here = branch(x, *branches[m], direction)
            if m == len(closures):
                return here
            return ite(direction * (x - closures[m]) >= 0.0, chain(x, direction, branches, closures, m + 1), here)

        back = -1.0 * d
        F_prev = clip(branch(x_prev, *forward[0], d), x_prev)
        turned = chain(x, back, [(x_prev, F_prev)] + reversed_branches, reversed_closures)
        return clip(ite((x - x_prev) * d < 0.0, turned, chain(x, d, forward, forward_closures)), x)

    # -- publishing -------------------------------------------------------------------------------
    def publish_from_state(self, state) -> None:
        """Publish the Masing state ``[x_prev, F_prev, n, (x_i, F_i, d_i)...]``."""
        self._stack = np.array(state, dtype=float)
        x_prev = float(self._stack[0])
        values, event = _published(self._stack, self._levels, x_prev, float(self._stack[1]), *self._args)
        self._publish(x_prev, values, event)

    def _publish(self, x_prev: float, values, event: float) -> None:
        values = values.tolist()
        for j, (a, b) in enumerate(self._chunks):
            part = values[a:b]
            if part != self._shown[j]:
                self._set_vectors[j](part)
                self._shown[j] = part
        d = values[0]
        self.hot[0], self.hot[1], self.hot[2] = d * x_prev, d, event
        self.set_x_prev(x_prev)

    # -- committing -------------------------------------------------------------------------------
    @property
    def x_prev(self) -> float:
        """The last committed deflection [m]."""
        return self.hot[1] * self.hot[0]

    @property
    def state(self) -> np.ndarray:
        """The committed law state (the core law's vector)."""
        s = self._stack.copy()
        s[0] = self.x_prev
        s[1] = _top_force(s[0], s, *self._args)
        return s

    def commit_event(self, x: float, ahead: float) -> int:
        """Commit ``x`` (``ahead = d·x``) when it did not simply move on along the branch.

        The core law's step from the committed state (:func:`_commit`, one compiled call); if
        only ``x_prev`` changed (a step into the margin before the band's edge) it is published
        alone, else the chains.

        Returns
        -------
        int
            The turning-point flag at a reversal, the kink flag when a loop closed or the
            force reached the envelope, else 0.
        """
        hot = self.hot
        if ahead == hot[0]:
            return 0
        what, new, values, event = _commit(x, self.x_prev, self._stack, self._levels, *self._args)
        if what == 0:
            hot[0] = ahead
            self.set_x_prev(x)
            return 0
        self._stack = new
        self._publish(x, values, event)
        return self._turned if what == 2 else self._kinked


__all__ = ["CompiledMasing", "can_compile_masing"]
