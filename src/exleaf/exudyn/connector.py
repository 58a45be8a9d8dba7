"""Leaf-spring connectors for Exudyn: any exleaf force law between two markers or bodies.

How history is kept (docs/exudyn_adapter.md)
--------------------------------------------
Each spring owns a ``NodeGenericData`` holding its law state.  Exudyn copies the whole system
state, data coordinates included, to ``StartOfStep`` when a step begins and resets it when a
step is rejected.  The force user function evaluates ``law.force(x, state_StartOfStep, t)`` and
never writes anything; it may be called any number of times per step (Newton iterations,
numerical Jacobian, sensors).  One post-Newton function per ``mbs`` (:func:`post_newton`)
evaluates every spring's law once more at the converged deflection and writes the new states to
``Current``.  Extra discontinuous iterations recompute the same new state from the same
``StartOfStep`` state; a rejected step resets it.  So the history is that of the law applied to
the sequence of accepted step-end deflections, whatever the solver does in between, and a
rate-dependent law (one that uses ``t`` and keeps past displacements in its state) is served in
the same way as a rate-independent one.

The compiled EPLS path
----------------------
For :class:`~exleaf.laws.EPLS` laws ``compiled=True`` replaces the Python force function by a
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
What the knots cost against the seed's lines is measured by ``exleaf bench`` (the figures and
how to re-measure them: ``docs/exudyn_adapter.md``, "Measured costs").

The published state changes only in a post-step function (:func:`post_step`), which Exudyn
calls for accepted steps only: repeated discontinuous iterations and rejected steps never see a
changed state, which is what the data node's ``StartOfStep`` copy gives the Python path.  Per
spring and step it does three things:

- read the converged deflection.  With a Newton solver (static, generalized-alpha,
  trapezoidal) it is the value of the force function's recorded argument (a named symbolic
  Real that Exudyn sets at each evaluation): Newton stops only right after evaluating the
  residual at the configuration it accepts, so that is the last evaluation.  Other solvers
  read the connector's output (three times dearer).  The choice is made at the first
  post-step of each solve (time not later than at the last post-step, or after
  :func:`sync_leaf_springs`), from the settings that Exudyn's ``SolveDynamic`` and
  ``SolveStatic`` leave in ``mbs.sys["simulationSettings"]`` (none there: the output).
- publish it as ``x_prev`` (one ``SetValue``), comparing positions as ``d·x`` against
  ``d·x_prev`` and the next kink of the branch: usually that is all.
- at a turning point publish the new branch; at a turning point or a kink (where the solid
  line meets the envelope, the start and end of the transition, a knot of a curved envelope) set
  ``mbs.solverSignalJacobianUpdate``: the stiffness changed, and modified Newton with the old
  Jacobian needs two iterations per step instead of one; with the signal it is back near one
  (the elastic-nonlinear transition, whose stiffness varies, needs a little more).  A new
  Jacobian costs of the order of one residual per coordinate, so the signal is given only when
  the last event (of any spring) is at least ``max(JACOBIAN_SIGNAL_MIN_GAP, ODE2 size)`` steps
  back: in the four-spring truck on a class B road, where events come every few steps,
  signalling every event made the compiled connector slower than the Python one.  Iterations
  per step and the truck's figures: ``docs/exudyn_adapter.md``, "Measured costs".

A compiled spring's data node holds only its initial state (:func:`sync_leaf_springs` starts
from it); the committed history is what it published, and :meth:`LeafSpring.state` reads it
there.  Writing the branch into the data node at every turning point was a noticeable part of
the truck's step on a class B road (the data vector is copied whole, and the four springs
reverse in half of the steps).  At a turning point the post-step function works out the new
branch once (its coefficients in numba, the kinks ahead from the envelopes' segments
precomputed as Python floats) and publishes only the coefficients the expression reads (``b``
and ``d`` for an elastic-linear law).
Exudyn's symbolic functions reach no data node and cannot keep a value from one step to the
next, so one Python call per step is needed for an exact history.  Where that step's cost
goes (the symbolic call, Exudyn calling the post-step function, reading the argument,
publishing ``x_prev``, the expression and the Jacobian updates) is measured piece by piece by
``python benchmarks/compiled_connector_cost.py``, and against the native spring by
``exleaf bench``; the figures, and why the three calls into Exudyn alone keep a design with a
Python call per step above about 1.5× native: ``docs/exudyn_adapter.md``, "Measured costs".

Networks with one hidden layer (rate-independent and velocity kinds) compile the same way,
through :mod:`.network_connector`, the Masing law through :mod:`.masing_connector` and the
tabulated exponential law through :mod:`.fancher_connector`.

Exudyn allows one post-Newton and one post-step function per ``mbs``; :func:`add_leaf_spring`
installs :func:`post_newton` (when a Python spring or a step recommendation needs it) and
:func:`post_step` (when a compiled spring needs it).  A model that needs its own must call
these from it and combine the results (``[error, recommended_step]`` for post-Newton).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import partial

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ii

from ..errors import ExleafError
from ..validate import number
from ..laws.base import is_force_law
from ..laws.epls import EPLS, NO_TRANSITION, State, branch_coefficients, branch_force, make_state
from ..laws.epls_variable import XI_RANGE, EPLSVariable
from .fancher_connector import CompiledFancher, can_compile_fancher
from .masing_connector import CompiledMasing, can_compile_masing
from .network_connector import can_compile, compiled_network
from .symbolic_envelopes import symbolic_envelopes

#: Marker types that give one scalar coordinate (1-D connection).
COORDINATE_MARKERS = frozenset({"NodeCoordinate", "BodyCoordinate", "BodiesRelativeTranslationCoordinate"})
#: Marker types that give a point position (2-D/3-D connection between body points).
POSITION_MARKERS = frozenset({"BodyPosition", "NodePosition", "BodyRigid", "NodeRigid", "BodyMass"})

_REGISTRY_KEY = "exleaf.leaf_springs"
#: Fewest steps between two leaf-spring events for the second to ask Exudyn for a new Jacobian
#: (at least the number of ODE2 coordinates; see ``_Registry._events``).
JACOBIAN_SIGNAL_MIN_GAP = 10
_SYMBOLIC_NAMES = itertools.count()
_REJECT_ERROR = 1e10
_SOS = exu.ConfigurationType.StartOfStep
_CURRENT = exu.ConfigurationType.Current


@dataclass(frozen=True)
class LeafSpring:
    """What :func:`add_leaf_spring` returns: the Exudyn items of one leaf spring.

    Attributes
    ----------
    object : exudyn.ObjectIndex
        The connector (``ObjectConnectorCoordinateSpringDamper`` for 1-D connections,
        ``ObjectConnectorSpringDamper`` for point-to-point ones).
    data_node : exudyn.NodeIndex
        The ``NodeGenericData`` with the law state.
    markers : tuple of exudyn.MarkerIndex
        The two markers the connector acts on.
    kind : {"coordinate", "distance"}
        Deflection is the relative coordinate minus ``free_length``, or the point distance minus
        ``free_length``.
    free_length : float
        Relative coordinate or distance [m] at which the spring is free (deflection 0).
    compiled : bool
        True if the force is a symbolic (C++) expression (EPLS, Masing, one-hidden-layer networks).
    law : object
        The exleaf force law.
    """

    object: object
    data_node: object
    markers: tuple
    kind: str
    free_length: float
    compiled: bool
    law: object = field(repr=False, compare=False)

    def deflection(self, mbs) -> float:
        """Spring deflection [m] (compression negative) now."""
        return _deflection(mbs, self)

    def state(self, mbs) -> np.ndarray:
        """The committed law state at the current (accepted) configuration.

        A Python spring's state is read from its data node.  A compiled spring keeps its
        history in what it published (the branch of the last turning point and ``x_prev``):
        for EPLS ``x_prev`` and ``F_prev`` are the current deflection and the branch force
        there, a compiled network spring gives the state it published.
        """
        if not self.compiled:
            ltg = mbs.systemData.GetNodeLTGData(self.data_node)
            return np.asarray(mbs.systemData.GetDataCoordinates(_CURRENT))[ltg]
        published = next(e for e in _registry(mbs).compiled if e.spring is self).compiled
        if not isinstance(self.law, (EPLS, EPLSVariable)):   # a network or Masing law: the state it published
            return np.array(published.state)
        x = self.deflection(mbs)
        variable = isinstance(self.law, EPLSVariable)
        xi = float(self.law.xi(x)) if variable else x     # the EPLS variable
        s = make_state(xi, branch_force(xi, *published.branch, *published.args), *published.branch)
        return np.append(s, x) if variable else s

    @property
    def force_output(self):
        """The output variable that gives the scalar spring force (for sensors)."""
        return exu.OutputVariableType.Force if self.kind == "coordinate" else exu.OutputVariableType.ForceLocal

    def force(self, mbs) -> float:
        """Spring force [N] (tension positive, so negative when compressed) right now."""
        return float(np.ravel(mbs.GetObjectOutput(self.object, self.force_output))[0])


def add_leaf_spring(mbs, law, markers=None, bodies=None, local_positions=None, axis=None,
                    free_length=0.0, x0=0.0, compiled=False, recommend_step=False,
                    name=None) -> LeafSpring:
    """Add a leaf spring with an exleaf force law to ``mbs``.

    Give either ``markers`` (two existing markers) or ``bodies`` (two bodies, markers are made).

    - Two coordinate markers (``MarkerNodeCoordinate``, ``MarkerBodyCoordinate``,
      ``MarkerBodiesRelativeTranslationCoordinate``): a 1-D spring on ``q1 - q0``.
    - Two position markers (``MarkerBodyPosition``, ``MarkerNodePosition``, rigid markers):
      a point-to-point spring on the distance, 2-D or 3-D.
    - ``bodies=[b0, b1]`` with ``axis``: a 1-D spring on the relative translation of the points
      ``local_positions`` along ``axis`` (fixed in body 0); without ``axis``: point to point.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    law : force law
        Any object with ``state_size``, ``initial_state(x0, t0)`` and ``force(x, state, t)``.
    markers : sequence of two marker indices, optional
    bodies : sequence of two body (object) indices, optional
    local_positions : pair of 3-vectors, optional
        Body-fixed points [m] for ``bodies`` (default: the body reference points).
    axis : 3-vector, optional
        Direction in body 0 along which the relative translation is measured (``bodies`` only).
    free_length : float
        Relative coordinate or distance [m] at which the spring is unloaded.
    x0 : float
        Deflection [m] at the start; the law starts at rest there (``law.initial_state(x0)``).
    compiled : bool
        Use the symbolic C++ force expression instead of a Python user function: same
        results, less Python per step.  Available for EPLS (also with a continuous loaded
        length, :class:`_CompiledEPLS`), the Masing law (:mod:`.masing_connector`) and the
        rate-independent and velocity networks with one hidden layer
        (:mod:`.network_connector`); any other law refuses it.
    recommend_step : bool
        Let the post-Newton function ask for a smaller step so that the solver lands on a
        turning point of the deflection (and on the kinks of an elastic-linear EPLS law).
        Needs an adaptive-step solver.
    name : str, optional
        Name of the connector object (unique in ``mbs``; default ``leafSpring<i>``); the data
        node is ``<name>:state``.

    Returns
    -------
    LeafSpring
        Indices of the connector and data node, and accessors for deflection, state and force.

    Raises
    ------
    TypeError
        ``law`` lacks the state interface.
    ExleafError
        Wrong or mixed marker kinds, both or neither of ``markers`` and ``bodies``, a
        ``compiled`` request for a law without a compiled form, or non-finite numbers.
    """
    if not is_force_law(law):
        raise TypeError(f"{type(law).__name__} is not an exleaf force law: it needs state_size, "
                        "initial_state(x0, t0) and force(x, state, t)")
    if (markers is None) == (bodies is None):
        raise ExleafError("give either markers=[m0, m1] or bodies=[b0, b1], not both or neither")
    if compiled and not (isinstance(law, (EPLS, EPLSVariable)) or can_compile(law) or can_compile_masing(law)
                         or can_compile_fancher(law)):
        raise ExleafError(f"compiled=True needs an EPLS law (fixed or continuous length), a Masing or Fancher law or a "
                          f"rate-independent or velocity network with one hidden layer, got {getattr(law, 'name', type(law).__name__)}")
    free_length = number("free_length", free_length)
    x0 = number("x0", x0)
    if bodies is not None:
        markers, kind = _markers_for_bodies(mbs, bodies, local_positions, axis)
    else:
        kind = _connection_kind(mbs, markers)
    markers = tuple(markers)

    registry = _registry(mbs)
    spring_id = len(registry.springs)
    name = f"leafSpring{spring_id}" if name is None else str(name)
    s0 = np.asarray(law.initial_state(x0, 0.0), dtype=float)
    if s0.shape != (law.state_size,):
        raise ExleafError(f"law.initial_state returned shape {s0.shape}, expected ({law.state_size},)")
    data_node = mbs.AddNode(ii.NodeGenericData(numberOfDataCoordinates=law.state_size,
                                               initialCoordinates=s0.tolist(),
                                               name=f"{name}:state"))
    if kind == "coordinate":
        item = ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=list(markers), offset=free_length,
                                                        stiffness=0.0, damping=0.0, name=name)
    else:
        item = ii.ObjectConnectorSpringDamper(markerNumbers=list(markers), referenceLength=free_length,
                                              stiffness=0.0, damping=0.0, name=name)
    obj = mbs.AddObject(item)
    spring = LeafSpring(obj, data_node, markers, kind, free_length, bool(compiled), law)
    entry = _Entry(mbs, spring, spring_id, recommend_step, s0)
    if not compiled:
        mbs.SetObjectParameter(obj, "springForceUserFunction", entry.python_force_function(registry))
    registry.add(entry)
    if registry.needs_post_newton:
        mbs.SetPostNewtonUserFunction(post_newton)
    if registry.compiled:
        # the registry's bound method: no look-up of the registry in every step
        mbs.SetPostStepUserFunction(registry.post_step)
    return spring


def leaf_springs(mbs) -> list:
    """The :class:`LeafSpring` items added to ``mbs``, in the order they were added."""
    return [e.spring for e in _registry(mbs).springs]


def post_newton(mbs, t):
    """Commit the new state of every leaf spring of ``mbs`` from its converged deflection.

    Installed by :func:`add_leaf_spring` as ``mbs``'s post-Newton user function.

    Returns
    -------
    list
        ``[discontinuous_error, recommended_step]``: the step is -1 unless a spring asks for a
        smaller one; the error is 0 (the forces never depend on data written here), except
        with a recommendation, which Exudyn follows only together with an error above its
        tolerance.
    """
    return _registry(mbs).post_newton(mbs, t)


def post_step(mbs, t) -> bool:
    """Commit the compiled springs' states after an accepted step (installed when needed)."""
    return _registry(mbs).post_step(mbs, t)


