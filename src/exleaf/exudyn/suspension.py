r"""Simplified leaf-spring suspension in Exudyn: chassis, axle, guide, spring on two hangers.

The model (validation ladder, stage 3)
--------------------------------------
- A chassis rigid body and an axle rigid body.  The chassis is held by a joint to the ground:
  ``fixed`` (all six axes, a test-rig frame) or ``free`` (heave only, on its own mass under
  gravity).
- The axle is guided relative to the chassis by a generic joint that leaves only the vertical
  translation free (the radius rods / guide of a real axle; in the vehicle also the roll).
- The leaf spring is one exleaf connector (:func:`~exleaf.exudyn.connector.add_leaf_spring`)
  between the axle seat and the chassis, acting along the chassis' vertical axis: any force
  law (EPLS with fixed or continuous loaded length, a network, a linear spring-damper).
- The hanger module (:mod:`exleaf.geometry.hanger`) turns the seat deflection ``δ`` and the connector
  force ``F`` into the forces at the two chassis attachment points: it gives the loaded
  length (continuous-EPLS connector) and the directions of the hanger forces, and shares ``F``
  between front and rear hanger by the lever arms (moment balance about a pinned seat, or the
  two cantilevers' stiffnesses for a clamped one).
- Excitation as on a rig: an actuator under the axle prescribes its vertical motion from a
  displacement record.
- The connector is massless unless ``leaf_mass`` gives the leaves' consistent mass on the seat
  and chassis coordinates (:mod:`exleaf.geometry.leaf_mass`, :mod:`exleaf.exudyn.suspension_inertia`).

Why the connector acts at the seat
----------------------------------
The hanger forces' resultant is the seat force.  For a pinned seat its line of action passes
through the seat (moment balance about the seat); for a clamped seat the rest is a moment
between axle and chassis that the guide joint carries, as it carries the net longitudinal
force of the two hangers.  Because the guide is rigid in those directions, the chassis and
axle motion do not change when the force is applied at the seat instead of at the hangers; the
hanger forces are then the statically equivalent split, computed from the same ``δ`` and
``F`` at every step (:func:`~exleaf.descriptions.suspension.chassis_attachment_forces`).  What is lost: a compliant guide or
a moment-transmitting seat would make the split feed back on the motion (not modelled).

Frames and signs
----------------
Vehicle frame: ``x`` forward (front hanger at ``+a`` from the seat, rear at ``−b``), ``z`` up;
the spring hangs below the chassis.  Seat deflection ``δ`` and connector force ``F`` follow the
exleaf convention (compression negative): compression moves the axle seat *up* towards the
chassis, so the axle's upward displacement from the free-spring position is ``−δ`` when the
chassis stands still.  An excitation record holds the axle displacement in the same
convention as a rig record (negative = axle pushed into the spring).  Hanger outputs are the
forces *of the spring on the chassis* at each hanger: ``vertical`` positive upwards (the
loaded spring lifts the chassis), ``longitudinal`` positive forwards.  The hanger module works
in the leaf-stack rig's frame (the mirror image in ``z``); :func:`chassis_attachment_forces`
does the conversion.

The description (spring mount, rigid parts, data file, the hanger split) is pure numpy and
lives in :mod:`exleaf.descriptions.suspension`; this module only builds and solves the Exudyn
model from it.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
import pandas as pd
from exudyn import itemInterface as ii
from exudyn.utilities import RigidBodyInertia

from ..descriptions.suspension import GRAVITY, RigidPart, SuspensionSpec, chassis_attachment_forces, static_deflection
from ..errors import ExleafError
from ..geometry.hanger import HangerGeometry
from ..geometry.hanger_friction import HangerFriction
from ..geometry.leaf_mass import LeafMass
from ..laws.base import is_force_law
from .connector import LeafSpring, add_leaf_spring
from .suspension_inertia import add_leaf_inertia, with_leaf_inertia

CHASSIS_MODES = ("fixed", "free")

#: Columns of :func:`simulate_suspension`'s frame.
COLUMNS = (
    "time",
    "excitation",
    "seat_deflection",
    "seat_force",
    "axle_z",
    "chassis_z",
    "chassis_acceleration",
    "front_vertical",
    "front_longitudinal",
    "rear_vertical",
    "rear_longitudinal",
    "loaded_length",
    "support_force_z",
)


# ----------------------------------------------------------------------------- builders


def add_rigid_body(mbs, part: RigidPart, position, gravity: bool = True, weight_share: float = 1.0):
    """A rigid body (Tait–Bryan rotations) at ``position`` [m]; returns ``(body, node)``.

    ``weight_share``: the share of its mass that gravity loads (1: all of it).
    """
    inertia = RigidBodyInertia(mass=part.mass, inertiaTensor=np.diag(part.inertia))
    body = mbs.CreateRigidBody(
        referencePosition=list(map(float, position)),
        inertia=inertia,
        gravity=[0.0, 0.0, -GRAVITY * weight_share] if gravity else [0.0, 0.0, 0.0],
        nodeType=exu.NodeType.RotationRxyz,
        show=False,
    )
    node = mbs.GetObject(body)["nodeNumber"]
    return body, node


def add_guide(mbs, chassis, axle, position, free_roll: bool = False):
    """Axle guide: a joint leaving the vertical translation (and optionally the roll) free."""
    return mbs.CreateGenericJoint(
        itemNumbers=[chassis, axle],
        position=list(map(float, position)),
        constrainedAxes=[1, 1, 0, 0 if free_roll else 1, 1, 1],
        useGlobalFrame=True,
        show=False,
    )


@dataclass
class HangerSpring:
    """A leaf spring between an axle seat and two hangers on the chassis.

    Attributes
    ----------
    spring : LeafSpring
        The connector (deflection along the chassis' downward axis at the seat).
    geometry : HangerGeometry
        The hanger module used to split the connector force.
    seat_on_chassis, seat_on_axle : ndarray
        The seat point in each body's frame [m] (coincident when the spring is free).
    """

    spring: LeafSpring
    geometry: HangerGeometry
    seat_on_chassis: np.ndarray
    seat_on_axle: np.ndarray
    name: str = ""
    hanger_friction: HangerFriction | None = None

    def attachment_forces(self, delta, force, friction=None) -> dict:
        """:func:`chassis_attachment_forces` of this spring (a deflection history in time order).

        ``friction`` overrides the spring's ``hanger_friction`` (0: frictionless normals).
        """
        fr = self.hanger_friction if friction is None else friction
        return chassis_attachment_forces(self.geometry, delta, force, friction=fr)

    def hanger_points(self, delta=0.0):
        """Hanger contact points in the chassis frame [m] (front, rear) at deflection ``delta``."""
        st = self.geometry.state(delta)
        x0, y0, z0 = self.seat_on_chassis
        return (
            np.array([x0 + float(st.front_contact[0]), y0, z0 - float(st.front_contact[1])]),
            np.array([x0 + float(st.rear_contact[0]), y0, z0 - float(st.rear_contact[1])]),
        )


def add_spring_on_hangers(
    mbs,
    law,
    geometry: HangerGeometry,
    chassis,
    axle,
    seat_on_chassis,
    seat_on_axle,
    x0: float = 0.0,
    compiled: bool = False,
    name: str = "leafSpring",
    hanger_friction=None,
) -> HangerSpring:
    """Add a leaf spring between the axle seat and the hangers on the chassis.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    law : force law
    geometry : HangerGeometry
    chassis, axle : exudyn.ObjectIndex
        Rigid bodies.
    seat_on_chassis : 3-vector
        Where the free spring's seat sits, in the chassis frame [m].
    seat_on_axle : 3-vector
        The seat on the axle, in the axle frame [m].
    x0 : float
        Seat deflection at the start [m] (the bodies must be placed consistently).
    compiled : bool
        Compiled EPLS connector (EPLS laws only).
    name : str
        Name of the connector object.
    hanger_friction : HangerFriction, float or None
        Hanger friction used to split the force between the hangers (outputs only).
    """
    seat_c = np.asarray(seat_on_chassis, dtype=float)
    seat_a = np.asarray(seat_on_axle, dtype=float)
    spring = add_leaf_spring(
        mbs,
        law,
        bodies=[chassis, axle],
        local_positions=[seat_c.tolist(), seat_a.tolist()],
        axis=[0.0, 0.0, -1.0],
        free_length=0.0,
        x0=x0,
        compiled=compiled,
        name=name,
    )
    return HangerSpring(spring, geometry, seat_c, seat_a, name, HangerFriction.from_value(hanger_friction))


# ----------------------------------------------------------------------------- the suspension


@dataclass
class Suspension:
    """The items of a built suspension (see :func:`build_suspension`)."""

    mbs: object
    spec: SuspensionSpec
    chassis: object
    axle: object
    spring: HangerSpring
    ground_joint: object
    sensors: dict = field(default_factory=dict)
    clock: np.ndarray | None = None
    leaf_mass: LeafMass | None = None
    seat_acceleration: np.ndarray | None = None


#: Height of the axle seat below the chassis reference point [m] (only sets where bodies sit).
SEAT_DROP = 0.30


def build_suspension(
    mbs, spec: SuspensionSpec, law, t, x, chassis: str = "fixed", compiled: bool = False, leaf_mass=None, seat_acceleration=None
) -> Suspension:
    """Add the simplified suspension, driven by the record ``(t, x)``, to ``mbs``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spec : SuspensionSpec
    law : force law
        The connector's law (:func:`exleaf.descriptions.suspension.connector_law`).
    t, x : ndarray
        Record times [s] (the solver clock starts at 0) and axle displacements [m] in the
        spring's convention (negative: axle pushed up into the spring).
    chassis : {"fixed", "free"}
        Chassis held by the ground (rig) or free in heave on its own mass under gravity.
    compiled : bool
        Compiled EPLS connector.
    leaf_mass : LeafMass, optional
        The leaves' consistent mass (:func:`exleaf.geometry.leaf_mass.leaf_mass`); ``None``: a
        massless spring.  See :func:`add_leaf_inertia`.
    seat_acceleration : ndarray, optional
        The seat's acceleration at the record's samples [m/s², up positive] for the leaves'
        inertia; ``None``: the second difference of the actuator's path.
    """
    if chassis not in CHASSIS_MODES:
        raise ExleafError(f"chassis must be one of {', '.join(CHASSIS_MODES)}, got {chassis!r}")
    if spec.spring.ends is not None:
        raise ExleafError("the simplified suspension hangs its spring on hangers; eye-and-shackle ends (spring.ends) are for the truck")
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    tau = t - t[0]
    x_axle0 = float(x[0])
    # seat deflection at the start: the record itself (chassis fixed), or the deflection that
    # carries the chassis' weight with the axle at the record's first value (chassis free)
    delta0 = x_axle0 if chassis == "fixed" else static_deflection(law, -spec.chassis.mass * GRAVITY)
    z_seat_axle = -x_axle0  # axle seat height above its free position
    z_chassis = z_seat_axle + delta0 + SEAT_DROP  # chassis reference point
    ground = mbs.CreateGround(referencePosition=[0.0, 0.0, 0.0], show=False)
    if leaf_mass is None:
        chassis_body, chassis_node = add_rigid_body(mbs, spec.chassis, [0.0, 0.0, z_chassis])
    else:  # the leaves' share on the chassis coordinate moves with it but has no weight
        m = spec.chassis.mass + leaf_mass.chassis
        part = RigidPart(m, spec.chassis.inertia)
        chassis_body, chassis_node = add_rigid_body(mbs, part, [0.0, 0.0, z_chassis], weight_share=spec.chassis.mass / m)
    axle_body, axle_node = add_rigid_body(mbs, spec.axle, [0.0, 0.0, z_seat_axle])
    joint_axes = [1, 1, 1, 1, 1, 1] if chassis == "fixed" else [1, 1, 0, 1, 1, 1]
    ground_joint = mbs.CreateGenericJoint(
        itemNumbers=[ground, chassis_body], position=[0.0, 0.0, z_chassis], constrainedAxes=joint_axes, useGlobalFrame=True, show=False
    )
    add_guide(mbs, chassis_body, axle_body, [0.0, 0.0, z_seat_axle])
    hs = add_spring_on_hangers(
        mbs,
        law,
        spec.spring.geometry,
        chassis_body,
        axle_body,
        [0.0, 0.0, -SEAT_DROP],
        [0.0, 0.0, 0.0],
        x0=delta0,
        compiled=compiled,
        name="suspensionLeafSpring",
        hanger_friction=spec.spring.hanger_friction,
    )

    # actuator under the axle: its vertical coordinate follows the record
    n_ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    m_axle_z = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=axle_node, coordinate=2))
    lift = np.ascontiguousarray(-(x - x_axle0))  # axle displacement upwards from the start
    n = len(x)

    def actuator(mbs_, time, item, offset):
        return float(np.interp(time, tau, lift))

    def actuator_t(mbs_, time, item, offset):
        i = int(np.clip(np.searchsorted(tau, time), 1, n - 1))
        return float((lift[i] - lift[i - 1]) / (tau[i] - tau[i - 1]))

    mbs.AddObject(
        ii.ObjectConnectorCoordinate(markerNumbers=[m_ground, m_axle_z], offset=0.0, offsetUserFunction=actuator, offsetUserFunction_t=actuator_t)
    )
    sensors = {
        "seat_force": mbs.AddSensor(
            ii.SensorObject(objectNumber=hs.spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Force)
        ),
        "seat_deflection": mbs.AddSensor(
            ii.SensorObject(objectNumber=hs.spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Displacement)
        ),
        "axle_z": mbs.AddSensor(ii.SensorBody(bodyNumber=axle_body, storeInternal=True, outputVariableType=exu.OutputVariableType.Position)),
        "chassis_z": mbs.AddSensor(ii.SensorBody(bodyNumber=chassis_body, storeInternal=True, outputVariableType=exu.OutputVariableType.Position)),
        "chassis_acceleration": mbs.AddSensor(
            ii.SensorBody(bodyNumber=chassis_body, storeInternal=True, outputVariableType=exu.OutputVariableType.Acceleration)
        ),
        "support_force": mbs.AddSensor(
            ii.SensorObject(objectNumber=ground_joint, storeInternal=True, outputVariableType=exu.OutputVariableType.ForceLocal)
        ),
    }
    sus = Suspension(mbs, spec, chassis_body, axle_body, hs, ground_joint, sensors, tau)
    if leaf_mass is not None:
        add_leaf_inertia(sus, chassis_node, leaf_mass, lift, seat_acceleration)
    return sus


def _settings(steps: int, end_time: float, tolerance: float = 1e-10, spectral_radius: float = 0.8):
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 0.0
    ti = ss.timeIntegration
    ti.numberOfSteps = int(steps)
    ti.endTime = float(end_time)
    ti.adaptiveStep = False
    ti.verboseMode = 0
    ti.newton.relativeTolerance = tolerance
    ti.generalizedAlpha.spectralRadius = spectral_radius
    return ss


def _on_clock(data, clock):
    """Sensor rows interpolated onto the record's clock (the last row per time wins)."""
    data = np.atleast_2d(np.asarray(data))
    times, keep = np.unique(data[:, 0][::-1], return_index=True)
    rows = data[::-1][keep]
    return np.column_stack([np.interp(clock, times, rows[:, j]) for j in range(1, data.shape[1])])


def simulate_suspension(
    spec: SuspensionSpec,
    law,
    t,
    x,
    chassis: str = "fixed",
    compiled: bool = False,
    steps_per_sample: int = 1,
    tolerance: float = 1e-10,
    solver: str = "dynamic",
    leaf_mass=None,
    seat_acceleration=None,
):
    """Drive the suspension's axle through a displacement record.

    Parameters
    ----------
    spec : SuspensionSpec
    law : force law
    t, x : array_like
        Record times [s] (strictly increasing, even steps) and axle displacements [m]
        (spring convention, negative: axle pushed into the spring).
    chassis : {"fixed", "free"}
    compiled : bool
        Compiled EPLS connector.
    steps_per_sample : int
        Solver steps per record interval.
    tolerance : float
        Newton's relative tolerance.
    solver : {"dynamic", "static"}
        Generalized-alpha time integration, or quasi-static load steps (one per solver step;
        inertia and the chassis' free heave play no part, so use it with ``chassis="fixed"``).
    leaf_mass : LeafMass, optional
        The leaves' consistent mass (:func:`exleaf.geometry.leaf_mass.leaf_mass`, dynamic solver
        only): the chassis carries ``M_cc``, the coupling ``M_sc`` loads it with the seat's
        acceleration, and the frame's seat and hanger forces carry the leaves' inertia.
        ``None`` (default): a massless spring.
    seat_acceleration : array_like, optional
        With ``leaf_mass``: the seat's acceleration at the record's samples [m/s², up positive]
        (e.g. :func:`~exleaf.exudyn.suspension_inertia.integrator_acceleration`, the one another
        model's integrator gives the same path); ``None``: the second difference of the
        actuator's path (:func:`~exleaf.exudyn.suspension_inertia.seat_acceleration`).

    Returns
    -------
    frame : pandas.DataFrame
        :data:`COLUMNS` at the record's samples (time from the record).
    info : dict
        ``wall_time_s``, ``simulated_time_s``, ``steps``, ``cost_per_simulated_second``.
    """
    if not is_force_law(law):
        raise TypeError(f"{type(law).__name__} is not an exleaf force law")
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.shape != x.shape or t.size < 2:
        raise ExleafError("t and x must be 1-D arrays of equal length >= 2")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))) or np.any(np.diff(t) <= 0):
        raise ExleafError("record times must increase strictly and all values be finite")
    dt = np.diff(t)
    if np.ptp(dt) > 1e-6 * dt.mean():
        raise ExleafError("the suspension needs an evenly sampled record (resample it first)")
    steps_per_sample = int(steps_per_sample)
    if steps_per_sample < 1:
        raise ExleafError("steps_per_sample must be >= 1")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    if solver not in ("dynamic", "static"):
        raise ExleafError(f"solver must be 'dynamic' or 'static', got {solver!r}")
    if leaf_mass is not None and (solver != "dynamic" or not isinstance(leaf_mass, LeafMass)):
        raise ExleafError("leaf_mass must be a LeafMass (exleaf.geometry.leaf_mass) and needs the dynamic solver")
    if seat_acceleration is not None:
        seat_acceleration = np.asarray(seat_acceleration, dtype=float)
        if leaf_mass is None or seat_acceleration.shape != t.shape or not np.all(np.isfinite(seat_acceleration)):
            raise ExleafError("seat_acceleration needs leaf_mass and one finite value per record sample")
    sus = build_suspension(mbs, spec, law, t, x, chassis=chassis, compiled=compiled, leaf_mass=leaf_mass, seat_acceleration=seat_acceleration)
    mbs.Assemble()
    steps = (t.size - 1) * steps_per_sample
    ss = _settings(steps, float(sus.clock[-1]), tolerance)
    law.force(x[0], law.initial_state(x[0]), t[0])  # compile the law's one-sample kernel outside the timed solve
    wall0 = _time.perf_counter()
    try:
        if solver == "static":
            st = ss.staticSolver
            st.numberOfLoadSteps = steps
            st.loadStepDuration = float(sus.clock[-1])
            st.useLoadFactor = False
            st.adaptiveStep = False
            st.verboseMode = 0
            st.newton.relativeTolerance = tolerance
            mbs.SolveStatic(ss)
        else:
            mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except Exception as e:  # exudyn raises its own error types; one line for the user
        raise ExleafError(f"suspension solve failed: {(str(e).splitlines() or [type(e).__name__])[0]}") from None
    wall = _time.perf_counter() - wall0
    frame = suspension_frame(sus, t, x)
    info = {"wall_time_s": wall, "simulated_time_s": float(sus.clock[-1]), "steps": steps, "cost_per_simulated_second": wall / float(sus.clock[-1])}
    return frame, info


