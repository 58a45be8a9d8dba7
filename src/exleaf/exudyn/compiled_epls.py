"""The compiled EPLS connector: EPLS (also with a continuous loaded length) as a symbolic expression.

For :class:`~exleaf.laws.EPLS` laws ``compiled=True`` (:func:`exleaf.exudyn.connector.add_leaf_spring`)
replaces the Python force function by a
symbolic (C++) expression of the same law.  A symbolic function cannot read a data node and
cannot write anything, so the committed history is published from Python into named
``exudyn.symbolic.Real`` s that the expression reads: the parameters of the current branch
(through the last turning point; its yield point and transition width worked out once in
numba) and the last committed deflection ``x_prev``.  The expression follows
:func:`exleaf.laws.epls.step`: if ``(x − x_prev)·d < 0`` the step reverses the branch direction
``d`` and it evaluates the branch that leaves ``(x_prev, F(x_prev))`` (a subtree that Exudyn's
lazy ``IfThenElse`` evaluates only in such a step), otherwise the current branch; the band is
picked by the sign of ``x``.  So the per-step update is one float, and numba runs only at
turning points.  Curved envelopes (:mod:`exleaf.envelope`) are written into the expression as
a balanced ``IfThenElse`` tree over their knots (one comparison per level, exact; the knots
are kinks of the branch, see below); lift-off is one more ``IfThenElse`` on the sign of ``x``.

How the history is committed (the registry's post-step function, the readers, the Jacobian
signal) is told in :mod:`exleaf.exudyn.connector_registry`; what every compiled connector
provides, in :mod:`exleaf.exudyn.compiled_base`.

A compiled spring's data node holds only its initial state
(:func:`~exleaf.exudyn.connector.sync_leaf_springs` starts from it); the committed history is what
it published, and :meth:`~exleaf.exudyn.connector.LeafSpring.state` reads it there (writing the
branch into the data node at every turning point copies the whole data vector).  At a turning
point the post-step function works out the new branch once (its coefficients in numba, the
kinks ahead from the envelopes' segments precomputed as Python floats) and publishes only the
coefficients the expression reads (``b`` and ``d`` for an elastic-linear law).

Publishing ``x_prev`` only where the expression needs it: an elastic-linear spring whose
committed deflection lies on its solid line inside the band would, reversing there, leave along
the same line (``F(x_prev) − k·x_prev`` is the branch's own ``b`` to round-off), so its force is
``clip(k·x + b)`` whatever the step does.  Then ``x_prev`` is published once far behind (the
reversal test never holds; a published flag, ``reversing``, makes the expression skip the test
and its nodes then) and the fast path stops publishing, until a kink puts the spring on
the envelope, where every step publishes again.  The elastic-nonlinear law's reversed branch
yields at a point that depends on ``x_prev``, so it publishes every step.  In a linear
transition the stiffness changes along the ramp: the connector reports a kink wherever it has
fallen by :data:`RAMP_STIFFNESS_STEP` of ``k``, which brings modified Newton a new Jacobian
(under the registry's spacing rule) instead of a second iteration per step.

All of that is the post-step commit (explicit solvers).  With a Newton solver the registry
commits compiled EPLS springs from its post-Newton function instead
(:mod:`exleaf.exudyn.compiled_epls_newton`): the spring is :attr:`CompiledEPLS.quiet`,
``x_prev`` is published far behind on every branch, and a turning point is caught after the
Newton solve of its step and solved again with ``x_prev`` published
(:meth:`CompiledEPLS.publish_exact`), the history of the step's start kept aside
(:meth:`CompiledEPLS.snapshot`, :meth:`CompiledEPLS.restore`) until the next step shows it
accepted.

Exudyn's symbolic functions reach no data node and cannot keep a value from one step to the
next, so one Python call per step is needed for an exact history; what it costs, piece by
piece, is measured by ``python benchmarks/compiled_connector_cost.py`` (figures on the adapter
page, ``docs/exudyn_adapter.md``).
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

from ..errors import ExleafError
from ..laws.epls import EPLS, NO_TRANSITION, State, branch_coefficients, branch_force, make_state
from ..laws.epls_variable import XI_RANGE, EPLSVariable
from .compiled_base import KINKED, TURNED, CompiledSpring, next_symbol_id
from .symbolic_envelopes import symbolic_envelopes

#: Entries of :attr:`CompiledEPLS.hot`.
_AHEAD_PREV, _D, _AHEAD_KINK, _PUBLISHER = 0, 1, 2, 3
#: Fraction of ``k`` by which the stiffness of a linear transition may fall between two of the
#: kinks the connector reports inside it (each one may bring a new Jacobian).
RAMP_STIFFNESS_STEP = 0.02
#: Fewest steps between two kinks inside a ramp: where a step passes more of the ramp, its inner
#: kinks are dropped (the registry's ``JACOBIAN_SIGNAL_MIN_GAP``: closer events get no Jacobian).
RAMP_KINK_MIN_STEPS = 10
#: The parameters of the current branch, named symbolic Reals (:class:`exleaf.laws.epls.BranchCoefficients` and ``d``).
_BRANCH_FIELDS = ("b", "d", "x_y", "F_y", "c", "w", "s_y", "g")


class CompiledEPLS(CompiledSpring):
    """The compiled force of one EPLS spring and the history it reads.

    The symbolic expression reads named ``exudyn.symbolic.Real`` s: ``x_prev`` (published
    after every accepted step) and the parameters of the current branch (published at
    turning points only).  The usual step is committed by the registry's post-step function
    from :attr:`hot`; :meth:`commit_event` does the rest.

    A continuous loaded length (:class:`~exleaf.laws.epls_variable.EPLSVariable`, EPLS in
    ``ξ = s(x)·x``) feeds the same expression with ``ξ``: ``s(x)`` is fitted by a polynomial
    at build time (:meth:`EPLSVariable.ratio_polynomial`, within 1e-10 over
    :data:`~exleaf.laws.epls_variable.XI_RANGE`), so everything published (``x_prev``, the
    branch) is in ``ξ``.  Exudyn shares no subexpressions, so every use of ``ξ`` in the
    expression evaluates the polynomial again: the sign tests read the raw deflection instead
    (``s > 0``, so ``ξ`` and ``x`` have the same sign, exactly), and with a Newton solver the
    post-step reads ``ξ`` by evaluating the force function's own polynomial node at its last
    argument (the same arithmetic as the Python polynomial, which other solvers use).  A
    deflection outside the fitted range stops the solve (Exudyn reports the message).
    """

    #: True while the post-Newton function commits this spring (:mod:`.compiled_epls_newton`):
    #: ``x_prev`` is published far behind, the reversal test of the expression never holds.
    quiet = False
    #: The far ``x_prev`` published while :attr:`quiet` (None: not known to be published).
    _far = None

    def __init__(self, mbs, spring, s0, read_output):
        esym = exu.symbolic
        variable = isinstance(spring.law, EPLSVariable)
        self.law = spring.law.epls if variable else spring.law
        self.args = self.law.constants
        uid = next_symbol_id()
        self.x_prev_symbol = esym.Real(f"exleafLeafSpring{uid}xprev", 0.0)
        self.branch_symbols = tuple(esym.Real(f"exleafLeafSpring{uid}{f}", 0.0) for f in _BRANCH_FIELDS)
        self.set_x_prev = self.x_prev_symbol.SetValue
        # 1 while the expression tests for a reversal at x_prev, 0 while x_prev is far behind
        # (the test could not hold: skipping it saves its nodes in every evaluation)
        self.reversing_symbol = esym.Real(f"exleafLeafSpring{uid}reversing", 1.0)
        self._reversing = None
        # per-step state, read by the post-step function: d·x_prev, d, d·(next kink), and the
        # publisher of x_prev (None while the expression does not read it, see _settle)
        self.hot = [0.0, 1.0, NO_TRANSITION, self.set_x_prev]
        # what a turning point needs, as Python floats: the expression of an elastic-linear
        # law reads only b and d, so only those are published for it
        self._k = float(self.law.params.k)
        self._nonlinear = bool(self.args.nonlinear)
        self._ramp_step = RAMP_STIFFNESS_STEP
        used = _BRANCH_FIELDS if self._nonlinear else ("b", "d")
        self._publishers = [(i, symbol.SetValue) for i, (name, symbol) in enumerate(zip(_BRANCH_FIELDS, self.branch_symbols)) if name in used]
        self._segments = envelope_segments(self.law)
        c = self.args
        self._fixed_kinks = [0.0] + ([float(x) for x in c.xL] + [float(x) for x in c.xU] if self.law.curved else [])
        self.publish_from_state(s0)
        branch = dict(zip(_BRANCH_FIELDS, self.branch_symbols), reversing=self.reversing_symbol)
        epls_force = _symbolic_epls(self.law, self.x_prev_symbol, branch)
        self._xi = _xi_map(spring.law) if variable else None
        xi_recorded = []

        def force(x):
            if self._xi is None:
                return epls_force(x)
            xi = self._xi[0](x)
            xi_recorded.append(xi)
            # s(x) > 0, so ξ has the sign of x: the sign tests read x and skip the polynomial
            return epls_force(xi, sign=x)

        self._install(mbs, spring, read_output, lambda x, t: force(x))
        # ξ of the last argument, evaluated by the force function's own polynomial
        self._xi_of_argument = xi_recorded[0].Evaluate if xi_recorded else None
        self._xi_bounds = tuple(self._xi[1](v) for v in XI_RANGE) if variable else None

    def reader(self, from_argument: bool):
        """``(read, offset)``: the deflection is ``read() - offset`` [m] (:meth:`CompiledSpring.reader`).

        With a continuous loaded length ``read()`` gives ``ξ`` (offset 0): from the force
        function's own polynomial node at its last argument (Newton solvers), else from the
        numeric map of the connector's output.
        """
        read, offset = super().reader(from_argument)
        if self._xi is None:
            return read, offset
        xi = self._xi[1]
        if not from_argument:
            return (lambda: xi(read() - offset)), 0.0
        xi_of_argument, (lo, hi) = self._xi_of_argument, self._xi_bounds

        def read_xi():
            value = xi_of_argument()
            if not lo <= value <= hi:  # outside the fit: the numeric map says so
                xi(read() - offset)
            return value

        return read_xi, 0.0

    def publish_from_state(self, state) -> None:
        """Publish the EPLS state ``[x, F, x_tp, F_tp, d]``: its branch and ``x_prev``."""
        x, x_tp, F_tp, d = (float(state[i]) for i in (State.X_PREV, State.X_TP, State.F_TP, State.DIRECTION))
        self.set_branch(x_tp, F_tp, d)
        self.hot[_AHEAD_PREV] = d * x
        self._settle(x)

    def _settle(self, x) -> None:
        """Publish what the expression needs of the committed deflection ``x`` [m], after a
        turning point, a kink or a new state.

        Elastic-linear: while ``x`` is on the solid line inside the band (the clip inactive),
        a reversal at ``x`` would leave along the same line (``b = F(x) − k·x`` is the
        branch's own ``b``, to round-off), so the force is ``clip(k·x + b)`` whatever the
        reversal: ``x_prev`` is published far behind (the expression's reversal test never
        holds) and the fast path stops publishing until the next event.  On the envelope
        (and for the other laws, whose reversed branch yields elsewhere) ``x_prev`` is
        published every step.  While :attr:`quiet`, ``x_prev`` is always published far behind.
        """
        hot = self.hot
        if self.quiet or (not self._nonlinear and self._inside_ahead(x)):
            hot[_PUBLISHER] = None
            self._publish_far()
        else:
            hot[_PUBLISHER] = self.set_x_prev
            self.set_x_prev(x)
            self._far = None
            self._set_reversing(1.0)

    def _inside_ahead(self, x) -> bool:
        """Whether the solid line stays inside the band (the clip inactive) from ``x`` [m] to the
        next kink ahead, all the way the fast path may take it (a kink that ``x`` has reached,
        such as the turning point on the envelope, is no longer in the list: the point half way
        to the next one tells)."""
        d, ahead, kink = self.hot[_D], self.hot[_D] * x, self.hot[_AHEAD_KINK]
        if ahead >= kink:
            return False
        x_tp, F_tp = self.branch[0], self.branch[1]
        x_mid = d * (0.5 * (ahead + kink)) if kink < NO_TRANSITION / 2 else x + d
        return all(branch_force(v, *self.branch, *self.args) == F_tp + self._k * (v - x_tp) for v in (x, x_mid))

    def set_quiet(self, quiet: bool) -> None:
        """Be committed by the post-Newton function (True: ``x_prev`` far behind, :attr:`quiet`)
        or by the post-step one (False), and publish ``x_prev`` accordingly."""
        self.quiet = quiet
        self._far = None
        self._settle(self.x_prev)

    def _publish_far(self) -> None:
        """Publish ``x_prev`` far behind (the reversal test never holds), unless it is already."""
        far = -self.hot[_D] * NO_TRANSITION
        if self._far != far:
            self.set_x_prev(far)
            self._far = far
        self._set_reversing(0.0)

    def _set_reversing(self, value: float) -> None:
        """Publish whether the expression tests for a reversal at ``x_prev`` (1) or not (0)."""
        if self._reversing != value:
            self.reversing_symbol.SetValue(value)
            self._reversing = value

    def publish_exact(self) -> None:
        """Publish the committed ``x_prev`` itself: the expression then is the core law's step from
        the committed state for any deflection (its reversal test active)."""
        self.set_x_prev(self.x_prev)
        self._far = None
        self._set_reversing(1.0)

    def snapshot(self):
        """The committed history, for :meth:`restore` (what a step's events change)."""
        return list(self.hot), self.branch, list(self._kinks), self._ramp

    def restore(self, snapshot) -> None:
        """Go back to a :meth:`snapshot`: its branch published again, ``x_prev`` far behind."""
        hot, branch, kinks, ramp = snapshot
        self.set_branch(*branch)
        self.hot[:] = hot
        self._kinks, self._ramp = list(kinks), ramp
        self._far = None
        self._publish_far()

    def set_branch(self, x_tp, F_tp, d) -> None:
        """Publish the branch leaving ``(x_tp, F_tp)`` in direction ``d``."""
        self.branch = (x_tp, F_tp, d)
        self._ramp = None  # (d·x_y, spacing [m], number) of the kinks inside the ramp
        b, x_y, F_y, g, w, s_y = branch_coefficients(float(x_tp), float(F_tp), float(d), *self.args)
        # the order of _BRANCH_FIELDS; an infinite w (exponential transition) is published out
        # of reach (c = 0 then)
        values = (b, d, x_y, F_y, (self._k - s_y) / (2.0 * w), min(w, NO_TRANSITION), s_y, g)
        for i, publish in self._publishers:
            publish(values[i])
        candidates = solid_meets_envelopes(self._segments, b) + self._fixed_kinks
        if self._nonlinear and abs(x_y) < NO_TRANSITION / 2:
            candidates.append(x_y)
            if w < np.inf:
                # the ramp's stiffness falls linearly from k to s_y over w: a kink wherever it
                # has fallen by RAMP_STIFFNESS_STEP·k more (a new Jacobian there), each one
                # scheduled at the kink before it (commit_event)
                n = max(1, int(np.ceil((self._k - s_y) / (self._ramp_step * self._k))))
                candidates.append(x_y + d * w)
                if n > 1:
                    self._ramp = (d * x_y, w / n, n)
        ahead_tp = d * x_tp
        self._kinks = sorted((d * x for x in candidates if d * x > ahead_tp), reverse=True)
        self.hot[_D] = d
        self.hot[_AHEAD_KINK] = self._kinks.pop() if self._kinks else NO_TRANSITION

    @property
    def x_prev(self) -> float:
        """The last committed deflection [m]."""
        return self.hot[_D] * self.hot[_AHEAD_PREV]

    @property
    def state(self):
        """The committed EPLS state ``[x_prev, F_prev, x_tp, F_tp, d]``."""
        x_prev = self.x_prev
        return make_state(x_prev, branch_force(x_prev, *self.branch, *self.args), *self.branch)

    def commit_event(self, x, ahead) -> int:
        """Commit ``x`` (``ahead = d·x``) when it did not simply move on along the branch.

        The usual step is done by the post-step function itself (:mod:`exleaf.exudyn.connector_registry`):
        ``x_prev < x < next kink``, counted along the branch.  This is the rest of
        :func:`exleaf.laws.epls.step`: no motion, a reversal (the branch leaving
        ``(x_prev, F(x_prev))``), or a kink passed.

        Returns
        -------
        int
            ``TURNED`` at a turning point (new branch), ``KINKED``
            when ``x`` passed a kink of the branch (the stiffness changed), else 0.
        """
        hot = self.hot
        if ahead == hot[_AHEAD_PREV]:  # did not move: nothing changes (as in ``step``)
            return 0
        if ahead < hot[_AHEAD_PREV]:  # reversal at x_prev
            x_prev = self.x_prev
            self.set_branch(x_prev, branch_force(x_prev, *self.branch, *self.args), -hot[_D])
            hot[_AHEAD_PREV] = hot[_D] * x
            self._settle(x)
            return TURNED
        if self._ramp is not None and ahead >= self._ramp[0]:
            start, spacing, n = self._ramp
            i = int((ahead - start) / spacing) + 1
            if spacing < RAMP_KINK_MIN_STEPS * (ahead - hot[_AHEAD_PREV]):
                # closer than the registry's spacing rule grants Jacobians (large steps): they
                # would cost Python calls for nothing
                self._ramp = None
            elif i < n:
                self._kinks.append(start + i * spacing)
                self._kinks.sort(reverse=True)
        hot[_AHEAD_PREV] = ahead
        while self._kinks and self._kinks[-1] <= ahead:
            self._kinks.pop()
        hot[_AHEAD_KINK] = self._kinks.pop() if self._kinks else NO_TRANSITION
        self._settle(x)
        return KINKED


def envelope_segments(law: EPLS) -> list:
    """The envelopes' segments as ``(A, k − slope, lo, hi)`` (Python floats) for
    :func:`solid_meets_envelopes`: the solid line ``k·x + b`` meets a segment's line
    ``F = A + slope·x`` at ``x = (A − b)/(k − slope)``, which counts inside ``lo <= x <= hi``
    (inner segments hold their own stretch, the outer ones extend to infinity)."""
    c = law.constants
    k = float(law.params.k)
    out = []
    for xs, Fs, ss in ((c.xL, c.FL, c.sL), (c.xU, c.FU, c.sU)):
        last = len(ss) - 1
        for i, slope in enumerate(ss):
            a = i + 1 if xs[i + 1] <= 0.0 else i  # the segment's anchor (exleaf.envelope)
            out.append(
                (float(Fs[a] - slope * xs[a]), float(k - slope), -np.inf if i == 0 else float(xs[i]), np.inf if i == last else float(xs[i + 1]))
            )
    return out


def solid_meets_envelopes(segments: list, b: float) -> list:
    """Deflections [m] where the solid line ``k·x + b`` crosses either envelope (any side);
    ``segments`` from :func:`envelope_segments`."""
    found = []
    for A, denominator, lo, hi in segments:
        x = (A - b) / denominator
        if lo <= x <= hi:
            found.append(x)
    return found


def _xi_map(law: EPLSVariable):
    """``(symbolic, numeric)`` functions ``x -> ξ = s(x)·x`` of a continuous-length law, ``s`` its
    fitted polynomial (Horner form in ``u = (x − centre)/half_width``)."""
    centre, half, coefficients = law.ratio_polynomial()
    lo, hi = XI_RANGE
    scale = 1.0 / half

    def symbolic(x):
        u = (x - centre) * scale
        s = exu.symbolic.Real(coefficients[0])
        for c in coefficients[1:]:
            s = s * u + c
        return s * x

    def numeric(x):
        if not lo <= x <= hi:
            raise ExleafError(f"deflection {x:.4g} m is outside {lo:g} .. {hi:g} m, where the compiled continuous loaded length is fitted")
        u = (x - centre) * scale
        s = coefficients[0]
        for c in coefficients[1:]:
            s = s * u + c
        return s * x

    return symbolic, numeric


def _symbolic_slope(x, d, xs, ss, lo=0, hi=None):
    """Symbolic slope of the segment that a motion in direction ``d`` enters at ``x``: a tree as
    in :func:`~.symbolic_envelopes.symbolic_curve`, a knot counted with the segment beyond it."""
    hi = len(ss) - 1 if hi is None else hi
    if lo == hi:
        return exu.symbolic.Real(float(ss[lo]))
    mid = (lo + hi + 1) // 2
    left = _symbolic_slope(x, d, xs, ss, lo, mid - 1)
    right = _symbolic_slope(x, d, xs, ss, mid, hi)
    knot = float(xs[mid])
    return exu.symbolic.IfThenElse(x < knot, left, exu.symbolic.IfThenElse(x > knot, right, exu.symbolic.IfThenElse(d > 0.0, right, left)))


def _symbolic_epls(law: EPLS, x_prev, branch: dict):
    """A function of symbolic ``x`` recording EPLS's ``step`` from the published branch and ``x_prev``.

    Every node of the always-evaluated part costs in every force evaluation (several per
    step), so that part is kept short: the band is chosen by the sign of ``x`` (for the seed's
    lines two products instead of four; a curve is a tree of one comparison per level) and the
    reversal test needs no ``sign``.
    """
    esym = exu.symbolic
    R = esym.Real
    ite = esym.IfThenElse
    c = law.constants
    k, fy, nonlinear = c.k, c.fy, c.nonlinear
    k_L, k_UL = float(c.sL[0]), float(c.sU[0])  # the seed's lines (unused with curves)
    loading_curve, unloading_curve = symbolic_envelopes(law)
    if law.curved:

        def slopes_ahead(x, d):
            # the segment the motion enters (exleaf.laws.epls._ahead)
            return ite(d * x >= 0.0, _symbolic_slope(x, d, c.xL, c.sL), _symbolic_slope(x, d, c.xU, c.sU))
    else:

        def slopes_ahead(x, d):
            return ite(d * x >= 0.0, R(k_L), R(k_UL))

    # ``sx`` carries the sign of ``x`` for the sign tests: ``x`` itself, or for a continuous
    # loaded length (``x`` = ξ = s·x_raw with s > 0) the raw deflection, which is cheaper
    def clip(F, x, sx):
        # for x < 0 the loading curve is the lower edge of the band, for x > 0 the upper one
        return ite(sx < 0.0, esym.min(esym.max(F, loading_curve(x)), unloading_curve(x)), esym.min(esym.max(F, unloading_curve(x)), loading_curve(x)))

    def ahead(x, d, sx):
        # the envelope ahead: loading while the motion leaves the origin
        return ite(d * sx > 0.0, loading_curve(x), unloading_curve(x))

    def transition(x, u, d, b, sx):
        # b: the branch's x_y, F_y, w, s_y, g and the ramp's quadratic term (exleaf.laws.epls.branch_force)
        if c.exponential:
            return ahead(x, d, sx) - d * b["g"] * esym.exp(-u / c.length)
        if law.curved:  # the gap form of the ramp (equal to the core's tangent form)
            ramp = ahead(x, d, sx) - d * b["g"] * (1.0 - u / b["w"]) * (1.0 - u / b["w"])
        else:  # the core's form: the tangent at yield, bent at the origin only
            ramp = b["F_y"] + d * (k * u - b["quadratic"](u)) + ite(d * sx > 0.0, (k_L - b["s_y"]) * x, R(0.0))
        return ite(u >= b["w"], ahead(x, d, sx), ramp)

    def current(x, sx):
        b = branch["b"]
        if not nonlinear:  # no transition: the solid line, clipped by the caller
            return k * x + b
        d = branch["d"]
        u = d * (x - branch["x_y"])
        return ite(u > 0.0, transition(x, u, d, dict(branch, quadratic=lambda u: branch["c"] * u * u), sx), k * x + b)

    def reversed_at(x, xp, d, sx):
        # the branch leaving (xp, F(xp)) in direction d: exleaf.laws.epls.branch_coefficients
        # written out symbolically (the turning point is not known when the tree is recorded);
        # evaluated only in a step that reverses
        Fp = clip(current(xp, xp), xp, xp)
        b = Fp - k * xp
        if not nonlinear:
            return k * x + b
        loading = ite(d * xp > 0.0, R(1.0), ite(xp == 0.0, R(1.0), R(0.0))) > 0.5
        F_y = ite(loading, Fp / fy, Fp * fy)
        x_y = xp + (F_y - Fp) / k
        s_y = slopes_ahead(x_y, d)
        gap = d * (ahead(x_y, d, x_y) - F_y)
        w = 2.0 * gap / (k - s_y)
        u = d * (x - x_y)
        branch_here = {"x_y": x_y, "F_y": F_y, "w": w, "s_y": s_y, "g": gap, "quadratic": lambda u: (k - s_y) * u * u / (2.0 * w)}
        return ite(gap > 0.0, ite(u > 0.0, transition(x, u, d, branch_here, sx), k * x + b), k * x + b)

    def force(x, sign=None):
        sx = x if sign is None else sign
        d = branch["d"]
        # (x − x_prev)·d < 0: the step reverses the branch direction; tested only while x_prev is
        # published (branch["reversing"] is 1), else it lies far behind and the test cannot hold
        tested = ite((x - x_prev) * d < 0.0, reversed_at(x, x_prev, -d, sx), current(x, sx))
        F = clip(ite(branch["reversing"] > 0.5, tested, current(x, sx)), x, sx)
        return ite(sx > 0.0, R(0.0), F) if c.lift_off else F

    return force
