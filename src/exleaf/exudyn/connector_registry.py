"""The leaf springs of one ``mbs``: their entries, and the post-Newton and post-step functions
that commit their states (:func:`exleaf.exudyn.connector.add_leaf_spring` fills it).

A Python spring's state lives in its data node: the post-Newton function evaluates its law once
more at the converged deflection and writes the new state to ``Current`` (see
:mod:`exleaf.exudyn.connector`).  A compiled spring (:mod:`exleaf.exudyn.compiled_base`)
publishes its history into the symbols its expression reads, in the post-step function.

The published state changes only in a post-step function (:func:`exleaf.exudyn.connector.post_step`), which Exudyn
calls for accepted steps only: repeated discontinuous iterations and rejected steps never see a
changed state, which is what the data node's ``StartOfStep`` copy gives the Python path.  Per
spring and step it does three things:

- read the converged deflection.  With a Newton solver (static, generalized-alpha,
  trapezoidal) it is the value of the force function's recorded argument (a named symbolic
  Real that Exudyn sets at each evaluation): Newton stops only right after evaluating the
  residual at the configuration it accepts, so that is the last evaluation.  Other solvers
  read the connector's output (three times dearer).  The choice is made at the first
  post-step of each solve (time not later than at the last post-step, or after
  :func:`exleaf.exudyn.connector.sync_leaf_springs`), from the settings that Exudyn's ``SolveDynamic`` and
  ``SolveStatic`` leave in ``mbs.sys["simulationSettings"]`` (none there: the output).
- publish it as ``x_prev`` (one ``SetValue``), comparing positions as ``d·x`` against
  ``d·x_prev`` and the next kink of the branch: usually that is all.  A spring whose
  expression does not read ``x_prev`` at the moment (``hot[3]`` None, see
  :mod:`exleaf.exudyn.compiled_base`) skips the publish.  One post-step function serves all
  springs of the model, and the single compiled spring of most models is committed without
  the loop.
- at a turning point publish the new branch; at a turning point or a kink (where the solid
  line meets the envelope, the start and end of the transition and points inside it, a knot of
  a curved envelope) set ``mbs.solverSignalJacobianUpdate``: the stiffness changed, and
  modified Newton with the old Jacobian needs two iterations per step instead of one (the
  iterations per step with the signal: ``docs/exudyn_adapter.md``).  A new Jacobian costs of
  the order of one residual per coordinate, so the signal is given only when the last event (of any spring) is at least
  ``max(JACOBIAN_SIGNAL_MIN_GAP, ODE2 size)`` steps back: in the four-spring truck on a class B
  road, where events come every few steps, signalling every event made the compiled connector
  slower than the Python one (measured on the earlier rigid-body truck: 33–40× real time against
  98–99× with this rule).

Where every spring of the model is a compiled EPLS spring (no Python spring, no step
recommendation), the registry's post-Newton function commits them instead
(:mod:`exleaf.exudyn.compiled_epls_newton`: no publish on the usual step, a turning point solved
again with ``x_prev`` published), and at the first post-Newton call of a solve it removes the
post-step function it installed; :func:`exleaf.exudyn.connector.sync_leaf_springs` puts it back.
Explicit solvers call no post-Newton function, and with fewer than
:data:`~exleaf.exudyn.compiled_epls_newton.MIN_DISCONTINUOUS_ITERATIONS` discontinuous iterations
a step could not be solved again: there the post-step commit serves.
"""

from __future__ import annotations

from functools import partial

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ii

from ..laws.epls import EPLS, State
from ..laws.epls_variable import EPLSVariable
from .compiled_base import KINKED, TURNED, next_symbol_id
from .compiled_epls import CompiledEPLS, envelope_segments, solid_meets_envelopes
from .compiled_epls_newton import MIN_DISCONTINUOUS_ITERATIONS, SpringCommit, make_post_newton
from .fancher_connector import CompiledFancher, can_compile_fancher
from .friction_connector import is_native_friction
from .masing_connector import CompiledMasing, can_compile_masing
from .network_connector import compiled_network

_REGISTRY_KEY = "exleaf.leaf_springs"
#: Fewest steps between two Jacobian-update signals (see the module notes); the system's
#: number of ODE2 coordinates if larger.
JACOBIAN_SIGNAL_MIN_GAP = 10
_REJECT_ERROR = 1e10
_SOS = exu.ConfigurationType.StartOfStep
_CURRENT = exu.ConfigurationType.Current
#: Solvers whose last force evaluation in a step is at the converged configuration: their
#: Newton loop evaluates the residual after every update and stops only right after one.
_NEWTON_SOLVERS = frozenset({exu.DynamicSolverType.GeneralizedAlpha, exu.DynamicSolverType.TrapezoidalIndex2})


