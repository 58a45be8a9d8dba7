"""Compiled connectors of the network springs with one hidden layer: the rate-independent
network (:class:`~exleaf.laws.network.TurningPointNetwork`, :class:`CompiledNetwork`) and the
velocity network (:class:`~exleaf.laws.network.VelocityNetwork`, :class:`CompiledVelocityNetwork`).

The pattern is that of the compiled EPLS connector (:mod:`exleaf.exudyn.compiled_epls`), on the
base of :mod:`exleaf.exudyn.compiled_base`: a
symbolic (C++) force expression reads named ``exudyn.symbolic.Real`` s, and the registry's
post-step function, which Exudyn calls for accepted steps only, commits the history.

The forward pass the expression evaluates, and the polynomial windows that stand for it, are in
:mod:`exleaf.exudyn.network_windows`.

What the post-step commits
--------------------------
The state of the law is the branch ``(x_tp, F_tp, d)`` and the extreme ``x_ext`` reached on it
(the force there is the branch's, so it needs no symbol).  Each accepted step: the deflection
moved on along the branch (the usual step, done by the registry's fast path: publish
``x_ext``), or moved back by no more than the reversal tolerance (nothing changes), or passed
the window's end (:meth:`CompiledNetwork.commit_event`: fit the next window), or reversed (the
branch leaving ``(x_ext, F(x_ext))`` is published with its first window).  Within a step the
expression itself handles a reversal: if ``d·(x − x_ext) < −tol`` it evaluates the branch that
leaves ``(x_ext, F(x_ext))``, with ``B_j`` and ``C`` written out as expressions of ``x_ext``.
This is :func:`exleaf.laws.network._tp_force` step for step.

Newton iterations
-----------------
The network's stiffness varies all along a branch, so modified Newton with an old Jacobian
needs about two iterations per step (1.86 in the bench vehicle).  Where the polynomial's slope
has changed by :data:`STIFFNESS_CHANGE` since the last such point (found when the window is
fitted) the post-step function reports a kink, and the registry asks for a new Jacobian under
its usual spacing rule: about 1.2 iterations per step in the bench vehicle.

What it costs
-------------
The rate-independent connector's post-step and commits cost about what the compiled EPLS
connector's do; the rest is its Newton iterations (the polynomial's slope varies along a
branch) and the Python calls at kinks and at window ends.  The figures, and how to re-measure
them (``python benchmarks/network_connector_cost.py``), are on the adapter page
(``docs/exudyn_adapter.md``, "Measured costs").

The velocity network
--------------------
Its state (the last ``w`` displacements and times) changes every step, so every accepted step
publishes it: one named Vector ``[x_1, t_1, P, U, t_next]`` (the last sample, the sum ``P`` of
the committed differences, the last input ``U`` for an evaluation at ``t_1`` itself, the
predicted end of the next step) and two named Reals ``k = 1/(t_next − t_1)`` and
``m = P − k·x_1`` (:class:`CompiledVelocityNetwork`); with fixed steps ``k`` is ``1/h`` to
round-off and is published once per solve, with each neuron's slope ``a_j + c_j·k`` in ``x``
(so that the neuron's argument is ``A_j·x + c_j·m + e_j``, the fewest nodes).  At ``t = t_next``
the expression's velocity input is the line ``k·x + m``; Exudyn's expression trees share no subexpression (one
referenced 100 times costs as 100 copies), so writing ``(x − x_1)/(t − t_1) + P`` into every
neuron cost twice the nodes.  With fixed steps the prediction is exact and every evaluation
takes the short form; otherwise the general form is evaluated, with the same result up to
round-off.  The velocity input makes the stiffness drift from step to step, so the connector
asks for a Jacobian every :data:`VELOCITY_JACOBIAN_STEPS` steps.  This network is stiff in its
velocity input (at a step of 0.1 ms a change of the deflection by 1e-7 m moves a neuron's
argument by about 0.5 in the bench's network), so Newton needs about two iterations per step
whatever the Jacobian: most of what the connector costs.  The recurrent pair is not compiled:
its second hidden layer would reference every first-layer neuron once per second-layer neuron,
which without shared subexpressions costs more than the Python function.
"""

