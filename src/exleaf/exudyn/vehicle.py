r"""A 3D truck-like vehicle on four leaf springs (validation ladder, stage 4).

A rigid chassis and two solid axles, each axle guided relative to the chassis so that only its
heave and roll are free, four leaf springs on hangers or on an eye and a shackle (one exleaf
connector each, between the axle seat and the chassis, along the chassis' vertical axis; hanger
forces from the hanger module, pin forces from the eye-and-shackle geometry), optional viscous
shock absorbers beside the springs, and four tyres as vertical spring-dampers with lift-off,
held horizontally by their linear lateral and longitudinal stiffness (with the springs' lateral
and roll stiffness: :mod:`exleaf.descriptions.vehicle_small_angle`).  The vehicle stands still in ``x`` while the road moves under it
at the driving speed: the front wheels see the profile at ``s = v·t``, the rear wheels at
``s = v·t − l`` (``l`` the wheelbase); the left and right wheels run on their own tracks.

Model
-----
The vehicle's motion is written in the small-angle coordinates of
:mod:`exleaf.descriptions.vehicle_small_angle`: the chassis' six and one seat lift per spring
(ten coordinates, one ``ObjectGenericODE2`` with the constant mass matrix, geometric stiffness
and weight); each leaf spring and its damper act on their seat lift (a spring's deflection is
one coordinate), each tyre on its wheel centre's height, a coordinate of its own tied to the
ten by one linear constraint (``ObjectConnectorCoordinateVector``).  Springs, dampers and tyres
keep their whole force laws; only the kinematics is linearised in the rotations.  Why: with
three rigid bodies and two generic joints (18 coordinates, 12 constraint equations) a Newton
iteration cost about 9 µs and the rotations' nonlinearity took three per step (the truck with
Exudyn's native linear springs 31 µs per 5 ms step); the linear model converges in one
iteration at about 6 µs per step (``benchmarks/vehicle_step_cost.md``).  What it costs: terms of
the order of the angles (the chassis rolls up to ±0.05 rad on ISO class C at 20 m/s): against
the rigid-body truck the study's ride and load figures move by up to about 0.5 %
(``test_small_angle_model_moves_as_the_rigid_body_truck_for_small_motions`` checks the two
models agree for small motions).  The seat acceleration and the chassis height are evaluated
to second order in the angles from the coordinates (:meth:`~exleaf.descriptions.vehicle_small_angle.SmallAngleModel.point_acceleration`).

Tyres
-----
A vertical contact: compression ``c = r(t) + c0 − w`` (``r`` the road height under the
wheel, averaged over the tyre's static contact length unless the drive asks for a point
contact: :func:`~exleaf.descriptions.vehicle.wheel_profiles`; ``c0`` the static compression,
``w`` the wheel centre's height change from rest) gives the force
``min(max(0, k_t·c + c_t·(ṙ − ẇ)), 2·k_t·c)`` upwards on the axle (``c > 0``; 0 off the road):
the wheel leaves the road when it would have to pull, and the damper's share is bounded by the
spring's both ways, so the force goes to zero with the compression.  Without the upper bound a
wheel landing at ``ċ > 0`` meets a force jump of ``c_t·ċ`` at ``c = 0``, on which Newton's
iteration can cycle between the two sides of the contact without converging; the bound acts
only while ``c < c_t·ċ/k_t`` (``c_t/k_t`` is a fraction of a millisecond for the truck's
tyres).  The force is a compiled (symbolic) Exudyn function; the road height and rate at
the end of each step are published to it by one pre-step function for all four wheels.

Start
-----
The vehicle starts on its static equilibrium: each spring loaded from free along its loading
curve to its share of the chassis weight (:func:`~exleaf.descriptions.suspension.static_deflection`),
each tyre compressed by its wheel load; all coordinates are zero there (the data file's
geometry is the ride height at rest).  Roads start with a flat lead-in.

Frames: ``x`` forward, ``y`` left, ``z`` up; front axle at ``x = 0``, rear axle at ``x = −l``.

The description (axles, tyres, the data file, drives) and the small-angle matrices are pure
numpy and live in :mod:`exleaf.descriptions.vehicle` and
:mod:`exleaf.descriptions.vehicle_small_angle`; this module only builds and solves the Exudyn
model.
"""

from __future__ import annotations

import itertools
import time as _time
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
import pandas as pd
from exudyn import itemInterface as ii