def suspension_frame(sus: Suspension, t, x) -> pd.DataFrame:
    """The outputs of a solved :class:`Suspension` at the record's samples."""
    mbs = sus.mbs
    get = {k: _on_clock(mbs.GetSensorStoredData(s), sus.clock) for k, s in sus.sensors.items()}
    delta = get["seat_deflection"][:, 0] - sus.spring.spring.free_length
    F = get["seat_force"][:, 0]
    hf = sus.spring.attachment_forces(delta, F)
    seat_force, front, rear = F, hf["front_vertical"], hf["rear_vertical"]
    if sus.leaf_mass is not None:
        seat_force, front, rear = with_leaf_inertia(sus.leaf_mass, sus.seat_acceleration, get["chassis_acceleration"][:, 2], F, front, rear)
    return pd.DataFrame(
        {
            "time": np.asarray(t, dtype=float),
            "excitation": np.asarray(x, dtype=float),
            "seat_deflection": delta,
            "seat_force": seat_force,
            "axle_z": get["axle_z"][:, 2],
            "chassis_z": get["chassis_z"][:, 2],
            "chassis_acceleration": get["chassis_acceleration"][:, 2],
            "front_vertical": front,
            "front_longitudinal": hf["front_longitudinal"],
            "rear_vertical": rear,
            "rear_longitudinal": hf["rear_longitudinal"],
            "loaded_length": hf["loaded_length"],
            "support_force_z": get["support_force"][:, 2],
        }
    )