from __future__ import annotations

from collections import deque

import exudyn as exu
import numpy as np

from ..laws.network import TurningPointNetwork, VelocityNetwork
from .compiled_base import CompiledSpring
from .network_windows import WINDOW_DEGREE, NetworkAlgebra, hidden_layer, polynomial_slope, stiffness_changes, symbolic_force

#: Farther than any deflection [m]: nothing ahead (the registry's fast path compares ``d·x``
#: against it), or as the end of a window, negated, no window.
_FAR = 1e30
#: Relative change of the tangent stiffness along a branch that counts as a kink (a new
#: Jacobian): with a Jacobian about that much off, modified Newton starts to need a second
#: iteration per step.  In the bench vehicle 0.01, 0.02 and 0.03 cost within 3 % of each other
#: (fewer iterations against more kinks, each one a Python call).
STIFFNESS_CHANGE = 0.02
#: Points of a window at which the slope of its polynomial is checked for such changes.
_SEARCH_POINTS = 32
#: Steps between the Jacobians a velocity network asks for (the registry grants one only when
#: the last was at least ``JACOBIAN_SIGNAL_MIN_GAP`` steps back): in the bench vehicle 10 to 15
#: saved Newton iterations against 30 and 60 (fewer Jacobians), at about equal cost for 10 and 15.
VELOCITY_JACOBIAN_STEPS = 15
#: Window widths, in fractions of the training range: the first, the widest, and how much
#: wider than the last one the next is tried (it is halved until the polynomial fits).
_WINDOW_FIRST, _WINDOW_WIDEST, _WINDOW_GROWTH, _WINDOW_HALVINGS = 1 / 64, 1 / 8, 1.25, 12


def can_compile(law) -> bool:
    """True for laws this module compiles: rate-independent and velocity networks with one hidden layer."""
    return isinstance(law, (TurningPointNetwork, VelocityNetwork)) and len(law.net.sizes) == 3


def compiled_network(mbs, spring, s0, read_output, uid: int, turned: int, kinked: int):
    """The compiled force of a network spring (one that :func:`can_compile`): :class:`CompiledNetwork`
    or :class:`CompiledVelocityNetwork`."""
    if isinstance(spring.law, VelocityNetwork):
        return CompiledVelocityNetwork(mbs, spring, s0, read_output, uid, kinked)
    return CompiledNetwork(mbs, spring, s0, read_output, uid, turned, kinked)