from ..descriptions.suspension import eye_shackle_attachment_forces, static_deflection
from ..descriptions.vehicle import AXLES, Drive, Tyre, VehicleSpec, static_tyre_deflection, wheel_profiles
from ..descriptions.vehicle_small_angle import COORDINATES, SIDES, SmallAngleModel, small_angle_model
from ..errors import ExleafError
from ..geometry.hanger_friction import HangerFriction
from ..geometry.shackle import EyeShackleGeometry
from ..laws.base import is_force_law
from ..validate import number
from .connector import add_leaf_spring
from .suspension import HangerSpring, _on_clock

_ROAD_IDS = itertools.count()


# ----------------------------------------------------------------------------- the road input


class _RoadInput:
    """Publishes road height and rate under each wheel to the tyres' compiled force functions.

    The road under every wheel is tabulated once at the step ends ``k·h``; the pre-step function
    only copies one row per axle into a named symbolic vector ``[r_left, ṙ_left, r_right,
    ṙ_right]`` (Exudyn 1.13.6 aborts on indexing named vectors longer than 7).  Exudyn calls the
    pre-step function with the time at the *end* of the step it is about to solve (the time of
    that step's force evaluations), so that is the row it publishes.

    Writing the table into the tyres' expressions instead (a balanced ``IfThenElse`` tree over
    the step ends, no Python in the step) was measured slower in the bench vehicle: eight
    12-level lookups in every force evaluation cost more than one Python call per step.
    """

    def __init__(self, spec: VehicleSpec, drive: Drive, h: float, steps: int):
        esym = exu.symbolic
        self.drive = drive
        self.h = float(h)
        t = np.arange(int(steps) + 1) * self.h
        offsets = {"front": 0.0, "rear": -float(spec.wheelbase)}
        profiles = wheel_profiles(spec, drive)
        self.table = {}
        self.vectors = {}
        for axle in AXLES:
            cols = []
            for prof in profiles[axle]:
                r, rd = prof.under_wheel(t, drive.speed, offsets[axle])
                cols += [r, rd]
            self.table[axle] = np.column_stack(cols).tolist()
            # a process-wide counter, not id(self): ids of freed objects are reused, and a
            # symbolic name that comes back would tie a new model to an old model's vector
            self.vectors[axle] = esym.Vector(f"exleafRoad{axle}{next(_ROAD_IDS)}", self.table[axle][0])
        self._last = len(t) - 1
        self._publish = [(vec.SetVector, self.table[axle]) for axle, vec in self.vectors.items()]

    def pre_step(self, mbs, t) -> bool:
        # t: the end of the step about to be solved
        k = min(int(t / self.h + 0.5), self._last)
        for publish, rows in self._publish:
            publish(rows[k])
        return True