def sync_leaf_springs(mbs) -> None:
    """Put the compiled springs back on the data node's initial state before another solve.

    Exudyn starts every solve from the initial coordinates, data nodes included, so the Python
    springs restart by themselves; the compiled springs' published history would carry over
    from the previous solve.  Call this between solves of the same ``mbs``.
    """
    data = np.asarray(mbs.systemData.GetDataCoordinates(exu.ConfigurationType.Initial))
    registry = _registry(mbs)
    for e in registry.compiled:
        e.compiled.publish_from_state(data[e.ltg(mbs)])
    registry.restart()


# -- internals ---------------------------------------------------------------------------------

def _marker_type(mbs, m) -> str:
    try:
        return mbs.GetMarker(m)["markerType"]
    except Exception:
        raise ExleafError(f"marker {m!r} does not exist in this system") from None


def _connection_kind(mbs, markers) -> str:
    try:
        markers = list(markers)
    except TypeError:
        raise ExleafError("markers must be a pair [m0, m1]") from None
    if len(markers) != 2:
        raise ExleafError(f"a leaf spring needs exactly two markers, got {len(markers)}")
    types = [_marker_type(mbs, m) for m in markers]
    if all(t in COORDINATE_MARKERS for t in types):
        return "coordinate"
    if all(t in POSITION_MARKERS for t in types):
        return "distance"
    raise ExleafError(
        f"markers of kind {types[0]} and {types[1]} cannot carry a leaf spring: use two coordinate "
        f"markers ({', '.join(sorted(COORDINATE_MARKERS))}) or two position markers "
        f"({', '.join(sorted(POSITION_MARKERS))})")