class SpringEntry:
    """One spring inside the registry: its force function and its share of the update."""

    def __init__(self, mbs, spring, spring_id: int, recommend_step: bool, s0: np.ndarray):
        self.spring = spring
        self.id = spring_id
        self.recommend_step = bool(recommend_step)
        self.rates = {}
        self._ltg = None
        variable = exu.OutputVariableType.Displacement if spring.kind == "coordinate" else exu.OutputVariableType.Distance
        self.read_deflection = partial(mbs.GetObjectOutput, spring.object, variable)
        self.compiled = None
        if spring.compiled and isinstance(spring.law, (EPLS, EPLSVariable)):
            self.compiled = CompiledEPLS(mbs, spring, s0, self.read_deflection)
        elif spring.compiled and can_compile_masing(spring.law):
            self.compiled = CompiledMasing(mbs, spring, s0, self.read_deflection, next_symbol_id(), TURNED, KINKED)
        elif spring.compiled and is_native_friction(spring.law):
            pass  # Exudyn's own connector: nothing to commit from Python
        elif spring.compiled and can_compile_fancher(spring.law):
            self.compiled = CompiledFancher(mbs, spring, s0, self.read_deflection, next_symbol_id(), TURNED, KINKED)
        elif spring.compiled:
            self.compiled = compiled_network(mbs, spring, s0, self.read_deflection, next_symbol_id(), TURNED, KINKED)

    def ltg(self, mbs):
        if self._ltg is None:
            self._ltg = np.asarray(mbs.systemData.GetNodeLTGData(self.spring.data_node), dtype=int)
        return self._ltg

    # -- Python force function: law(x, state at start of step) ---------------------------------
    def python_force_function(self, registry):
        law = self.spring.law
        force = law.force
        entry = self
        if self.spring.kind == "coordinate":

            def leaf_spring_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
                return force(displacement - offset, registry.start_state(mbs, entry, t), t)[0]
        else:

            def leaf_spring_force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, f):
                return force(deltaL, registry.start_state(mbs, entry, t), t)[0]

        return leaf_spring_force


