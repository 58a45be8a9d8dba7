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
Measured in the bench vehicle (``python benchmarks/network_connector_cost.py --rounds 5``, three
runs; CPU time, native spring 1.0 µs per step): the 3-15-1 2.56-2.82× native, against 3.1-3.5×
with the network in every evaluation (the expression before windows) and 26-30× for the Python
force function; the number of neurons hardly matters any more (3-1-1 2.2-2.4×, 3-30-1 2.7-2.85×).
The post-step, fits and commits with a trivial expression cost 2.2-2.3× (EPLS elastic-linear
2.1× in all); the rest is the 1.24 Newton iterations per step (an iteration costs about 0.75 µs
here) and the Python calls at kinks and at window ends.

The velocity network
--------------------
Its state (the last ``w`` displacements and times) changes every step, so the post-step
publishes four Reals per step: the last sample ``x_1, t_1``, the sum ``P`` of the committed
differences and the last input (for an evaluation at ``t_1`` itself, such as a sensor read
after the post-step).  The expression evaluates ``(x − x_1)/(t − t_1) + P`` inside every neuron
(Exudyn's expression trees do not share a subexpression: one referenced 100 times cost as 100
copies), and the velocity input makes the stiffness drift from step to step, so it asks for
a Jacobian every :data:`VELOCITY_JACOBIAN_STEPS` steps (3.9 Newton iterations per step without,
2.1 with).  The 2-15-1 costs about 8× native against 25× in Python.  The recurrent pair is not
compiled: its second hidden layer would reference every first-layer neuron once per
second-layer neuron, which without shared subexpressions costs more than the Python function.
"""

from __future__ import annotations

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
#: Steps between the Jacobians a velocity network asks for.
VELOCITY_JACOBIAN_STEPS = 30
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
        self.hot = [0.0, 1.0, _FAR]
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
    before it; these three are published after every accepted step, and the network is
    ``δ + Σ_j g_j·tanh(a_j·x + c_j·(w·u) + e_j)`` with the input scaling folded into the
    constants.  The whole state changes every step, so every step goes through
    :meth:`commit_event` (:attr:`hot` is set so that the registry's fast path never applies),
    and the data node keeps its initial state: read the state from :attr:`state`.
    """

    def __init__(self, mbs, spring, s0, read_output, uid: int, kinked: int):
        esym = exu.symbolic
        self._kinked = kinked
        self._steps = 1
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
        self.x1_symbol = esym.Real(f"exleafVelocityNetwork{uid}x1", 0.0)
        self.t1_symbol = esym.Real(f"exleafVelocityNetwork{uid}t1", 0.0)
        self.P_symbol = esym.Real(f"exleafVelocityNetwork{uid}P", 0.0)
        self.U_symbol = esym.Real(f"exleafVelocityNetwork{uid}U", 0.0)
        self.set_x_prev = self.x1_symbol.SetValue
        self.hot = [_FAR, 1.0, -_FAR]
        self.publish_from_state(s0)
        x1, t1, P, U = self.x1_symbol, self.t1_symbol, self.P_symbol, self.U_symbol

        def force(x, t):
            # w times the velocity input; at the time of the last sample (a sensor read after the
            # post-step, or the first call) that sample's own
            dt = t - t1
            u = esym.IfThenElse(dt > 0.0, (x - x1) / dt + P, U)
            F = g[0] * esym.tanh(a[0] * x + c[0] * u + e[0])
            for j in range(1, len(a)):
                F = F + g[j] * esym.tanh(a[j] * x + c[j] * u + e[j])
            return F + delta

        self._install(mbs, spring, read_output, force)

    def publish_from_state(self, state) -> None:
        """Publish the law state ``[x_1 .. x_w, t_1 .. t_w]`` (at rest there, as after a solve's start)."""
        w = self.window
        state = [float(v) for v in state]
        self._xs, self._ts = state[:w], state[w:]
        self._diffs = [
            (self._xs[k] - self._xs[k + 1]) / (self._ts[k] - self._ts[k + 1]) if self._ts[k] - self._ts[k + 1] > 0.0 else 0.0 for k in range(w - 1)
        ]
        self._publish(sum(self._diffs))  # at the time of the last sample the law sees these only

    def _publish(self, last_input: float) -> None:
        self._P = sum(self._diffs)
        self.x1_symbol.SetValue(self._xs[0])
        self.t1_symbol.SetValue(self._ts[0])
        self.P_symbol.SetValue(self._P)
        self.U_symbol.SetValue(last_input)

    @property
    def state(self):
        """The committed law state ``[x_1 .. x_w, t_1 .. t_w]``."""
        return self._xs + self._ts

    def commit_event(self, x: float, ahead: float) -> int:
        """Commit the accepted sample ``(x, t)``: shift the state as the core law does."""
        t = self.read_time()
        dt = t - self._ts[0]
        if dt <= 0.0:  # no time has passed: the core law keeps its state
            return 0
        d = (x - self._xs[0]) / dt
        last_input = d + self._P
        for history, value in ((self._xs, x), (self._ts, t), (self._diffs, d)):
            history.insert(0, value)
            history.pop()
        self._publish(last_input)
        # the stiffness through the velocity input drifts from step to step: a Jacobian every
        # few steps saves Newton iterations (the first one was taken at rest, without that input)
        self._steps -= 1
        if self._steps <= 0:
            self._steps = VELOCITY_JACOBIAN_STEPS
            return self._kinked
        return 0