def _markers_for_bodies(mbs, bodies, local_positions, axis):
    try:
        b0, b1 = bodies
    except (TypeError, ValueError):
        raise ExleafError("bodies must be a pair [b0, b1]") from None
    p0, p1 = ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]) if local_positions is None else local_positions
    p0 = [float(v) for v in p0]
    p1 = [float(v) for v in p1]
    if axis is None:
        m0 = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=b0, localPosition=p0))
        m1 = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=b1, localPosition=p1))
        return (m0, m1), "distance"
    axis = np.asarray(axis, dtype=float)
    if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0.0:
        raise ExleafError(f"axis must be a non-zero 3-vector, got {axis.tolist()}")
    m_rel = mbs.AddMarker(ii.MarkerBodiesRelativeTranslationCoordinate(
        bodyNumbers=[b0, b1], localPosition0=p0, localPosition1=p1,
        axis0=(axis / np.linalg.norm(axis)).tolist()))
    return (_registry(mbs).ground_coordinate(mbs), m_rel), "coordinate"


def _deflection(mbs, spring: LeafSpring) -> float:
    variable = exu.OutputVariableType.Displacement if spring.kind == "coordinate" else exu.OutputVariableType.Distance
    return float(mbs.GetObjectOutput(spring.object, variable)) - spring.free_length


