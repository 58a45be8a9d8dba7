"""3D truck-like vehicle (exleaf.exudyn.vehicle): equilibrium, symmetry, lift-off, hanger forces, exact rotations."""

import json

import numpy as np
import pytest
from portable import absolute_spring_paths

from exleaf.analysis import road
from exleaf.descriptions import vehicle as vdesc
from exleaf.errors import ExleafError
from exleaf.paths import data_dir

veh = pytest.importorskip("exleaf.exudyn.vehicle")

SPEC_FILE = data_dir() / "vehicle" / "truck_4x2.json"
G = 9.81


@pytest.fixture(scope="module")
def spec():
    return vdesc.load_vehicle(SPEC_FILE)


@pytest.mark.exudyn
def test_starts_and_stays_on_its_static_equilibrium(spec):
    laws = vdesc.vehicle_laws(spec, "epls")
    df, info = veh.simulate_vehicle(spec, laws, vdesc.flat_drive(1.0), compiled=True)
    assert np.max(np.abs(df.seat_acceleration)) < 1e-3
    total = (spec.chassis.mass + sum(spec.axles[a].body.mass for a in vdesc.AXLES)) * G
    tyres = df[[c for c in df.columns if c.startswith("tyre_")]].sum(axis=1)
    assert np.allclose(tyres, total, rtol=1e-6)
    # each spring carries its share of the chassis by the lever rule
    rear_share = spec.cg_from_front / spec.wheelbase
    assert np.allclose(-df.rear_left_force, 0.5 * spec.chassis.mass * G * rear_share, rtol=1e-6)
    assert np.allclose(-df.front_right_force, 0.5 * spec.chassis.mass * G * (1 - rear_share), rtol=1e-6)
    # and the two hangers of each spring carry the spring's force
    hangers = df.rear_left_front_vertical + df.rear_left_rear_vertical
    assert np.allclose(hangers, -df.rear_left_force, rtol=1e-9)
    assert info["real_time_factor"] > 0


@pytest.mark.exudyn
def test_same_road_both_sides_gives_no_roll_and_equal_springs(spec):
    prof = road.iso8608_profile("C", 100.0, 0.05, seed=4, lead_in=5.0)
    drive = vdesc.Drive(prof, prof, 15.0, 2.0)
    df, _ = veh.simulate_vehicle(spec, vdesc.vehicle_laws(spec, "epls"), drive, compiled=True)
    assert np.max(np.abs(df.roll)) < 1e-9
    assert np.allclose(df.rear_left_force, df.rear_right_force, rtol=1e-9, atol=1e-6)
    assert np.ptp(df.pitch) > 1e-4 and np.ptp(df.rear_left_force) > 1e3


@pytest.mark.exudyn
def test_tyres_see_the_road_at_the_end_of_each_step(spec):
    # Exudyn's pre-step function gets the time at the end of the step it is about to solve:
    # the road published for the last step is the road under the wheels at the end time
    import exudyn as exu

    prof = road.iso8608_profile("C", 100.0, 0.05, seed=4, lead_in=1.0)
    drive = vdesc.Drive(prof, prof, 15.0, 0.5)
    h = 5e-3
    mbs = exu.SystemContainer().AddSystem()
    vehicle = veh.build_vehicle(mbs, spec, vdesc.vehicle_laws(spec, "epls"), drive, h, compiled=True)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.timeIntegration.numberOfSteps = 100
    ss.timeIntegration.endTime = 100 * h
    ss.timeIntegration.verboseMode = 0
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    under_wheel = vdesc.wheel_profiles(spec, drive)["front"][0].under_wheel  # front axle, left track (enveloped)
    r, r_dot = under_wheel(np.array([100 * h]), drive.speed)
    published = vehicle.road.vectors["front"].Evaluate()
    assert published[0] == pytest.approx(r[0], abs=1e-15) and published[1] == pytest.approx(r_dot[0], abs=1e-12)
    assert abs(r[0] - under_wheel(np.array([101 * h]), drive.speed)[0][0]) > 1e-6  # the road moves


