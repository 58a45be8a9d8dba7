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
- The hanger module (:mod:`exleaf.hanger`) turns the seat deflection ``δ`` and the connector
  force ``F`` into the forces at the two chassis attachment points: it gives the loaded
  length (continuous-EPLS connector) and the directions of the hanger forces, and shares ``F``
  between front and rear hanger by the lever arms (moment balance about a pinned seat, or the
  two cantilevers' stiffnesses for a clamped one).
- Excitation as on a rig: an actuator under the axle prescribes its vertical motion from a
  displacement record.

Why the connector acts at the seat
----------------------------------
The hanger forces' resultant is the seat force.  For a pinned seat its line of action passes
through the seat (moment balance about the seat); for a clamped seat the rest is a moment
between axle and chassis that the guide joint carries, as it carries the net longitudinal
force of the two hangers.  Because the guide is rigid in those directions, the chassis and
axle motion do not change when the force is applied at the seat instead of at the hangers; the
hanger forces are then the statically equivalent split, computed from the same ``δ`` and
``F`` at every step (:func:`chassis_attachment_forces`).  What is lost: a compliant guide or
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

Data file (``data/suspension/*.json``), paths relative to the file
------------------------------------------------------------------
::

    {"name": ..., "source": ...,
     "spring": {"params": "../params/x.json",            # EPLS parameters (any layout)
                "linear": {"k": N/m, "c": N*s/m},        # optional baseline
                "network": "path/to/model.json",          # optional trained network
                "hangers": "../hangers/x.json" | {...},    # hanger file or inline
                "beam": {"camber_radius": m, "seat": "clamped", "clamp_half_length": m}
                        | {"stack": "../springs/x.json"},  # geometry from a leaf-stack file
                "hanger_friction": mu | {"mu": mu, "stick_stiffness": N/m}},  # optional, for the split
     "axle": {"mass": kg, "inertia": [Ixx, Iyy, Izz]},
     "chassis": {"mass": kg, "inertia": [Ixx, Iyy, Izz]}}
"""

from __future__ import annotations

import inspect
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import exudyn as exu
import numpy as np
import pandas as pd
from exudyn import itemInterface as ii
from exudyn.utilities import RigidBodyInertia

from ..errors import ExleafError
from ..validate import number, read_json
from ..hanger import HangerGeometry, Hangers, hangers_from_dict, load_hangers
from ..hanger_friction import HangerFriction
from ..laws import EPLS, LinearSpring
from ..laws.base import is_force_law
from ..laws.epls_variable import EPLSVariable
from ..params import EPLSParams, LinearParams, load_params
from .connector import LeafSpring, add_leaf_spring

GRAVITY = 9.81
#: Options the installed connector takes (its interface is still moving; see the report).
_CONNECTOR_OPTIONS = frozenset(inspect.signature(add_leaf_spring).parameters)
CONNECTOR_KINDS = ("epls", "epls_variable", "linear", "network")
CHASSIS_MODES = ("fixed", "free")

#: Columns of :func:`simulate_suspension`'s frame.
COLUMNS = ("time", "excitation", "seat_deflection", "seat_force", "axle_z", "chassis_z",
           "chassis_acceleration", "front_vertical", "front_longitudinal", "rear_vertical",
           "rear_longitudinal", "loaded_length", "support_force_z")


# ----------------------------------------------------------------------------- data

def _num(where: str, value, positive: bool = False) -> float:
    return number(where, value, positive=positive)


def _read_json(path: Path) -> dict:
    d = read_json(path, "data file")
    if not isinstance(d, dict):
        raise ExleafError(f"{path} must hold a JSON object")
    return d


def _check_keys(d: dict, allowed: set, where: str) -> None:
    if not isinstance(d, dict):
        raise ExleafError(f"{where} must be a JSON object")
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise ExleafError(f"{where}: unknown key(s) {', '.join(unknown)}")


@dataclass(frozen=True)
class RigidPart:
    """Mass [kg] and principal inertias ``(Ixx, Iyy, Izz)`` [kg·m²] of a rigid body."""

    mass: float
    inertia: tuple

    def __post_init__(self):
        object.__setattr__(self, "mass", _num("mass", self.mass, positive=True))
        inertia = tuple(_num("inertia", v, positive=True) for v in self.inertia)
        if len(inertia) != 3:
            raise ExleafError("inertia needs three principal values [Ixx, Iyy, Izz] kg*m^2")
        object.__setattr__(self, "inertia", inertia)

    @classmethod
    def from_dict(cls, d, where: str) -> "RigidPart":
        _check_keys(d, {"mass", "inertia"}, where)
        if "mass" not in d or "inertia" not in d:
            raise ExleafError(f"{where} needs 'mass' [kg] and 'inertia' [Ixx, Iyy, Izz]")
        return cls(d["mass"], tuple(d["inertia"]))

    def exudyn_inertia(self):
        return RigidBodyInertia(mass=self.mass, inertiaTensor=np.diag(self.inertia))


@dataclass(frozen=True)
class SpringMount:
    """One leaf spring on its pair of hangers, with the force laws a user may put in it.

    Attributes
    ----------
    params : EPLSParams
        EPLS parameters (at any layout; carried to the hangers' layout by Eq. 3.8).
    geometry : HangerGeometry
        Hangers, free camber and seat model.
    linear : LinearParams or None
        Linear spring-damper baseline at the hangers' layout.
    network : Path or None
        A trained network model file.
    hanger_friction : HangerFriction or None
        Friction between the spring's ends and the hangers, used when splitting the connector
        force (:func:`chassis_attachment_forces`); ``None``: frictionless normals.  A number
        ``μ`` or a dict (:meth:`HangerFriction.from_value`) is accepted.
    """

    params: EPLSParams
    geometry: HangerGeometry
    linear: LinearParams | None = None
    network: Path | None = None
    hanger_friction: HangerFriction | None = None

    def __post_init__(self):
        object.__setattr__(self, "hanger_friction", HangerFriction.from_value(self.hanger_friction))

    @property
    def layout(self):
        return self.geometry.layout


def spring_mount_from_dict(d: dict, base: Path) -> SpringMount:
    """Build a :class:`SpringMount` from the ``spring`` block of a data file.

    Relative paths are resolved against ``base`` (the data file's folder).
    """
    _check_keys(d, {"params", "linear", "network", "hangers", "beam", "hanger_friction", "note"}, "spring")
    for key in ("params", "hangers", "beam"):
        if key not in d:
            raise ExleafError(f"spring block needs '{key}'")
    params = load_params(base / d["params"])
    if not isinstance(params, EPLSParams):
        raise ExleafError("spring.params must be an EPLS parameter file")
    h = d["hangers"]
    hangers = load_hangers(base / h) if isinstance(h, str) else hangers_from_dict(h, name="inline")
    geometry = _geometry_from_dict(d["beam"], hangers, base)
    params = params.with_layout(hangers.layout)
    linear = None
    if "linear" in d:
        _check_keys(d["linear"], {"k", "c", "source"}, "spring.linear")
        linear = LinearParams(k=d["linear"]["k"], c=d["linear"].get("c", 0.0), layout=hangers.layout,
                              source=d["linear"].get("source", "data file"))
    network = base / d["network"] if "network" in d else None
    return SpringMount(params, geometry, linear, network, d.get("hanger_friction"))


def _geometry_from_dict(beam: dict, hangers: Hangers, base: Path) -> HangerGeometry:
    _check_keys(beam, {"camber_radius", "seat", "clamp_half_length", "stack", "beam"}, "spring.beam")
    if "stack" in beam:
        from ..hanger import geometry_for_spring
        from ..stack import load_spring

        return geometry_for_spring(load_spring(str(base / beam["stack"])), hangers, beam.get("beam", "stack"))
    if "camber_radius" not in beam:
        raise ExleafError("spring.beam needs 'camber_radius' [m] (null: straight) or 'stack'")
    return HangerGeometry(hangers, beam["camber_radius"], beam.get("seat", "pinned"),
                          beam.get("clamp_half_length", 0.0))


@dataclass(frozen=True)
class SuspensionSpec:
    """A simplified suspension as its data file describes it."""

    name: str
    source: str
    spring: SpringMount
    axle: RigidPart
    chassis: RigidPart


def load_suspension(path) -> SuspensionSpec:
    """Read a suspension data file (``data/suspension/*.json``; see the module notes)."""
    path = Path(path)
    d = _read_json(path)
    _check_keys(d, {"name", "source", "spring", "axle", "chassis", "note"}, str(path))
    if not str(d.get("source", "")).strip():
        raise ExleafError(f"{path}: a suspension file needs a non-empty 'source'")
    for key in ("spring", "axle", "chassis"):
        if key not in d:
            raise ExleafError(f"{path}: missing '{key}'")
    return SuspensionSpec(str(d.get("name", path.stem)), d["source"],
                          spring_mount_from_dict(d["spring"], path.parent),
                          RigidPart.from_dict(d["axle"], "axle"), RigidPart.from_dict(d["chassis"], "chassis"))


# ----------------------------------------------------------------------------- laws

def connector_law(mount: SpringMount, kind: str, params=None):
    """The force law of one connector kind for a spring mount.

    Parameters
    ----------
    mount : SpringMount
    kind : {"epls", "epls_variable", "linear", "network"}
        ``epls``: EPLS at the hangers' free layout (fixed loaded length); ``epls_variable``:
        EPLS whose loaded length follows the hanger contacts (:class:`EPLSVariable`);
        ``linear``: the linear spring-damper; ``network``: the trained network file.
    params : EPLSParams, LinearParams or force law, optional
        Override the data file's parameters (e.g. freshly identified ones); a force law is
        used as it is.
    """
    if params is not None and is_force_law(params):
        return params
    if kind not in CONNECTOR_KINDS:
        raise ExleafError(f"unknown connector kind {kind!r}; known: {', '.join(CONNECTOR_KINDS)}")
    if kind in ("epls", "epls_variable"):
        p = mount.params if params is None else params
        if not isinstance(p, EPLSParams):
            raise ExleafError(f"connector {kind!r} needs EPLS parameters")
        p = p.with_layout(mount.layout)
        return EPLS(p) if kind == "epls" else EPLSVariable(p, mount.geometry)
    if kind == "linear":
        p = mount.linear if params is None else params
        if not isinstance(p, LinearParams):
            raise ExleafError("connector 'linear' needs linear parameters (spring.linear in the data file)")
        return LinearSpring(p)
    if mount.network is None:
        raise ExleafError("connector 'network' needs spring.network (a trained model file)")
    from ..models import load_law

    return load_law(mount.network)


def static_deflection(law, force: float, x_max: float = -0.3) -> float:
    """Deflection [m] at which ``law``, loaded from rest along a ramp, first carries ``force`` [N].

    The law's loading curve is sampled on one slow monotone ramp from 0 to ``x_max`` (so slow
    that rate-dependent laws, a damper or a velocity network, add nothing), the first crossing
    is bracketed there and refined by bisection.
    """
    force = float(force)
    if force == 0.0:
        return 0.0

    def curve(x_end, n):
        ramp = np.linspace(0.0, x_end, n)
        return ramp, law.simulate(ramp, np.linspace(0.0, 1e9, n))

    xs, Fs = curve(float(x_max), 301)
    hit = np.flatnonzero((Fs[1:] - force) * (Fs[:-1] - force) <= 0)
    if hit.size == 0:
        raise ExleafError(f"the spring cannot carry {force:.6g} N within {x_max} m of deflection "
                          f"(its loading curve reaches {Fs.min():.6g} N)")
    lo, hi = xs[hit[0]], xs[hit[0] + 1]
    f_lo = Fs[hit[0]]
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        f_mid = curve(mid, 301)[1][-1]
        if (f_mid - force) * (f_lo - force) <= 0:
            hi = mid
        else:
            lo, f_lo = mid, f_mid
    return 0.5 * (lo + hi)


# ----------------------------------------------------------------------------- hanger split

def chassis_attachment_forces(geometry: HangerGeometry, delta, force, friction=None) -> dict:
    """Forces of the spring on the chassis at the two hangers (vehicle frame, see module notes).

    Parameters
    ----------
    geometry : HangerGeometry
    delta : array_like
        Seat deflection [m] (compression negative).
    force : array_like
        Connector force [N] (compression negative).
    friction : HangerFriction, float or None
        Friction between spring ends and hangers (:mod:`exleaf.hanger_friction`; a number is
        ``μ`` with an instant switch at reversals); ``None`` or 0: the hanger module's
        frictionless contact normals.  With friction each hanger force leans from its contact
        normal by up to the friction angle ``atan(μ)``, against the spring end's slip: as the
        spring is compressed and flattens its ends slide outwards, so the force on the spring
        turns inwards (towards the seat) and the force on the chassis outwards; on release the
        other way, after the stick that the friction model's stick stiffness gives.  The split
        is solved again with the leaning directions, so the vertical forces still sum to the
        seat force.  The normal forces that set each hanger's friction capacity are those of
        the frictionless split.

    Returns
    -------
    dict of ndarray
        ``front_vertical``, ``front_longitudinal``, ``rear_vertical``, ``rear_longitudinal``
        [N] (vertical positive up, longitudinal positive forward), ``seat_longitudinal`` [N]
        (the net longitudinal force the guide carries, on the chassis), ``loaded_length`` [m],
        ``front_angle``, ``rear_angle`` [rad] (inclination of each hanger force from the
        vertical, positive when it leans towards the seat).
    """
    d = np.asarray(delta, dtype=float)
    F = np.asarray(force, dtype=float)
    st = geometry.state(d)
    fr = HangerFriction.from_value(friction, "hanger friction")
    if fr is None:
        hf = geometry.hanger_forces(d, F)
    else:
        if d.ndim != 1:
            raise ExleafError("hanger friction needs a deflection history (1-D, in time order)")
        normal = geometry.hanger_forces(d, F)
        hf = geometry.hanger_forces(d, F, lean=fr.lean(d, normal["N_front"]),
                                    lean_rear=fr.lean(d, normal["N_rear"]))
    (fx, fz), (rx, rz) = hf["front"], hf["rear"]
    seat_x = hf["seat_x"]
    # rig frame -> vehicle frame (mirror z), then the reaction: the spring's force on the chassis
    zero = 0.0 * d
    return {"front_vertical": np.asarray(fz, dtype=float) + zero,
            "front_longitudinal": -np.asarray(fx, dtype=float) + zero,
            "rear_vertical": np.asarray(rz, dtype=float) + zero,
            "rear_longitudinal": -np.asarray(rx, dtype=float) + zero,
            "seat_longitudinal": np.asarray(seat_x, dtype=float) + zero,
            "loaded_length": np.asarray(st.L, dtype=float),
            "front_angle": np.arctan2(fx, fz) + zero,
            "rear_angle": np.arctan2(-np.asarray(rx), rz) + zero}


# ----------------------------------------------------------------------------- builders

def add_rigid_body(mbs, part: RigidPart, position, gravity: bool = True):
    """A rigid body (Tait–Bryan rotations) at ``position`` [m]; returns ``(body, node)``."""
    body = mbs.CreateRigidBody(referencePosition=list(map(float, position)), inertia=part.exudyn_inertia(),
                               gravity=[0.0, 0.0, -GRAVITY] if gravity else [0.0, 0.0, 0.0],
                               nodeType=exu.NodeType.RotationRxyz, show=False)
    node = mbs.GetObject(body)["nodeNumber"]
    return body, node


def add_guide(mbs, chassis, axle, position, free_roll: bool = False):
    """Axle guide: a joint leaving the vertical translation (and optionally the roll) free."""
    return mbs.CreateGenericJoint(itemNumbers=[chassis, axle], position=list(map(float, position)),
                                  constrainedAxes=[1, 1, 0, 0 if free_roll else 1, 1, 1],
                                  useGlobalFrame=True, show=False)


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
        return (np.array([x0 + float(st.front_contact[0]), y0, z0 - float(st.front_contact[1])]),
                np.array([x0 + float(st.rear_contact[0]), y0, z0 - float(st.rear_contact[1])]))


def add_spring_on_hangers(mbs, law, geometry: HangerGeometry, chassis, axle, seat_on_chassis, seat_on_axle,
                          x0: float = 0.0, compiled: bool = False, mirror_state: bool = True,
                          name: str = "leafSpring", hanger_friction=None) -> HangerSpring:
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
    mirror_state : bool
        Compiled connector only: also copy the state into the data node each step, if the
        installed :func:`~exleaf.exudyn.connector.add_leaf_spring` offers the choice.
    name : str
        Name of the connector object.
    hanger_friction : HangerFriction, float or None
        Hanger friction used to split the force between the hangers (outputs only).
    """
    seat_c = np.asarray(seat_on_chassis, dtype=float)
    seat_a = np.asarray(seat_on_axle, dtype=float)
    extra = {"mirror_state": mirror_state} if "mirror_state" in _CONNECTOR_OPTIONS else {}
    spring = add_leaf_spring(mbs, law, bodies=[chassis, axle], local_positions=[seat_c.tolist(), seat_a.tolist()],
                             axis=[0.0, 0.0, -1.0], free_length=0.0, x0=x0, compiled=compiled, name=name, **extra)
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


#: Height of the axle seat below the chassis reference point [m] (only sets where bodies sit).
SEAT_DROP = 0.30


def build_suspension(mbs, spec: SuspensionSpec, law, t, x, chassis: str = "fixed",
                     compiled: bool = False) -> Suspension:
    """Add the simplified suspension, driven by the record ``(t, x)``, to ``mbs``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spec : SuspensionSpec
    law : force law
        The connector's law (:func:`connector_law`).
    t, x : ndarray
        Record times [s] (the solver clock starts at 0) and axle displacements [m] in the
        spring's convention (negative: axle pushed up into the spring).
    chassis : {"fixed", "free"}
        Chassis held by the ground (rig) or free in heave on its own mass under gravity.
    compiled : bool
        Compiled EPLS connector.
    """
    if chassis not in CHASSIS_MODES:
        raise ExleafError(f"chassis must be one of {', '.join(CHASSIS_MODES)}, got {chassis!r}")
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    tau = t - t[0]
    x_axle0 = float(x[0])
    # seat deflection at the start: the record itself (chassis fixed), or the deflection that
    # carries the chassis' weight with the axle at the record's first value (chassis free)
    delta0 = x_axle0 if chassis == "fixed" else static_deflection(law, -spec.chassis.mass * GRAVITY)
    z_seat_axle = -x_axle0                      # axle seat height above its free position
    z_chassis = z_seat_axle + delta0 + SEAT_DROP  # chassis reference point
    ground = mbs.CreateGround(referencePosition=[0.0, 0.0, 0.0], show=False)
    chassis_body, _ = add_rigid_body(mbs, spec.chassis, [0.0, 0.0, z_chassis])
    axle_body, axle_node = add_rigid_body(mbs, spec.axle, [0.0, 0.0, z_seat_axle])
    joint_axes = [1, 1, 1, 1, 1, 1] if chassis == "fixed" else [1, 1, 0, 1, 1, 1]
    ground_joint = mbs.CreateGenericJoint(itemNumbers=[ground, chassis_body], position=[0.0, 0.0, z_chassis],
                                          constrainedAxes=joint_axes, useGlobalFrame=True, show=False)
    add_guide(mbs, chassis_body, axle_body, [0.0, 0.0, z_seat_axle])
    hs = add_spring_on_hangers(mbs, law, spec.spring.geometry, chassis_body, axle_body,
                               [0.0, 0.0, -SEAT_DROP], [0.0, 0.0, 0.0], x0=delta0, compiled=compiled,
                               name="suspensionLeafSpring", hanger_friction=spec.spring.hanger_friction)

    # actuator under the axle: its vertical coordinate follows the record
    n_ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    m_axle_z = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=axle_node, coordinate=2))
    lift = np.ascontiguousarray(-(x - x_axle0))    # axle displacement upwards from the start
    n = len(x)

    def actuator(mbs_, time, item, offset):
        return float(np.interp(time, tau, lift))

    def actuator_t(mbs_, time, item, offset):
        i = int(np.clip(np.searchsorted(tau, time), 1, n - 1))
        return float((lift[i] - lift[i - 1]) / (tau[i] - tau[i - 1]))

    mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=[m_ground, m_axle_z], offset=0.0,
                                               offsetUserFunction=actuator, offsetUserFunction_t=actuator_t))
    sensors = {
        "seat_force": mbs.AddSensor(ii.SensorObject(objectNumber=hs.spring.object, storeInternal=True,
                                                    outputVariableType=exu.OutputVariableType.Force)),
        "seat_deflection": mbs.AddSensor(ii.SensorObject(objectNumber=hs.spring.object, storeInternal=True,
                                                         outputVariableType=exu.OutputVariableType.Displacement)),
        "axle_z": mbs.AddSensor(ii.SensorBody(bodyNumber=axle_body, storeInternal=True,
                                              outputVariableType=exu.OutputVariableType.Position)),
        "chassis_z": mbs.AddSensor(ii.SensorBody(bodyNumber=chassis_body, storeInternal=True,
                                                 outputVariableType=exu.OutputVariableType.Position)),
        "chassis_acceleration": mbs.AddSensor(ii.SensorBody(bodyNumber=chassis_body, storeInternal=True,
                                                            outputVariableType=exu.OutputVariableType.Acceleration)),
        "support_force": mbs.AddSensor(ii.SensorObject(objectNumber=ground_joint, storeInternal=True,
                                                       outputVariableType=exu.OutputVariableType.ForceLocal)),
    }
    return Suspension(mbs, spec, chassis_body, axle_body, hs, ground_joint, sensors, tau)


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


def simulate_suspension(spec: SuspensionSpec, law, t, x, chassis: str = "fixed", compiled: bool = False,
                        steps_per_sample: int = 1, tolerance: float = 1e-10, solver: str = "dynamic"):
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
    sus = build_suspension(mbs, spec, law, t, x, chassis=chassis, compiled=compiled)
    mbs.Assemble()
    steps = (t.size - 1) * steps_per_sample
    if solver not in ("dynamic", "static"):
        raise ExleafError(f"solver must be 'dynamic' or 'static', got {solver!r}")
    ss = _settings(steps, float(sus.clock[-1]), tolerance)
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
    info = {"wall_time_s": wall, "simulated_time_s": float(sus.clock[-1]), "steps": steps,
            "cost_per_simulated_second": wall / float(sus.clock[-1])}
    return frame, info


def suspension_frame(sus: Suspension, t, x) -> pd.DataFrame:
    """The outputs of a solved :class:`Suspension` at the record's samples."""
    mbs = sus.mbs
    get = {k: _on_clock(mbs.GetSensorStoredData(s), sus.clock) for k, s in sus.sensors.items()}
    delta = get["seat_deflection"][:, 0] - sus.spring.spring.free_length
    F = get["seat_force"][:, 0]
    hf = sus.spring.attachment_forces(delta, F)
    return pd.DataFrame({
        "time": np.asarray(t, dtype=float), "excitation": np.asarray(x, dtype=float),
        "seat_deflection": delta, "seat_force": F,
        "axle_z": get["axle_z"][:, 2], "chassis_z": get["chassis_z"][:, 2],
        "chassis_acceleration": get["chassis_acceleration"][:, 2],
        "front_vertical": hf["front_vertical"], "front_longitudinal": hf["front_longitudinal"],
        "rear_vertical": hf["rear_vertical"], "rear_longitudinal": hf["rear_longitudinal"],
        "loaded_length": hf["loaded_length"],
        "support_force_z": get["support_force"][:, 2]})