def add_tyre(mbs, ground, wheel, lift: float, tyre: Tyre, road_vec, column: int, name: str):
    """Vertical tyre spring-damper with lift-off between the road and a wheel centre.

    ``wheel`` is the wheel centre's height coordinate (its change from rest [m]); ``lift`` the
    tyre's static compression [m].
    """
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    esym = exu.symbolic
    k, c = tyre.stiffness, tyre.damping
    obj = mbs.AddObject(ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[ground, wheel], stiffness=0.0, damping=0.0, name=name))

    def tyre_force(mbs_, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        compression = road_vec[column] + lift - displacement
        push = k * compression + c * (road_vec[column + 1] - velocity)
        # pushes the wheel up (negative connector force) only while in contact and pressing; the
        # damper's share at most the spring's, so the force is continuous where the wheel lands
        return -esym.IfThenElse(compression > 0.0, esym.min(esym.max(push, 0.0), 2.0 * k * compression), esym.Real(0.0))

    uf = CreateSymbolicUserFunction(mbs, tyre_force, "springForceUserFunction", obj)
    mbs.SetObjectParameter(obj, "springForceUserFunction", uf)
    return obj, uf


# ----------------------------------------------------------------------------- building


@dataclass
class EyeShackleSpring:
    """A leaf spring between an axle seat and an eye and a shackle on the chassis.

    The connector acts at the seat, as a spring on hangers; its force enters the chassis at the
    eye's and the shackle's chassis pins, whose forces balance it exactly with the seat free to
    slide and to turn (:func:`~exleaf.descriptions.suspension.eye_shackle_attachment_forces`):
    their resultant is the seat force on its line, so the chassis' motion is the same either way
    and the pin forces are outputs, as the hangers' split is.

    Attributes
    ----------
    spring : LeafSpring
    ends : EyeShackleGeometry
    seat_on_chassis, seat_on_axle : ndarray
        The seat point in the chassis frame (free spring) and in the axle frame [m].
    """

    spring: object
    ends: EyeShackleGeometry
    seat_on_chassis: np.ndarray
    seat_on_axle: np.ndarray
    name: str = ""

    def attachment_forces(self, delta, force, friction=None) -> dict:
        """The pins' forces on the chassis (``front_*`` / ``rear_*``, as a hanger spring's)."""
        return eye_shackle_attachment_forces(self.ends, delta, force)


@dataclass
class Vehicle:
    """A built vehicle (see :func:`build_vehicle`).

    ``node`` holds the ten coordinates of :data:`~exleaf.descriptions.vehicle_small_angle.COORDINATES`
    (``model`` their matrices); ``springs`` and ``tyres`` are keyed ``(axle, side)``.
    """

    mbs: object
    spec: VehicleSpec
    model: SmallAngleModel
    node: object
    springs: dict
    tyres: dict
    road: _RoadInput
    sensors: dict = field(default_factory=dict)
    keep: list = field(default_factory=list)
    initial: dict = field(default_factory=dict)


def build_vehicle(mbs, spec: VehicleSpec, laws: dict, drive: Drive, h: float, compiled: bool = False) -> Vehicle:
    """Add the vehicle on its road to ``mbs``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    spec : VehicleSpec
    laws : dict
        ``{"front": law, "rear": law}``; each spring keeps its own state in its data node (the
        laws themselves hold none, so the two springs of an axle share the law object).
    drive : Drive
    h : float
        Solver step [s] (the road input is published for the end of each step).
    compiled : bool
        Compiled connectors (EPLS laws and one-layer networks).
    """
    model = small_angle_model(spec)
    n = len(COORDINATES)
    node = mbs.AddNode(
        ii.NodeGenericODE2(
            numberOfODE2Coordinates=n, referenceCoordinates=[0.0] * n, initialCoordinates=[0.0] * n, initialCoordinates_t=[0.0] * n, name="vehicle"
        )
    )
    mbs.AddObject(
        ii.ObjectGenericODE2(
            nodeNumbers=[node],
            massMatrix=model.mass_matrix,
            stiffnessMatrix=model.stiffness_matrix,
            dampingMatrix=model.restraint_damping,
            forceVector=model.gravity.tolist(),
        )
    )
    # the wheel centres' heights: coordinates of their own, tied to the vehicle's by W q = w
    keys = list(model.wheel_rows)
    wheels = mbs.AddNode(
        ii.NodeGenericODE2(
            numberOfODE2Coordinates=len(keys),
            referenceCoordinates=[0.0] * len(keys),
            initialCoordinates=[0.0] * len(keys),
            initialCoordinates_t=[0.0] * len(keys),
            name="wheels",
        )
    )
    mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[wheels], massMatrix=np.zeros((len(keys), len(keys)))))
    mbs.AddObject(
        ii.ObjectConnectorCoordinateVector(
            markerNumbers=[mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=node)), mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=wheels))],
            scalingMarker0=np.array([model.wheel_rows[k] for k in keys]),
            scalingMarker1=np.eye(len(keys)),
        )
    )
    ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0])), coordinate=0))
    road = _RoadInput(spec, drive, h, int(round(drive.duration / h)))
    x_axle = {"front": 0.0, "rear": -spec.wheelbase}
    springs, tyres, keep, delta0, tyre_c0 = {}, {}, [], {}, {}
    for name in AXLES:
        ax = spec.axles[name]
        delta0[name] = static_deflection(laws[name], -0.5 * spec.axle_load(name))
        tyre_c0[name] = static_tyre_deflection(spec, name)
        for side, sign in SIDES:
            ys = sign * 0.5 * ax.spring_track
            seat = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=node, coordinate=model.seat_index[name, side]))
            # deflection = δ0 − s: the seat lift s compresses the spring
            spring = add_leaf_spring(
                mbs, laws[name], markers=[seat, ground], free_length=-delta0[name], x0=delta0[name], compiled=compiled, name=f"leaf_{name}_{side}"
            )
            # the free spring's seat on the chassis (from the centre of gravity) and on the axle
            seat_on_chassis = np.array([x_axle[name], ys, ax.wheel_radius - tyre_c0[name] + delta0[name]]) - model.centre
            seat_on_axle = np.array([0.0, ys, 0.0])
            if ax.spring.ends is not None:
                springs[name, side] = EyeShackleSpring(spring, ax.spring.ends, seat_on_chassis, seat_on_axle, f"leaf_{name}_{side}")
            else:
                springs[name, side] = HangerSpring(
                    spring,
                    ax.spring.geometry,
                    seat_on_chassis,
                    seat_on_axle,
                    f"leaf_{name}_{side}",
                    HangerFriction.from_value(ax.spring.hanger_friction),
                )
            if ax.damper > 0:
                mbs.AddObject(ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[seat, ground], stiffness=0.0, damping=float(ax.damper)))
            wheel = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=wheels, coordinate=keys.index((name, side))))
            obj, uf = add_tyre(mbs, ground, wheel, tyre_c0[name], ax.tyre, road.vectors[name], 0 if side == "left" else 2, f"tyre_{name}_{side}")
            tyres[name, side] = obj
            keep.append(uf)
    mbs.SetPreStepUserFunction(road.pre_step)
    S = exu.OutputVariableType
    sensors = {}

    def add(key, item):
        sensors[key] = mbs.AddSensor(item)

    for key, hs in springs.items():
        add(
            ("spring_force",) + key, ii.SensorObject(objectNumber=hs.spring.object, storeInternal=True, writeToFile=False, outputVariableType=S.Force)
        )
    for key, obj in tyres.items():
        add(("tyre_force",) + key, ii.SensorObject(objectNumber=obj, storeInternal=True, writeToFile=False, outputVariableType=S.Force))
    add(("coordinates",), ii.SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False, outputVariableType=S.Coordinates))
    add(("velocities",), ii.SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False, outputVariableType=S.Coordinates_t))
    add(("accelerations",), ii.SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False, outputVariableType=S.Coordinates_tt))
    initial = {"spring_deflection": delta0, "tyre_compression": tyre_c0}
    return Vehicle(mbs, spec, model, node, springs, tyres, road, sensors, keep, initial)