class CompiledNetwork(CompiledSpring):
    """The compiled force of one rate-independent network spring and the history it reads.

    Offers the interface the connector's registry uses for compiled springs: :attr:`hot`
    (``[d·x_ext, d, next event]``, so that the registry's fast path commits a step that moves on
    along the branch), :attr:`set_x_prev` (publishes ``x_ext``), :meth:`commit_event`,
    :meth:`reader`, :meth:`publish_from_state` and :attr:`state`.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spring : LeafSpring
        The connector; its law is a :class:`TurningPointNetwork`.
    s0 : array_like
        Initial law state ``[x_ext, F_ext, x_tp, F_tp, d, c]``.
    read_output : callable
        Reads the connector's deflection output (explicit solvers).
    uid : int
        Unique number for the symbol names of this spring.
    turned, kinked : int
        What :meth:`commit_event` returns at a turning point and where the stiffness has
        changed (the registry's flags).
    """

    def __init__(self, mbs, spring, s0, read_output, uid: int, turned: int, kinked: int):
        esym = exu.symbolic
        self.law = spring.law
        self.algebra = NetworkAlgebra(spring.law)
        self._turned, self._kinked = turned, kinked
        n = self.algebra.a.size
        name = f"exleafNetwork{uid}"
        self.x_ext_symbol = esym.Real(f"{name}xext", 0.0)
        self.d_symbol = esym.Real(f"{name}d", 1.0)
        self.C_symbol = esym.Real(f"{name}C", 0.0)
        self.B_symbols = tuple(esym.Real(f"{name}B{j}", 0.0) for j in range(n))
        self._degree = WINDOW_DEGREE
        self.window_symbols = (
            tuple(esym.Real(f"{name}P{k}", 0.0) for k in range(self._degree + 1)),
            esym.Real(f"{name}m", 0.0),
            esym.Real(f"{name}end", -_FAR),
            esym.Real(f"{name}clip", 1.0),
        )
        P, m, end, must_clip = self.window_symbols
        self._set_window = (tuple(s.SetValue for s in P), m.SetValue, end.SetValue, must_clip.SetValue)
        self._set_B = tuple(s.SetValue for s in self.B_symbols)
        self.set_x_prev = self.x_ext_symbol.SetValue
        self.hot = [0.0, 1.0, _FAR, self.set_x_prev]
        self._rel = STIFFNESS_CHANGE
        self.publish_from_state(s0)
        force = symbolic_force(self.algebra, self.x_ext_symbol, self.d_symbol, self.B_symbols, self.C_symbol, self.window_symbols)
        self._install(mbs, spring, read_output, lambda x, t: force(x))

    def set_branch(self, x_tp: float, F_tp: float, d: float) -> None:
        """Publish the branch leaving ``(x_tp, F_tp)`` in direction ``d``."""
        self.branch = (float(x_tp), float(F_tp), float(d))
        self._B, self._C = self.algebra.branch(x_tp, F_tp)
        for set_value, value in zip(self._set_B, self._B.tolist()):
            set_value(value)
        self.C_symbol.SetValue(self._C)
        self.d_symbol.SetValue(float(d))
        self.hot[1] = float(d)
        self._c = F_tp - self.law.net.eval_one(np.array([x_tp, 0.0, F_tp]))  # as the core law has it

    def publish_from_state(self, state) -> None:
        """Publish the law state ``[x_ext, F_ext, x_tp, F_tp, d, c]``."""
        x_ext, _, x_tp, F_tp, d, _ = (float(v) for v in state)
        self._width = _WINDOW_FIRST * self.algebra.span  # windows as in the first solve
        self.set_branch(x_tp, F_tp, d)
        self._move_to(x_ext)

    def _move_to(self, x: float) -> None:
        """``x`` is the new extreme of a new branch: publish it and fit the window that starts there."""
        self.hot[0] = self.hot[1] * x
        self.set_x_prev(x)
        self._k_ref = None
        self._next_window(x)

    def _next_window(self, x: float) -> None:
        """Publish the polynomial of the branch ahead of the extreme ``x`` (from the point behind it
        where a reversal begins), as wide as it fits to :data:`~exleaf.exudyn.network_windows.WINDOW_TOLERANCE`, and find the
        points in it where the stiffness has changed by :data:`STIFFNESS_CHANGE` (only a hint
        for the Jacobians: the polynomial's slope will do)."""
        d = self.hot[1]
        start = x - d * self.algebra.tol
        width = self._width
        for _ in range(_WINDOW_HALVINGS):
            fits, P, m, clipped = self.algebra.window(start, start + d * width, self._degree, self._B, self._C)
            if fits:
                break
            width *= 0.5
        set_P, set_m, set_end, set_clip = self._set_window
        if not fits:  # the expression evaluates the network itself up to the next try
            self._window_end = d * start + self._width
            set_end(-_FAR)
            self._kinks = []
            self.hot[2] = self._window_end
            return
        for set_value, value in zip(set_P, P.tolist()):
            set_value(value)
        set_m(m)
        set_clip(0.0 if clipped else 1.0)
        self._window_end = end = d * start + width
        set_end(end)
        self._width = min(width * _WINDOW_GROWTH, _WINDOW_WIDEST * self.algebra.span)
        if self._k_ref is None:  # a new branch: the stiffness at its start
            self._k_ref = polynomial_slope(P, x - m)
        kinks, self._k_ref = stiffness_changes(P, m, x, d, end, self._k_ref, self._rel, _SEARCH_POINTS)
        self._kinks = kinks.tolist()
        self.hot[2] = self._kinks[-1] if self._kinks else end

    @property
    def x_ext(self) -> float:
        return self.hot[1] * self.hot[0]

    @property
    def state(self):
        """The committed law state ``[x_ext, F_ext, x_tp, F_tp, d, c]`` (``c`` as the core law has it)."""
        x_tp, F_tp, d = self.branch
        x_ext = self.x_ext
        return [x_ext, self.algebra.force(x_ext, self._B, self._C), x_tp, F_tp, d, self._c]

    def commit_event(self, x: float, ahead: float) -> int:
        """Commit ``x`` (``ahead = d·x``) when it did not simply move on along the branch.

        The usual step (``x`` beyond ``x_ext`` along the branch, short of the next event) is done
        by the registry's post-step function itself.  Here: past the end of the window (a new one
        is fitted), past the point where the stiffness has changed by :data:`STIFFNESS_CHANGE`
        (the registry's kink flag: a new Jacobian saves the second Newton iteration of every
        step from here on), or past the end of a search that found none (no flag); no motion or a
        step back within the reversal tolerance changes nothing (0); a larger step back is a
        reversal at ``x_ext`` (the turning-point flag).
        """
        hot = self.hot
        if ahead > hot[0]:
            hot[0] = ahead
            self.set_x_prev(x)
            kinks = self._kinks
            flag = 0
            while kinks and kinks[-1] <= ahead:
                kinks.pop()
                flag = self._kinked
            if ahead >= self._window_end:
                self._next_window(x)
            else:
                hot[2] = kinks[-1] if kinks else self._window_end
            return flag
        if ahead == hot[0] or hot[1] * (x - self.x_ext) >= -self.algebra.tol:
            return 0
        x_tp = self.x_ext
        self.set_branch(x_tp, self.algebra.force(x_tp, self._B, self._C), -hot[1])
        self._move_to(x)
        return self._turned