class SpringRegistry:
    """All leaf springs of one ``mbs`` and the post-Newton and post-step functions that serve them."""

    def __init__(self):
        self.springs: list[SpringEntry] = []
        self.compiled: list[SpringEntry] = []
        self._compiled_laws: list = []
        self._cache_t = None
        self._cache = None
        self._ground_marker = None
        self._clock = [np.inf]  # time of the last post-step; inf: a solve is about to start
        self._last_event = [-np.inf]  # time of the last leaf-spring event (turning point or kink)
        self._signal_gap = JACOBIAN_SIGNAL_MIN_GAP
        self._commits = []  # (read, offset, hot, spring) per compiled spring
        self.post_step = self._make_post_step()
        # compiled EPLS springs only: committed by the post-Newton function (.compiled_epls_newton)
        self._newton_commits = []
        self._newton_post = make_post_newton(self._newton_commits, self._start_newton_commit, self._events, self._stop_newton_commit)
        self.newton_commit = False
        self._removed_post_step = False

    def ground_coordinate(self, mbs):
        if self._ground_marker is None:
            n = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
            self._ground_marker = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
        return self._ground_marker

    def add(self, entry: SpringEntry):
        self.springs.append(entry)
        self.python = [e for e in self.springs if not e.spring.compiled]
        self.compiled = [e for e in self.springs if e.compiled is not None]
        self._compiled_laws = [e.compiled for e in self.compiled]
        self.restart()
        self.need_start = bool(self.python) or any(e.recommend_step for e in self.springs)
        self.write_data = bool(self.python)
        self.needs_post_newton = self.need_start
        self.newton_commit = not self.need_start and bool(self.compiled) and all(isinstance(c, CompiledEPLS) for c in self._compiled_laws)
        # the function itself while it serves alone (no look-ups per step), else the method below
        self.post_newton = self._newton_post if self.newton_commit else self._post_newton

    def restart(self, mbs=None):
        """Forget the solve in progress: the next post-step chooses the deflection readers again.

        Springs committed by the post-Newton function go back to the post-step commit (whose
        function it removed; reinstalled here when ``mbs`` is given) until the next Newton solve.
        """
        self._clock[0] = np.inf
        self._newton_post.restart()
        self._end_newton_commits()
        if mbs is not None and self._removed_post_step:
            mbs.SetPostStepUserFunction(self.post_step)
        self._removed_post_step = False

    def _end_newton_commits(self) -> None:
        """Hand every spring the post-Newton function commits back to the post-step commit."""
        for c in self._newton_commits:
            c.end()
        self._newton_commits.clear()

    def _stop_newton_commit(self, mbs) -> None:
        """The post-Newton commit handed its springs back (:mod:`.compiled_epls_newton`): the
        post-step function commits them from the next accepted step on."""
        if self._removed_post_step:
            mbs.SetPostStepUserFunction(self.post_step)
            self._removed_post_step = False
        self._clock[0] = np.inf  # the post-step chooses its readers (all springs) again

    def _start_newton_commit(self, mbs) -> bool:
        """At the first post-Newton call of a solve: commit the compiled EPLS springs there
        (:mod:`.compiled_epls_newton`) if Exudyn's discontinuous iterations allow, and remove the
        post-step function this registry installed (a model's own post-step calling
        :func:`~exleaf.exudyn.connector.post_step` then commits nothing)."""
        self._end_newton_commits()
        settings = mbs.sys.get("simulationSettings")
        if settings is None or not self.newton_commit:
            return False
        iterations = min(settings.timeIntegration.discontinuous.maxIterations, settings.staticSolver.discontinuous.maxIterations)
        if iterations < MIN_DISCONTINUOUS_ITERATIONS:
            return False
        self._last_event[0] = -np.inf
        self._signal_gap = max(JACOBIAN_SIGNAL_MIN_GAP, mbs.systemData.ODE2Size())
        from_argument = settings.timeIntegration.solverType in _NEWTON_SOLVERS
        self._newton_commits[:] = [SpringCommit(c, *c.reader(from_argument)) for c in self._compiled_laws]
        for c in self._newton_commits:
            c.begin()
        installed = mbs.GetPostStepUserFunction()
        if isinstance(installed, dict) and installed.get("function") is self.post_step:
            mbs.SetPostStepUserFunction(0)
            self._removed_post_step = True
        self._clock[0] = np.inf  # the post-step, if a model still calls it, chooses again
        return True

    def start_state(self, mbs, entry: SpringEntry, t):
        # StartOfStep is constant during a step attempt: read it once per attempt.  The
        # post-Newton function clears the cache, so a repeated iteration or the next step reads
        # it again.
        if self._cache is None or self._cache_t != t:
            self._cache = np.asarray(mbs.systemData.GetDataCoordinates(_SOS))
            self._cache_t = t
        return self._cache[entry.ltg(mbs)]

    def _post_newton(self, mbs, t):
        sd = mbs.systemData
        self._cache = None
        error = 0.0
        recommended = -1.0
        start = np.asarray(sd.GetDataCoordinates(_SOS)) if self.need_start else None
        # Current, not StartOfStep, as the base: other objects' data nodes keep their own updates.
        current = np.asarray(sd.GetDataCoordinates(_CURRENT)) if self.write_data else None
        for e in self.python:
            x = e.read_deflection() - e.spring.free_length
            current[e.ltg(mbs)] = e.spring.law.force(x, start[e.ltg(mbs)], t)[1]
        if current is not None:
            sd.SetDataCoordinates(current, _CURRENT)
        for e in self.springs:
            if e.recommend_step:
                # a compiled spring's own state is the start state (committed at accepted steps only)
                s0 = e.compiled.state if e.spring.compiled else start[e.ltg(mbs)]
                h = _recommended_step(mbs, e, s0, e.read_deflection() - e.spring.free_length, t)
                if h > 0 and (recommended < 0 or h < recommended):
                    recommended = h
        if recommended > 0:
            # Exudyn rejects a step for a recommended size only when the discontinuous error
            # also exceeds its tolerance (CSolverBase::DiscontinuousIteration).
            error = max(error, _REJECT_ERROR)
        return [error, recommended]

    def _make_post_step(self):
        """The post-step function that commits every compiled spring (kept as ``self.post_step``)."""
        clock = self._clock
        commits = self._commits
        choose_readers = self._choose_readers
        events_happened = self._events
        # the one compiled spring of most models, bound at the start of each solve: its commit
        # without the loop
        read1 = offset1 = hot1 = spring1 = None

        def post_step(mbs, t):
            # Lean on purpose: this runs after every accepted step and is most of what the
            # compiled path costs; the usual step of a spring is the lines after ``if hot...``.
            nonlocal read1, offset1, hot1, spring1
            last = clock[0]
            if t <= last:  # a new solve: pick the deflection readers again
                choose_readers(mbs)
                read1, offset1, hot1, spring1 = commits[0] if len(commits) == 1 else (None, 0.0, None, None)
            clock[0] = t
            if read1 is not None:
                x = read1() - offset1
                # hot = [d·x_prev, d, d·next kink, publisher] (literal indices: no global look-ups)
                ahead = hot1[1] * x  # d·x: the distance along the branch
                if hot1[0] < ahead < hot1[2]:
                    hot1[0] = ahead
                    publish = hot1[3]
                    if publish is not None:  # None while the expression does not read x_prev
                        publish(x)
                elif spring1.commit_event(x, ahead):
                    events_happened(mbs, t, t - last)
                return True
            events = 0
            for read, offset, hot, spring in commits:
                x = read() - offset
                ahead = hot[1] * x
                if hot[0] < ahead < hot[2]:
                    hot[0] = ahead
                    publish = hot[3]
                    if publish is not None:
                        publish(x)
                else:
                    events |= spring.commit_event(x, ahead)
            if events:
                events_happened(mbs, t, t - last)
            return True

        return post_step

    def _choose_readers(self, mbs):
        """At the first post-step of a solve: read the deflection from the force argument if exact."""
        self._last_event[0] = -np.inf
        self._signal_gap = max(JACOBIAN_SIGNAL_MIN_GAP, mbs.systemData.ODE2Size())
        settings = mbs.sys.get("simulationSettings")
        from_argument = settings is not None and settings.timeIntegration.solverType in _NEWTON_SOLVERS
        # springs committed by the post-Newton function are not committed here
        committed_there = {id(c.spring) for c in self._newton_commits}
        self._commits[:] = [(*c.reader(from_argument), c.hot, c) for c in self._compiled_laws if id(c) not in committed_there]
        for c in self._compiled_laws:
            c.start_solve(self._clock, settings)

    def _events(self, mbs, t, step):
        # The springs' stiffness changed: a modified Newton's old Jacobian would cost an extra
        # iteration in every step from here on (Exudyn's documented signal for this).  A new
        # Jacobian costs of the order of one residual per coordinate, so it is asked for only
        # when the springs' events have been at least that many steps apart: where they come
        # every few steps (four springs on a rough road) the extra iterations are cheaper.
        quiet = t - self._last_event[0] >= self._signal_gap * step
        self._last_event[0] = t
        if quiet:
            mbs.solverSignalJacobianUpdate = True


