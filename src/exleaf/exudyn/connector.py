"""Leaf-spring connectors for Exudyn: any exleaf force law between two markers or bodies.

How history is kept
-------------------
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

Compiled springs
----------------
``compiled=True`` replaces the Python force function by a symbolic (C++) expression of the same
law, whose history is published into named symbols after every accepted step: EPLS through
:mod:`.compiled_epls`, networks with one hidden layer (rate-independent and velocity kinds)
through :mod:`.network_connector`, the Masing law through :mod:`.masing_connector` and the tabulated
exponential law through :mod:`.fancher_connector`, all on
the base of :mod:`.compiled_base`.  The registry of an ``mbs``'s springs and the functions that
commit them are in :mod:`.connector_registry`.  The Exudyn friction law (:mod:`exleaf.laws.friction`)
with ``compiled=True`` is Exudyn's own native connector (:mod:`.friction_connector`): no Python runs
in a step.

Exudyn allows one post-Newton and one post-step function per ``mbs``; :func:`add_leaf_spring`
installs :func:`post_newton` (when a Python spring or a step recommendation needs it) and
:func:`post_step` (when a compiled spring needs it).  A model that needs its own must call
these from it and combine the results (``[error, recommended_step]`` for post-Newton).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ii

from ..errors import ExleafError
from ..laws.base import is_force_law
from ..laws.epls import EPLS, branch_force, make_state
from ..laws.epls_variable import EPLSVariable
from ..validate import number
from .connector_registry import SpringEntry, spring_registry
from .fancher_connector import can_compile_fancher
from .friction_connector import add_native_friction, is_native_friction, native_law_state
from .masing_connector import can_compile_masing
from .network_connector import can_compile

COORDINATE_MARKERS = frozenset({"NodeCoordinate", "BodyCoordinate", "BodiesRelativeTranslationCoordinate"})
#: Marker types that give a point position (2-D/3-D connection between body points).
POSITION_MARKERS = frozenset({"BodyPosition", "NodePosition", "BodyRigid", "NodeRigid", "BodyMass"})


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
        if not self.compiled or is_native_friction(self.law):
            ltg = mbs.systemData.GetNodeLTGData(self.data_node)
            data = np.asarray(mbs.systemData.GetDataCoordinates(exu.ConfigurationType.Current))[ltg]
            if self.compiled:  # Exudyn's native friction connector: its own data node
                return native_law_state(data, self.deflection(mbs), self.law, self.free_length)
            return data
        published = next(e for e in spring_registry(mbs).compiled if e.spring is self).compiled
        if not isinstance(self.law, (EPLS, EPLSVariable)):  # a network or Masing law: the state it published
            return np.array(published.state)
        x = self.deflection(mbs)
        variable = isinstance(self.law, EPLSVariable)
        xi = float(self.law.xi(x)) if variable else x  # the EPLS variable
        s = make_state(xi, branch_force(xi, *published.branch, *published.args), *published.branch)
        return np.append(s, x) if variable else s

    @property
    def force_output(self):
        """The output variable that gives the scalar spring force (for sensors)."""
        return exu.OutputVariableType.Force if self.kind == "coordinate" else exu.OutputVariableType.ForceLocal

    def force(self, mbs) -> float:
        """Spring force [N] (tension positive, so negative when compressed) right now."""
        return float(np.ravel(mbs.GetObjectOutput(self.object, self.force_output))[0])


def add_leaf_spring(
    mbs, law, markers=None, bodies=None, local_positions=None, axis=None, free_length=0.0, x0=0.0, compiled=False, recommend_step=False, name=None
) -> LeafSpring:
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
        Use the symbolic C++ force expression (same results, less Python): EPLS, also with a
        continuous loaded length (:mod:`.compiled_epls`), the Masing law
        (:mod:`.masing_connector`), the tabulated exponential law (:mod:`.fancher_connector`), and
        rate-independent and velocity networks with one hidden layer (:mod:`.network_connector`).  For the Exudyn friction law: Exudyn's native
        ``ObjectConnectorCoordinateSpringDamperExt`` (:mod:`.friction_connector`; coordinate
        markers, dynamic solver).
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
        raise TypeError(f"{type(law).__name__} is not an exleaf force law: it needs state_size, initial_state(x0, t0) and force(x, state, t)")
    if (markers is None) == (bodies is None):
        raise ExleafError("give either markers=[m0, m1] or bodies=[b0, b1], not both or neither")
    if compiled and not (
        isinstance(law, (EPLS, EPLSVariable)) or can_compile(law) or can_compile_masing(law) or can_compile_fancher(law) or is_native_friction(law)
    ):
        raise ExleafError(
            f"compiled=True needs an EPLS law (fixed or continuous length), a Masing, Fancher or Exudyn "
            f"friction law or a "
            f"rate-independent or velocity network with one hidden layer, got {getattr(law, 'name', type(law).__name__)}"
        )
    free_length = number("free_length", free_length)
    x0 = number("x0", x0)
    if bodies is not None:
        markers, kind = _markers_for_bodies(mbs, bodies, local_positions, axis)
    else:
        kind = _connection_kind(mbs, markers)
    markers = tuple(markers)

    registry = spring_registry(mbs)
    spring_id = len(registry.springs)
    name = f"leafSpring{spring_id}" if name is None else str(name)
    s0 = np.asarray(law.initial_state(x0, 0.0), dtype=float)
    if s0.shape != (law.state_size,):
        raise ExleafError(f"law.initial_state returned shape {s0.shape}, expected ({law.state_size},)")
    if compiled and is_native_friction(law):
        if kind != "coordinate" or recommend_step:
            raise ExleafError("Exudyn's native friction connector needs two coordinate markers (or bodies with an axis) and no recommend_step")
        obj, data_node = add_native_friction(mbs, law, markers, free_length, x0, name)
        spring = LeafSpring(obj, data_node, markers, kind, free_length, True, law)
        registry.add(SpringEntry(mbs, spring, spring_id, False, s0))
        return spring
    data_node = mbs.AddNode(ii.NodeGenericData(numberOfDataCoordinates=law.state_size, initialCoordinates=s0.tolist(), name=f"{name}:state"))
    if kind == "coordinate":
        item = ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=list(markers), offset=free_length, stiffness=0.0, damping=0.0, name=name)
    else:
        item = ii.ObjectConnectorSpringDamper(markerNumbers=list(markers), referenceLength=free_length, stiffness=0.0, damping=0.0, name=name)
    obj = mbs.AddObject(item)
    spring = LeafSpring(obj, data_node, markers, kind, free_length, bool(compiled), law)
    entry = SpringEntry(mbs, spring, spring_id, recommend_step, s0)
    if not compiled:
        mbs.SetObjectParameter(obj, "springForceUserFunction", entry.python_force_function(registry))
    registry.add(entry)
    if registry.newton_commit:
        mbs.SetPostNewtonUserFunction(registry.post_newton)  # the function itself: no look-ups per step
    elif registry.needs_post_newton:
        mbs.SetPostNewtonUserFunction(post_newton)
    if registry.compiled:
        # the registry's bound method: no look-up of the registry in every step
        mbs.SetPostStepUserFunction(registry.post_step)
    return spring


def leaf_springs(mbs) -> list:
    """The :class:`LeafSpring` items added to ``mbs``, in the order they were added."""
    return [e.spring for e in spring_registry(mbs).springs]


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
    return spring_registry(mbs).post_newton(mbs, t)


def post_step(mbs, t) -> bool:
    """Commit the compiled springs' states after an accepted step (installed when needed)."""
    return spring_registry(mbs).post_step(mbs, t)