@pytest.mark.exudyn
def test_pothole_on_one_side_rolls_and_a_wheel_lifts_off(spec):
    hole = road.pothole(0.10, 0.8, edge=0.1, start=8.0)
    flat = road.RoadProfile(np.array([0.0, 1e3]), np.zeros(2))
    drive = vdesc.Drive(hole, flat, 20.0, 1.2)
    df, info = veh.simulate_vehicle(spec, vdesc.vehicle_laws(spec, "epls"), drive, compiled=True)
    tyre = df.tyre_front_left
    assert tyre.min() == 0.0 and np.all(tyre >= 0.0)  # lift-off, never pulling
    assert info["lift_off_s"] > 0
    assert np.max(np.abs(df.roll)) > 1e-3
    # the wheel that drops into the hole is off the road longer than the one beside it
    assert (df.tyre_front_left == 0).sum() > (df.tyre_front_right == 0).sum()


def _laws(spec, kind):
    if kind == "linear":  # the vehicle file has no linear baseline: study 06 fits it
        from exleaf.experiments.vehicle import build_laws

        return build_laws(spec, ("linear/python",))[0]["linear/python"]
    return vdesc.vehicle_laws(spec, kind)


@pytest.mark.exudyn
@pytest.mark.parametrize("kind", ["epls", "epls_variable", "linear"])
def test_connector_kinds_carry_the_lever_rule_share_and_agree_over_a_bump(spec, kind):
    """Every kind holds the front axle's lever-rule share of the chassis until the bump reaches
    the front wheel, and the three descriptions of one spring give nearly the same peak force
    over the bump (measured: within 3.3 % of the linear kind; allowed 6 %)."""
    start, speed = 4.0, 10.0
    drive = vdesc.Drive(road.bump(0.04, 0.6, start=start), road.bump(0.04, 0.6, start=start), speed, 1.0)
    df, _ = veh.simulate_vehicle(spec, _laws(spec, kind), drive)
    share = 0.5 * spec.chassis.mass * G * (1 - spec.cg_from_front / spec.wheelbase)
    # the front tyre's contact patch (enveloping) meets the bump half a contact length early, and
    # the road input of a step is that of its end (one 5 ms step ahead)
    before = df.time < (start - 0.5 * vdesc.tyre_contact_length(spec, "front")) / speed - 5e-3
    assert before.sum() >= 10
    np.testing.assert_allclose(-df.front_left_force[before], share, rtol=1e-6)
    peak = -df.front_left_force.min()
    assert peak > 1.3 * share  # the bump (as the enveloping tyre passes it) loads the spring well past its share
    linear, _ = veh.simulate_vehicle(spec, _laws(spec, "linear"), drive)
    assert peak == pytest.approx(-linear.front_left_force.min(), rel=0.06)
    if kind == "epls":
        # compiled and Python connectors take different Newton iterates: they agree to the solver's
        # tolerance (measured: 1.3e-6 of the range at the default 1e-6, 3.8e-9 at 1e-9)
        python, _ = veh.simulate_vehicle(spec, vdesc.vehicle_laws(spec, kind), drive, tolerance=1e-9)
        compiled, _ = veh.simulate_vehicle(spec, vdesc.vehicle_laws(spec, kind), drive, compiled=True, tolerance=1e-9)
        assert np.max(np.abs(python.front_left_force - compiled.front_left_force)) < 1e-7 * np.ptp(df.front_left_force)


def test_vehicle_file_errors(tmp_path):
    d = json.loads(SPEC_FILE.read_text())
    for axle in ("front", "rear"):
        absolute_spring_paths(d["axles"][axle]["spring"], SPEC_FILE.parent)
    p = tmp_path / "v.json"
    p.write_text(json.dumps(d))
    assert vdesc.load_vehicle(p).wheelbase == d["wheelbase"]
    bad = json.loads(json.dumps(d))
    bad["chassis"]["cg_from_front"] = 10.0
    p.write_text(json.dumps(bad))
    with pytest.raises(ExleafError, match="between the axles"):
        vdesc.load_vehicle(p)
    bad = json.loads(json.dumps(d))
    bad["axles"]["rear"]["tyre"]["stiffness"] = 0
    p.write_text(json.dumps(bad))
    with pytest.raises(ExleafError, match="tyre stiffness"):
        vdesc.load_vehicle(p)
    bad = json.loads(json.dumps(d))
    del bad["axles"]["front"]
    p.write_text(json.dumps(bad))
    with pytest.raises(ExleafError, match="front"):
        vdesc.load_vehicle(p)