def _velocity(mbs, spring: LeafSpring) -> float:
    """Deflection rate [m/s] now (Exudyn gives connector outputs only in ``Current``)."""
    if spring.kind == "coordinate":
        return float(mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Velocity))
    d = np.asarray(mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Displacement))
    v = np.asarray(mbs.GetObjectOutput(spring.object, exu.OutputVariableType.Velocity))
    n = np.linalg.norm(d)
    return float(np.dot(d, v) / n) if n > 0 else 0.0


class _Entry:
    """One spring inside the registry: its force function and its share of the update."""

    def __init__(self, mbs, spring: LeafSpring, spring_id: int, recommend_step: bool, s0: np.ndarray):
        self.spring = spring
        self.id = spring_id
        self.recommend_step = bool(recommend_step)
        self.rates = {}
        self._ltg = None
        variable = (exu.OutputVariableType.Displacement if spring.kind == "coordinate"
                    else exu.OutputVariableType.Distance)
        self.read_deflection = partial(mbs.GetObjectOutput, spring.object, variable)
        self.compiled = None
        if spring.compiled and isinstance(spring.law, (EPLS, EPLSVariable)):
            self.compiled = _CompiledEPLS(mbs, spring, s0, self.read_deflection)
        elif spring.compiled and can_compile_masing(spring.law):
            self.compiled = CompiledMasing(mbs, spring, s0, self.read_deflection, next(_SYMBOLIC_NAMES), _TURNED,
                                           _KINKED)
        elif spring.compiled and can_compile_fancher(spring.law):
            self.compiled = CompiledFancher(mbs, spring, s0, self.read_deflection, next(_SYMBOLIC_NAMES), _TURNED,
                                            _KINKED)
        elif spring.compiled:
            self.compiled = compiled_network(mbs, spring, s0, self.read_deflection, next(_SYMBOLIC_NAMES),
                                             _TURNED, _KINKED)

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