def sync_leaf_springs(mbs) -> None:
    """Put the compiled springs back on the data node's initial state before another solve.

    Exudyn starts every solve from the initial coordinates, data nodes included, so the Python
    springs restart by themselves; the compiled springs' published history would carry over
    from the previous solve.  Call this between solves of the same ``mbs``.
    """
    data = np.asarray(mbs.systemData.GetDataCoordinates(exu.ConfigurationType.Initial))
    registry = spring_registry(mbs)
    for e in registry.compiled:
        e.compiled.publish_from_state(data[e.ltg(mbs)])
    registry.restart(mbs)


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
        f"({', '.join(sorted(POSITION_MARKERS))})"
    )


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
    m_rel = mbs.AddMarker(
        ii.MarkerBodiesRelativeTranslationCoordinate(
            bodyNumbers=[b0, b1], localPosition0=p0, localPosition1=p1, axis0=(axis / np.linalg.norm(axis)).tolist()
        )
    )
    return (spring_registry(mbs).ground_coordinate(mbs), m_rel), "coordinate"


def _deflection(mbs, spring: LeafSpring) -> float:
    variable = exu.OutputVariableType.Displacement if spring.kind == "coordinate" else exu.OutputVariableType.Distance
    return float(mbs.GetObjectOutput(spring.object, variable)) - spring.free_length