def _rigid_body_truck(mbs, spec, laws, kick):
    """The truck with exact rotations: three rigid bodies, the axles on generic joints leaving heave and roll."""
    import exudyn as exu
    from exudyn import itemInterface as ii
    from exudyn.utilities import RigidBodyInertia

    from exleaf.descriptions.suspension import static_deflection
    from exleaf.descriptions.vehicle_small_angle import SIDES
    from exleaf.exudyn.suspension import add_guide, add_spring_on_hangers

    v, w = np.asarray(kick[:3], dtype=float), np.asarray(kick[3:], dtype=float)
    cg = np.array([-spec.cg_from_front, 0.0, spec.cg_height])

    def body(part, at):
        return mbs.CreateRigidBody(
            referencePosition=list(at),
            inertia=RigidBodyInertia(part.mass, np.diag(part.inertia)),
            gravity=[0.0, 0.0, -G],
            nodeType=exu.NodeType.RotationRxyz,
            show=False,
            initialVelocity=list(v + np.cross(w, at - cg)),
            initialAngularVelocity=list(w),
        )

    ground = mbs.CreateGround(show=False)
    chassis = body(spec.chassis, cg)
    springs = {}
    for name in vdesc.AXLES:
        ax = spec.axles[name]
        pos = np.array([0.0 if name == "front" else -spec.wheelbase, 0.0, ax.wheel_radius - vdesc.static_tyre_deflection(spec, name)])
        axle = body(ax.body, pos)
        add_guide(mbs, chassis, axle, pos, free_roll=True)
        d0 = static_deflection(laws[name], -0.5 * spec.axle_load(name))
        seats = {}
        for side, sign in SIDES:
            seat = [0.0, sign * 0.5 * ax.spring_track, 0.0]
            on_chassis = pos + seat + [0.0, 0.0, d0] - cg
            springs[name, side] = add_spring_on_hangers(
                mbs, laws[name], ax.spring.geometry, chassis, axle, on_chassis, seat, x0=d0, compiled=True, name=f"leaf_{name}_{side}"
            )
            m = mbs.AddMarker(
                ii.MarkerBodiesRelativeTranslationCoordinate(
                    bodyNumbers=[chassis, axle], localPosition0=list(on_chassis), localPosition1=seat, axis0=[0.0, 0.0, -1.0]
                )
            )
            g = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=mbs.AddNode(ii.NodePointGround()), coordinate=0))
            mbs.AddObject(ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[g, m], damping=ax.damper))
            m = mbs.AddMarker(
                ii.MarkerBodiesRelativeTranslationCoordinate(
                    bodyNumbers=[ground, axle], localPosition1=[0.0, sign * 0.5 * ax.track, 0.0], axis0=[0.0, 0.0, 1.0]
                )
            )
            mbs.AddObject(
                ii.ObjectConnectorCoordinateSpringDamper(
                    markerNumbers=[g, m], stiffness=ax.tyre.stiffness, damping=ax.tyre.damping, offset=ax.wheel_radius
                )
            )
            # the tyre's horizontal restraint at its contact point (the spring's lateral compliance in series)
            contact = [0.0, sign * 0.5 * ax.track, -pos[2]]
            k_y = 1.0 / (1.0 / ax.tyre.lateral_stiffness + 1.0 / ax.spring_lateral_stiffness)
            for axis, k, c in (
                ([1.0, 0.0, 0.0], ax.tyre.longitudinal_stiffness, ax.tyre.longitudinal_damping),
                ([0.0, 1.0, 0.0], k_y, ax.tyre.lateral_damping),
            ):
                m = mbs.AddMarker(ii.MarkerBodiesRelativeTranslationCoordinate(bodyNumbers=[ground, axle], localPosition1=contact, axis0=axis))
                mbs.AddObject(
                    ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[g, m], stiffness=k, damping=c, offset=float(np.dot(axis, pos + contact)))
                )
            seats[side] = mbs.AddMarker(
                ii.MarkerBodiesRelativeTranslationCoordinate(
                    bodyNumbers=[chassis, axle], localPosition0=list(on_chassis), localPosition1=seat, axis0=[0.0, 0.0, -1.0]
                )
            )
        # the springs' roll stiffness on the difference of the seat lifts: k_roll rho^2 / 2, rho = (s_L - s_R) / 2 y_s
        mbs.AddObject(
            ii.ObjectConnectorCoordinateSpringDamper(
                markerNumbers=[seats["left"], seats["right"]], stiffness=ax.spring_roll_stiffness / ax.spring_track**2
            )
        )
    return chassis, springs