def _recommended_step(mbs, e: SpringEntry, start_state, x_end, t):
    """A step [s] that ends on the first event inside the step, or -1 for none.

    Events: a reversal of the deflection velocity (a turning point), and for elastic-linear
    EPLS the point where the solid line meets the envelope (a kink).  The event time is found
    by linear interpolation and only requested if it lies well inside the step.
    """
    t0 = mbs.systemData.GetTime(_SOS)
    h = t - t0
    if h <= 0:
        return -1.0
    fractions = []
    # The rate at the start of the step is the one seen at the end of the step that ended there.
    v1 = _velocity(mbs, e.spring)
    v0 = e.rates.get(t0)
    e.rates[t] = v1
    if len(e.rates) > 8:
        for old_t in sorted(e.rates)[:-4]:
            del e.rates[old_t]
    if v0 is not None and v0 * v1 < 0.0:
        fractions.append(v0 / (v0 - v1))
    law = e.spring.law
    if isinstance(law, EPLS) and not law.nonlinear:
        x_start = float(start_state[State.X_PREV])
        x_tp, F_tp, d = start_state[State.X_TP], start_state[State.F_TP], start_state[State.DIRECTION]
        dx = x_end - x_start
        if dx != 0.0:
            dn = 1.0 if dx > 0 else -1.0
            if dn != d:
                x_tp, F_tp = x_start, float(start_state[State.F_PREV])
            for xk in solid_meets_envelopes(envelope_segments(law), F_tp - law.params.k * x_tp):
                frac = (xk - x_start) / dx
                if 0.0 < frac < 1.0:
                    fractions.append(frac)
    fractions = [f for f in fractions if 0.02 < f < 0.98]
    return min(fractions) * h if fractions else -1.0


def _velocity(mbs, spring) -> float:
    """Deflection rate [m/s] now (Exudyn gives connector outputs only in ``Current``)."""
    if spring.kind == "coordinate":
        return float(mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Velocity))
    d = np.asarray(mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Displacement))
    v = np.asarray(mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Velocity))
    n = np.linalg.norm(d)
    return float(np.dot(d, v) / n) if n > 0 else 0.0


def spring_registry(mbs) -> SpringRegistry:
    """The registry of ``mbs``'s leaf springs (made at the first call)."""
    reg = mbs.variables.get(_REGISTRY_KEY)
    if reg is None:
        reg = SpringRegistry()
        mbs.variables[_REGISTRY_KEY] = reg
    return reg