class CompiledVelocityNetwork(CompiledSpring):
    """The compiled force of one velocity-input network spring (:class:`VelocityNetwork`).

    The smoothed velocity of the law is ``u = ((x − x_1)/(t − t_1) + P)/w`` with ``x_1, t_1`` the
    last committed sample and ``P`` the sum of the ``w − 1`` committed backward differences
    before it, and the network is ``δ + Σ_j g_j·tanh(a_j·x + c_j·(w·u) + e_j)`` with the input
    scaling folded into the constants.  The whole state changes every step, so every step goes
    through :meth:`commit_event` (:attr:`hot` is set so that the registry's fast path never
    applies), and the data node keeps its initial state: read the state from :attr:`state`.

    Published after every accepted step:

    - a named Vector ``[x_1, t_1, P, U, t_next]``: the sample, the sum of differences, the last
      input ``U`` (for an evaluation at ``t_1`` itself, such as a sensor read after the
      post-step) and the time the next step is predicted to end at (:meth:`start_solve`);
    - two named Reals ``k = 1/(t_next − t_1)`` [1/s] and ``m = P − k·x_1`` [m/s], so that at
      ``t = t_next`` the input is ``w·u = k·x + m``; with ``k`` (when it changes) one named
      Real per neuron, its slope ``A_j = a_j + c_j·k`` [1/m].

    The expression evaluates, at ``t = t_next`` (every evaluation of a fixed-step solve),
    ``g_j·tanh(A_j·x + c_j·m + e_j)`` per neuron: about a dozen expression nodes
    where the general form, ``(x − x_1)/(t − t_1) + P`` written out in every neuron (Exudyn's
    expression trees share no subexpression), takes about twice as many.  At any other time
    (adaptive steps, explicit stages, a rejected step) it evaluates that general form, at
    ``t = t_1`` the input ``U``.  Both are the law's arithmetic up to round-off.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spring : LeafSpring
        The connector; its law is a :class:`VelocityNetwork` with one hidden layer.
    s0 : array_like
        Initial law state ``[x_1 .. x_w, t_1 .. t_w]`` (deflections [m], times [s]).
    read_output : callable
        Reads the connector's deflection output (explicit solvers).
    uid : int
        Unique number for the symbol names of this spring.
    kinked : int
        What :meth:`commit_event` returns when it asks for a Jacobian (the registry's flag).
    """

    def __init__(self, mbs, spring, s0, read_output, uid: int, kinked: int):
        esym = exu.symbolic
        self._kinked = kinked
        self._step_cell = [1]  # steps to the next Jacobian signal
        self._P_cell = [0.0]  # the sum of the committed differences
        self._k_cell = [None]  # the published k (published again only when it changes)
        self._jacobian_steps = VELOCITY_JACOBIAN_STEPS
        law = spring.law
        net = law.net
        self.law = law
        self.window = w = law.velocity_window
        W, b, v, b_out, alpha, beta = hidden_layer(net)
        a = (W[:, 0] * alpha[0]).tolist()
        c = (W[:, 1] * alpha[1] / w).tolist()
        e = (b + W @ beta).tolist()
        half_span = 0.5 * (net.output_max - net.output_min)
        g = (half_span * v).tolist()
        delta = net.output_min + half_span * (b_out + 1.0)
        name = f"exleafVelocityNetwork{uid}"
        self.history_symbol = esym.Vector(f"{name}history", [0.0, 0.0, 0.0, 0.0, -_FAR])
        self.k_symbol = esym.Real(f"{name}k", 0.0)
        self.m_symbol = esym.Real(f"{name}m", 0.0)
        # per neuron the slope a_j + c_j·k of its argument in x at t = t_next (published with k)
        self._a, self._c = a, c
        self.slope_symbols = [esym.Real(f"{name}A{j}", 0.0) for j in range(len(a))]
        self._set_history = self.history_symbol.SetVector
        self._set_k = self._publish_k
        self._set_m = self.m_symbol.SetValue
        self.set_x_prev = None  # never called: the fast path never applies
        self.hot = [_FAR, 1.0, -_FAR, None]
        #: the time of the post-step in progress [s] (the registry's clock, :meth:`start_solve`)
        self._clock = [0.0]
        self._schedule = None
        self.publish_from_state(s0)
        V, m = self.history_symbol, self.m_symbol

        def neurons(argument):
            F = g[0] * esym.tanh(argument(0))
            for j in range(1, len(a)):
                F = F + g[j] * esym.tanh(argument(j))
            return F + delta

        A = self.slope_symbols

        def force(x, t):
            def at_next(j):  # k·x + m is w·u at t = t_next: a_j·x + c_j·(k·x + m) + e_j
                if c[j] == 0.0:
                    return a[j] * x + e[j]
                return A[j] * x + c[j] * m + e[j]

            general = neurons(lambda j: a[j] * x + c[j] * ((x - V[0]) / (t - V[1]) + V[2]) + e[j])
            at_sample = neurons(lambda j: a[j] * x + c[j] * V[3] + e[j])
            return esym.IfThenElse(t == V[4], neurons(at_next), esym.IfThenElse(t > V[1], general, at_sample))

        self._install(mbs, spring, read_output, force)

    def _publish_k(self, k: float) -> None:
        """Publish ``k`` [1/s] and the neurons' slopes ``a_j + c_j·k`` [1/m] that go with it."""
        self.k_symbol.SetValue(k)
        for symbol, a, c in zip(self.slope_symbols, self._a, self._c):
            symbol.SetValue(a + c * k)

    def start_solve(self, clock, settings) -> None:
        """At the first post-step of a solve: read the time of the post-step from ``clock[0]``
        [s], and predict step ends from ``settings`` (Exudyn's simulation settings, or None):
        with fixed steps Exudyn ends step ``n`` at ``start + n·h``; otherwise (adaptive steps,
        static solves) the next step is taken to be as long as the last one."""
        self._clock = clock
        self._schedule = None
        if settings is not None:
            ti = settings.timeIntegration
            if not ti.adaptiveStep and ti.numberOfSteps > 0 and ti.endTime > ti.startTime:
                h = (ti.endTime - ti.startTime) / ti.numberOfSteps
                self._schedule = (float(ti.startTime), h, 1.0 / h)
        self._make_commit()

    def _next_time(self, t: float, t_last: float) -> float:
        """The predicted end [s] of the step after the one that ended at ``t`` (the one before
        ended at ``t_last``); any guess is exact, a good one saves the general expression."""
        if self._schedule is not None:
            t0, h, inverse = self._schedule
            return t0 + (round((t - t0) * inverse) + 1) * h
        return t + (t - t_last) if t > t_last else t + 1.0

    def publish_from_state(self, state) -> None:
        """Publish the law state ``[x_1 .. x_w, t_1 .. t_w]`` (at rest there, as after a solve's start)."""
        w = self.window
        state = [float(v) for v in state]
        xs, ts = state[:w], state[w:]
        diffs = [(xs[k] - xs[k + 1]) / (ts[k] - ts[k + 1]) if ts[k] - ts[k + 1] > 0.0 else 0.0 for k in range(w - 1)]
        self._xs, self._ts = deque(xs, maxlen=w), deque(ts, maxlen=w)
        self._diffs = deque(diffs, maxlen=max(w - 1, 1))
        if w == 1:  # no committed differences: the input is the last difference alone
            self._diffs.clear()
        # at the time of the last sample the law sees these differences only
        P = sum(self._diffs)
        self._publish(P, P, self._next_time(ts[0], ts[1] if w > 1 else ts[0] - 1.0))
        self._make_commit()

    def _publish(self, P: float, last_input: float, t_next: float) -> None:
        self._P_cell[0] = P
        x1, t1 = self._xs[0], self._ts[0]
        k = 1.0 / (t_next - t1)
        self._set_history((x1, t1, P, last_input, t_next))
        self._k_cell[0] = k
        self._set_k(k)
        self._set_m(P - k * x1)

    @property
    def state(self):
        """The committed law state ``[x_1 .. x_w, t_1 .. t_w]``."""
        return list(self._xs) + list(self._ts)

    def commit_event(self, x: float, ahead: float) -> int:
        """Commit the accepted sample ``(x, t)`` (``t`` the registry's clock): shift the state as
        the core law does, publish it; the registry's kink flag every
        :data:`VELOCITY_JACOBIAN_STEPS` steps, else 0.  (Replaced per instance by the closure of
        :meth:`_make_commit`, the same steps with fewer look-ups.)"""
        return self._make_commit()(x, ahead)

    def _make_commit(self):
        """``commit_event`` as a closure over this spring's state (it runs after every accepted
        step), installed as the instance's ``commit_event``; made again when the state or the
        clock is replaced."""
        clock, schedule = self._clock, self._schedule
        xs, ts, diffs = self._xs, self._ts, self._diffs
        P_cell, steps, k_cell = self._P_cell, self._step_cell, self._k_cell
        set_history, set_k, set_m = self._set_history, self._set_k, self._set_m
        kinked, jacobian_steps, shift_diffs = self._kinked, self._jacobian_steps, self.window > 1
        t0, h, inverse = schedule if schedule is not None else (0.0, 0.0, 0.0)

        def commit_event(x, ahead):
            t = clock[0]
            t_last = ts[0]
            dt = t - t_last
            if dt <= 0.0:  # no time has passed: the core law keeps its state
                return 0
            d = (x - xs[0]) / dt
            last_input = d + P_cell[0]
            xs.appendleft(x)
            ts.appendleft(t)
            if shift_diffs:
                diffs.appendleft(d)
            P_cell[0] = P = sum(diffs)
            if h:  # fixed steps: t_next − t is h to round-off, and k = 1/h is published once
                t_next = t0 + (round((t - t0) * inverse) + 1) * h
                k = inverse
            else:
                t_next = t + dt
                k = 1.0 / dt
            set_history((x, t, P, last_input, t_next))
            if k != k_cell[0]:
                k_cell[0] = k
                set_k(k)
            set_m(P - k * x)
            # the stiffness through the velocity input drifts from step to step: a Jacobian every
            # few steps saves Newton iterations (the first one was taken at rest, without it)
            steps[0] -= 1
            if steps[0] <= 0:
                steps[0] = jacobian_steps
                return kinked
            return 0

        self.commit_event = commit_event
        return commit_event