@pytest.mark.exudyn
def test_small_angle_model_moves_as_the_rigid_body_truck_for_small_motions(spec):
    """Kicked on a flat road (heave, roll and pitch rates, rotations up to about 1e-3 rad), the
    small-angle truck follows the rigid-body truck with exact rotations: the models differ in
    terms of the order of the angles (measured: spring forces within 0.06-0.14 % of their
    ranges; allowed 0.3 %)."""
    import exudyn as exu

    laws = vdesc.vehicle_laws(spec, "epls")
    kick = np.array([0.0, 0.0, 2e-2, 1e-2, 5e-3, 0.0])
    h, steps = 5e-3, 300
    runs = []
    for small_angle in (True, False):
        mbs = exu.SystemContainer().AddSystem()
        if small_angle:
            vehicle = veh.build_vehicle(mbs, spec, laws, vdesc.flat_drive(steps * h), h, compiled=True)
            q_t = np.zeros(len(vehicle.model.mass_matrix))
            q_t[:6] = kick
            mbs.SetNodeParameter(vehicle.node, "initialCoordinates_t", q_t.tolist())
            wheels = mbs.GetNodeNumber("wheels")
            mbs.SetNodeParameter(wheels, "initialCoordinates_t", [float(row @ q_t) for row in vehicle.model.wheel_rows.values()])
            springs = vehicle.springs
        else:
            chassis, springs = _rigid_body_truck(mbs, spec, laws, kick)
        sensors = {
            key: mbs.AddSensor(
                exu.itemInterface.SensorObject(objectNumber=hs.spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Force)
            )
            for key, hs in springs.items()
        }
        mbs.Assemble()
        mbs.SolveDynamic(veh.simulation_settings(h, steps, output_period=h), solverType=exu.DynamicSolverType.GeneralizedAlpha)
        runs.append({key: mbs.GetSensorStoredData(s)[:, 1] for key, s in sensors.items()})
    for key in runs[0]:
        small, exact = runs[0][key], runs[1][key]
        motion = np.ptp(exact)
        assert motion > 100.0  # the kick moves every spring
        assert np.max(np.abs(small - exact)) < 3e-3 * motion, key


@pytest.mark.exudyn
def test_tyre_force_is_continuous_where_the_wheel_lands(spec):
    # a wheel landing at 0.8 m/s: the contact force must go to zero with the compression (a
    # jump of c_t·rate at touchdown lets Newton cycle between the two sides of the contact)
    import exudyn as exu
    import exudyn.itemInterface as ii

    tyre = spec.axles["rear"].tyre
    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=mbs.AddNode(ii.NodePointGround()), coordinate=0))
    node = mbs.AddNode(
        ii.NodeGenericODE2(numberOfODE2Coordinates=1, referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0])
    )
    mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[node], massMatrix=np.eye(1)))
    road_vec = exu.symbolic.Vector("exleafTestTyreRoad", [0.0, 0.0])
    lift, rate = 0.01, 0.8
    obj, _ = veh.add_tyre(mbs, ground, mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0)), lift, tyre, road_vec, 0, "tyre")
    mbs.Assemble()

    def force(compression, compression_rate):
        mbs.systemData.SetODE2Coordinates([lift - compression], exu.ConfigurationType.Current)
        mbs.systemData.SetODE2Coordinates_t([-compression_rate], exu.ConfigurationType.Current)
        return -float(mbs.GetObjectOutput(obj, exu.OutputVariableType.Force))

    assert force(-1e-6, rate) == 0.0  # off the road
    for c in (1e-6, 1e-5, 1e-4):
        assert 0.0 < force(c, rate) <= 2.0 * tyre.stiffness * c * (1.0 + 1e-12)
    # deep in contact the Kelvin-Voigt force is untouched, and the wheel never pulls
    c = 0.005
    assert force(c, rate) == pytest.approx(tyre.stiffness * c + tyre.damping * rate, rel=1e-12)
    assert force(c, -100.0) == 0.0