def simulate_vehicle(
    spec: VehicleSpec,
    laws: dict,
    drive: Drive,
    h: float = 5e-3,
    compiled: bool = False,
    output_period: float = 1e-2,
    tolerance: float = 1e-6,
    absolute_tolerance: float = 1e-2,
):
    """Drive the vehicle over a road; returns ``(frame, info)``.

    Parameters
    ----------
    spec : VehicleSpec
    laws : dict
        ``{"front": law, "rear": law}`` (:func:`vehicle_laws`).
    drive : Drive
    h : float
        Solver step [s] (generalized-alpha, fixed step); the default 5 ms resolves the wheel
        hop (about 10 Hz) with 20 steps per period (study 06 checks it against 2.5 ms).
    compiled : bool
        Compiled EPLS connectors.
    output_period : float
        Sample interval of the output frame [s] (sensors are written at this period; the
        default 100 Hz covers the Wk weighting, which is small above 20 Hz).
    tolerance, absolute_tolerance : float
        Newton's relative and absolute [N] tolerances.

    Returns
    -------
    frame : pandas.DataFrame
        ``time``; ``seat_acceleration`` (vertical, at the seat point, to second order in the
        angles) [m/s²], ``seat_acceleration_x`` and ``seat_acceleration_y`` (longitudinal and
        lateral in the chassis frame, with the tilt's share of the weight, to first order)
        [m/s²], ``chassis_z`` (height of the centre of gravity) [m], ``y`` (its lateral
        displacement) [m], ``roll``, ``pitch``, ``yaw`` [rad]; per spring ``<axle>_<side>_`` + ``deflection`` [m],
        ``force`` [N], ``front_vertical``, ``front_longitudinal``, ``rear_vertical``,
        ``rear_longitudinal`` [N] (forces on the chassis at its hangers, or at its eye and
        shackle pins); per tyre
        ``tyre_<axle>_<side>`` [N] (>= 0, 0 when lifted off).
    info : dict
        ``wall_time_s``, ``cpu_time_s`` (this process), ``simulated_time_s``,
        ``real_time_factor`` (simulated / wall time), ``real_time_factor_cpu`` (simulated / CPU
        time: what the run costs when other jobs share the cores), ``steps``, ``lift_off_s``
        (time with any wheel off the road).
    """
    for name in AXLES:
        if not is_force_law(laws.get(name)):
            raise ExleafError(f"laws needs a force law for the {name} axle")
    h = number("h", h, positive=True)
    steps = int(round(drive.duration / h))
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    veh = build_vehicle(mbs, spec, laws, drive, h, compiled=compiled)
    mbs.Assemble()
    ss = simulation_settings(h, steps, output_period, tolerance, absolute_tolerance)
    wall0, cpu0 = _time.perf_counter(), _time.process_time()
    try:
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except Exception as e:
        raise ExleafError(f"vehicle solve failed: {(str(e).splitlines() or [type(e).__name__])[0]}") from None
    wall, cpu = _time.perf_counter() - wall0, _time.process_time() - cpu0
    frame = vehicle_frame(veh, steps * h, output_period)
    tyre_cols = [c for c in frame.columns if c.startswith("tyre_")]
    lifted = (frame[tyre_cols] <= 0.0).any(axis=1).to_numpy()
    info = {
        "wall_time_s": wall,
        "cpu_time_s": cpu,
        "simulated_time_s": steps * h,
        "real_time_factor": steps * h / wall,
        "real_time_factor_cpu": steps * h / max(cpu, 1e-9),
        "steps": steps,
        "step_size_s": h,
        "lift_off_s": float(lifted.sum() * output_period),
        "initial": veh.initial,
    }
    return frame, info