#: :meth:`_CompiledEPLS.commit_event` results (bit flags): stiffness changed; new branch too.
_KINKED = 1
_TURNED = 3
#: Entries of :attr:`_CompiledEPLS.hot`.
_AHEAD_PREV, _D, _AHEAD_KINK = 0, 1, 2
#: The parameters of the current branch, named symbolic Reals (:class:`exleaf.laws.epls.BranchCoefficients` and ``d``).
_BRANCH_FIELDS = ("b", "d", "x_y", "F_y", "c", "w", "s_y", "g")
#: Solvers whose last force evaluation in a step is at the converged configuration: their
#: Newton loop evaluates the residual after every update and stops only right after one.
_NEWTON_SOLVERS = frozenset({exu.DynamicSolverType.GeneralizedAlpha, exu.DynamicSolverType.TrapezoidalIndex2})


class _CompiledEPLS:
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

    def __init__(self, mbs, spring: LeafSpring, s0, read_output):
        from exudyn.advancedUtilities import CreateSymbolicUserFunction

        esym = exu.symbolic
        variable = isinstance(spring.law, EPLSVariable)
        self.law = spring.law.epls if variable else spring.law
        self.args = self.law.constants
        # names stay unique for the whole process (an id() can be reused after a model is freed)
        uid = next(_SYMBOLIC_NAMES)
        self.x_prev_symbol = esym.Real(f"exleafLeafSpring{uid}xprev", 0.0)
        self.branch_symbols = tuple(esym.Real(f"exleafLeafSpring{uid}{f}", 0.0) for f in _BRANCH_FIELDS)
        self.set_x_prev = self.x_prev_symbol.SetValue
        # per-step state, read by the post-step function: d·x_prev, d, d·(next kink)
        self.hot = [0.0, 1.0, NO_TRANSITION]
        # what a turning point needs, as Python floats: the expression of an elastic-linear
        # law reads only b and d, so only those are published for it
        self._k = float(self.law.params.k)
        self._nonlinear = bool(self.args.nonlinear)
        used = _BRANCH_FIELDS if self._nonlinear else ("b", "d")
        self._publishers = [(i, symbol.SetValue) for i, (name, symbol)
                            in enumerate(zip(_BRANCH_FIELDS, self.branch_symbols)) if name in used]
        self._segments = _envelope_segments(self.law)
        c = self.args
        self._fixed_kinks = [0.0] + ([float(x) for x in c.xL] + [float(x) for x in c.xU] if self.law.curved else [])
        self.publish_from_state(s0)
        branch = dict(zip(_BRANCH_FIELDS, self.branch_symbols))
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

        argument = []
        if spring.kind == "coordinate":
            def leaf_spring_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
                argument.append(displacement)
                return force(displacement - offset)
        else:
            def leaf_spring_force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, f):
                argument.append(deltaL)
                return force(deltaL)
        self.symbolic = CreateSymbolicUserFunction(mbs, leaf_spring_force, "springForceUserFunction",
                                                   spring.object)
        mbs.SetObjectParameter(spring.object, "springForceUserFunction", self.symbolic)
        self._argument = argument[0].Evaluate
        self._argument_offset = spring.free_length if spring.kind == "coordinate" else 0.0
        # ξ of the last argument, evaluated by the force function's own polynomial
        self._xi_of_argument = xi_recorded[0].Evaluate if xi_recorded else None
        self._xi_bounds = tuple(self._xi[1](v) for v in XI_RANGE) if variable else None
        self._output = read_output
        self._free_length = spring.free_length

    def reader(self, from_argument: bool):
        """``(read, offset)``: the deflection is ``read() - offset`` [m].

        ``from_argument``: read the force function's last argument, a named symbolic Real that
        Exudyn sets at every evaluation; after an accepted step of a Newton solver it holds the
        converged deflection (the residual that showed convergence was the last evaluation),
        and reading it costs a third of ``GetObjectOutput``.  Otherwise the connector's output.
        With a continuous loaded length ``read()`` gives ``ξ`` (offset 0).
        """
        read, offset = (self._argument, self._argument_offset) if from_argument else (self._output, self._free_length)
        if self._xi is None:
            return read, offset
        xi = self._xi[1]
        if not from_argument:
            return (lambda: xi(read() - offset)), 0.0
        xi_of_argument, (lo, hi) = self._xi_of_argument, self._xi_bounds

        def read_xi():
            value = xi_of_argument()
            if not lo <= value <= hi:       # outside the fit: the numeric map says so
                xi(read() - offset)
            return value

        return read_xi, 0.0

    def publish_from_state(self, state) -> None:
        """Publish the EPLS state ``[x, F, x_tp, F_tp, d]``: its branch and ``x_prev``."""
        x, x_tp, F_tp, d = (float(state[i]) for i in (State.X_PREV, State.X_TP, State.F_TP, State.DIRECTION))
        self.set_branch(x_tp, F_tp, d)
        self.hot[_AHEAD_PREV] = d * x
        self.set_x_prev(x)

    def set_branch(self, x_tp, F_tp, d) -> None:
        """Publish the branch leaving ``(x_tp, F_tp)`` in direction ``d``."""
        self.branch = (x_tp, F_tp, d)
        b, x_y, F_y, g, w, s_y = branch_coefficients(float(x_tp), float(F_tp), float(d), *self.args)
        # the order of _BRANCH_FIELDS; an infinite w (exponential transition) is published out
        # of reach (c = 0 then)
        values = (b, d, x_y, F_y, (self._k - s_y) / (2.0 * w), min(w, NO_TRANSITION), s_y, g)
        for i, publish in self._publishers:
            publish(values[i])
        candidates = _solid_meets_envelopes(self._segments, b) + self._fixed_kinks
        if self._nonlinear and abs(x_y) < NO_TRANSITION / 2:
            candidates.append(x_y)
            if w < np.inf:
                candidates.append(x_y + d * w)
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

        The usual step is done by the post-step function itself (:meth:`_Registry.post_step`):
        ``x_prev < x < next kink``, counted along the branch.  This is the rest of
        :func:`exleaf.laws.epls.step`: no motion, a reversal (the branch leaving
        ``(x_prev, F(x_prev))``), or a kink passed.

        Returns
        -------
        int
            ``_TURNED`` at a turning point (new branch), ``_KINKED``
            when ``x`` passed a kink of the branch (the stiffness changed), else 0.
        """
        hot = self.hot
        if ahead == hot[_AHEAD_PREV]:       # did not move: nothing changes (as in ``step``)
            return 0
        if ahead < hot[_AHEAD_PREV]:        # reversal at x_prev
            x_prev = self.x_prev
            self.set_branch(x_prev, branch_force(x_prev, *self.branch, *self.args), -hot[_D])
            hot[_AHEAD_PREV] = hot[_D] * x
            self.set_x_prev(x)
            return _TURNED
        hot[_AHEAD_PREV] = ahead
        self.set_x_prev(x)
        while self._kinks and self._kinks[-1] <= ahead:
            self._kinks.pop()
        hot[_AHEAD_KINK] = self._kinks.pop() if self._kinks else NO_TRANSITION
        return _KINKED




def _envelope_segments(law: EPLS) -> list:
    """The envelopes' segments as ``(A, k − slope, lo, hi)`` (Python floats) for
    :func:`_solid_meets_envelopes`: the solid line ``k·x + b`` meets a segment's line
    ``F = A + slope·x`` at ``x = (A − b)/(k − slope)``, which counts inside ``lo <= x <= hi``
    (inner segments hold their own stretch, the outer ones extend to infinity)."""
    c = law.constants
    k = float(law.params.k)
    out = []
    for xs, Fs, ss in ((c.xL, c.FL, c.sL), (c.xU, c.FU, c.sU)):
        last = len(ss) - 1
        for i, slope in enumerate(ss):
            a = i + 1 if xs[i + 1] <= 0.0 else i       # the segment's anchor (exleaf.envelope)
            out.append((float(Fs[a] - slope * xs[a]), float(k - slope),
                        -np.inf if i == 0 else float(xs[i]), np.inf if i == last else float(xs[i + 1])))
    return out


def _solid_meets_envelopes(segments: list, b: float) -> list:
    """Deflections [m] where the solid line ``k·x + b`` crosses either envelope (any side);
    ``segments`` from :func:`_envelope_segments`."""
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
            raise ExleafError(f"deflection {x:.4g} m is outside {lo:g} .. {hi:g} m, where the compiled "
                              "continuous loaded length is fitted")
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
    return exu.symbolic.IfThenElse(x < knot, left, exu.symbolic.IfThenElse(x > knot, right,
                                   exu.symbolic.IfThenElse(d > 0.0, right, left)))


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
    k_L, k_UL = float(c.sL[0]), float(c.sU[0])   # the seed's lines (unused with curves)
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
        return ite(sx < 0.0, esym.min(esym.max(F, loading_curve(x)), unloading_curve(x)),
                   esym.min(esym.max(F, unloading_curve(x)), loading_curve(x)))

    def ahead(x, d, sx):
        # the envelope ahead: loading while the motion leaves the origin
        return ite(d * sx > 0.0, loading_curve(x), unloading_curve(x))

    def transition(x, u, d, b, sx):
        # b: the branch's x_y, F_y, w, s_y, g and the ramp's quadratic term (exleaf.laws.epls.branch_force)
        if c.exponential:
            return ahead(x, d, sx) - d * b["g"] * esym.exp(-u / c.length)
        if law.curved:    # the gap form of the ramp (equal to the core's tangent form)
            ramp = ahead(x, d, sx) - d * b["g"] * (1.0 - u / b["w"]) * (1.0 - u / b["w"])
        else:             # the core's form: the tangent at yield, bent at the origin only
            ramp = b["F_y"] + d * (k * u - b["quadratic"](u)) + ite(d * sx > 0.0, (k_L - b["s_y"]) * x, R(0.0))
        return ite(u >= b["w"], ahead(x, d, sx), ramp)

    def current(x, sx):
        b = branch["b"]
        if not nonlinear:       # no transition: the solid line, clipped by the caller
            return k * x + b
        d = branch["d"]
        u = d * (x - branch["x_y"])
        return ite(u > 0.0, transition(x, u, d, dict(branch, quadratic=lambda u: branch["c"] * u * u), sx),
                   k * x + b)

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
        branch_here = {"x_y": x_y, "F_y": F_y, "w": w, "s_y": s_y, "g": gap,
                       "quadratic": lambda u: (k - s_y) * u * u / (2.0 * w)}
        return ite(gap > 0.0, ite(u > 0.0, transition(x, u, d, branch_here, sx), k * x + b), k * x + b)

    def force(x, sign=None):
        sx = x if sign is None else sign
        d = branch["d"]
        # (x − x_prev)·d < 0: the step reverses the branch direction
        F = clip(ite((x - x_prev) * d < 0.0, reversed_at(x, x_prev, -d, sx), current(x, sx)), x, sx)
        return ite(sx > 0.0, R(0.0), F) if c.lift_off else F

    return force


class _Registry:
    """All leaf springs of one ``mbs`` and the post-Newton and post-step functions that serve them."""

    def __init__(self):
        self.springs: list[_Entry] = []
        self.compiled: list[_Entry] = []
        self._compiled_laws: list[_CompiledEPLS] = []
        self._cache_t = None
        self._cache = None
        self._ground_marker = None
        self._clock = [np.inf]      # time of the last post-step; inf: a solve is about to start
        self._last_event = [-np.inf]   # time of the last leaf-spring event (turning point or kink)
        self._signal_gap = JACOBIAN_SIGNAL_MIN_GAP
        self._commits = []          # (read, offset, hot, set_x_prev, spring) per compiled spring
        self.post_step = self._make_post_step()

    def ground_coordinate(self, mbs):
        if self._ground_marker is None:
            n = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
            self._ground_marker = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
        return self._ground_marker

    def add(self, entry: _Entry):
        self.springs.append(entry)
        self.python = [e for e in self.springs if not e.spring.compiled]
        self.compiled = [e for e in self.springs if e.spring.compiled]
        self._compiled_laws = [e.compiled for e in self.compiled]
        self.restart()
        self.need_start = bool(self.python) or any(e.recommend_step for e in self.springs)
        self.write_data = bool(self.python)
        self.needs_post_newton = self.need_start

    def restart(self):
        """Forget the solve in progress: the next post-step chooses the deflection readers again."""
        self._clock[0] = np.inf

    def start_state(self, mbs, entry: _Entry, t):
        # StartOfStep is constant during a step attempt: read it once per attempt.  The
        # post-Newton function clears the cache, so a repeated iteration or the next step reads
        # it again.
        if self._cache is None or self._cache_t != t:
            self._cache = np.asarray(mbs.systemData.GetDataCoordinates(_SOS))
            self._cache_t = t
        return self._cache[entry.ltg(mbs)]

    def post_newton(self, mbs, t):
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

        def post_step(mbs, t):
            # Lean on purpose: this runs after every accepted step and is most of what the
            # compiled path costs; the usual step of a spring is the two lines after ``if``.
            if t <= clock[0]:               # a new solve: pick the deflection readers again
                choose_readers(mbs)
            step = t - clock[0]
            clock[0] = t
            events = 0
            for read, offset, hot, set_x_prev, spring in commits:
                x = read() - offset
                # hot = [d·x_prev, d, d·next kink] (literal indices: no global look-ups here)
                ahead = hot[1] * x          # d·x: the distance along the branch
                if hot[0] < ahead < hot[2]:
                    hot[0] = ahead
                    set_x_prev(x)
                else:
                    events |= spring.commit_event(x, ahead)
            if events:
                events_happened(mbs, t, step)
            return True

        return post_step

    def _choose_readers(self, mbs):
        """At the first post-step of a solve: read the deflection from the force argument if exact."""
        self._last_event[0] = -np.inf
        self._signal_gap = max(JACOBIAN_SIGNAL_MIN_GAP, mbs.systemData.ODE2Size())
        settings = mbs.sys.get("simulationSettings")
        from_argument = settings is not None and settings.timeIntegration.solverType in _NEWTON_SOLVERS
        self._commits[:] = [(*c.reader(from_argument), c.hot, c.set_x_prev, c)
                            for c in self._compiled_laws]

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


def _recommended_step(mbs, e: _Entry, start_state, x_end, t):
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
            for xk in _solid_meets_envelopes(_envelope_segments(law), F_tp - law.params.k * x_tp):
                frac = (xk - x_start) / dx
                if 0.0 < frac < 1.0:
                    fractions.append(frac)
    fractions = [f for f in fractions if 0.02 < f < 0.98]
    return min(fractions) * h if fractions else -1.0


def _registry(mbs) -> _Registry:
    reg = mbs.variables.get(_REGISTRY_KEY)
    if reg is None:
        reg = _Registry()
        mbs.variables[_REGISTRY_KEY] = reg
    return reg