def simulation_settings(h: float, steps: int, output_period: float = 1e-2, tolerance: float = 1e-6, absolute_tolerance: float = 1e-2):
    """The solver settings of :func:`simulate_vehicle` (generalized-alpha, fixed step ``h`` [s]).

    ``steps`` steps, sensors written every ``output_period`` [s], no solution file; Newton's
    relative and absolute [N] tolerances.
    """
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = float(output_period)
    ti = ss.timeIntegration
    ti.numberOfSteps = int(steps)
    ti.endTime = int(steps) * h
    ti.adaptiveStep = False
    ti.verboseMode = 0
    ti.newton.relativeTolerance = tolerance
    # a vehicle at rest has a tiny residual to be relative to: forces [N] below this are converged
    ti.newton.absoluteTolerance = absolute_tolerance
    ti.generalizedAlpha.spectralRadius = 0.8
    return ss


def vehicle_frame(veh: Vehicle, end_time: float, period: float) -> pd.DataFrame:
    """Outputs of a solved :class:`Vehicle`, sampled every ``period`` [s]."""
    mbs = veh.mbs
    clock = np.arange(0.0, end_time + 0.5 * period, period)
    clock = clock[clock <= end_time + 1e-12]
    get = {k: _on_clock(mbs.GetSensorStoredData(s), clock) for k, s in veh.sensors.items()}
    q, q_t, q_tt = get[("coordinates",)], get[("velocities",)], get[("accelerations",)]
    model = veh.model
    cols = {
        "time": clock,
        "seat_acceleration": model.point_acceleration(veh.spec.seat_point, q, q_t, q_tt),
        **dict(zip(("seat_acceleration_x", "seat_acceleration_y"), model.point_horizontal_acceleration(veh.spec.seat_point, q, q_tt))),
        "chassis_z": model.centre[2] + model.point_height([0.0, 0.0, 0.0], q),
        **{name: q[:, COORDINATES.index(name)] for name in ("y", "roll", "pitch", "yaw")},
    }
    for (axle, side), hs in veh.springs.items():
        p = f"{axle}_{side}_"
        delta = veh.initial["spring_deflection"][axle] - q[:, veh.model.seat_index[axle, side]]
        F = get[("spring_force", axle, side)][:, 0]
        cols[p + "deflection"] = delta
        cols[p + "force"] = F
        hf = hs.attachment_forces(delta, F)
        for key in ("front_vertical", "front_longitudinal", "rear_vertical", "rear_longitudinal"):
            cols[p + key] = hf[key]
    for (axle, side), _obj in veh.tyres.items():
        cols[f"tyre_{axle}_{side}"] = -get[("tyre_force", axle, side)][:, 0]
    return pd.DataFrame(cols)


__all__ = ["EyeShackleSpring", "Vehicle", "add_tyre", "build_vehicle", "simulate_vehicle", "simulation_settings", "vehicle_frame"]
