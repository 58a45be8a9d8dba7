"""The leaf-spring connector: history under solver abuse, several springs, two rigid bodies,
bad use (issue 3, must-show items 2-4)."""

import numpy as np
import pytest

from exleaf.analysis.signals import random_signal, signal1
from exleaf.errors import ExleafError
from exleaf.laws import EPLS, LinearSpring
from exleaf.params import EPLSParams, LinearParams

exu = pytest.importorskip("exudyn")
from exudyn import itemInterface as ii  # noqa: E402
from exudyn.rigidBodyUtilities import InertiaCuboid  # noqa: E402
from rejection import law_state_after, settings, solve_disturbed

from exleaf.exudyn import connector  # noqa: E402
from exleaf.exudyn.connector import add_leaf_spring  # noqa: E402
from exleaf.exudyn.rig import build_rig  # noqa: E402

pytestmark = pytest.mark.exudyn

G = 9.81


def heavy_spring(model):
    return EPLSParams(model, k=2.4e6, k_L=0.9e6, k_UL=0.75e6, yield_fraction=0.87)


def fresh_system():
    SC = exu.SystemContainer()
    return SC, SC.AddSystem()


# -- several springs in one system -------------------------------------------------------------


def test_several_springs_in_one_system_each_equal_core():
    sig = signal1([-0.06, -0.03], [0.004, 0.01], period=8.0, cycles=1, fs=10.0)
    laws = [
        (EPLS(heavy_spring("elastic-nonlinear")), False),
        (EPLS(heavy_spring("elastic-linear")), True),
        (EPLS(heavy_spring("elastic-nonlinear")), True),
        (LinearSpring(LinearParams(k=5e5, c=3e3)), False),
    ]
    records = [sig.displacement * s for s in (1.0, 0.7, 1.2, 0.5)]
    SC, mbs = fresh_system()
    sensors = []
    for (law, compiled), x in zip(laws, records):
        _, sensor, _ = build_rig(mbs, law, sig.time, x, compiled=compiled)
        sensors.append(sensor)
    assert len(connector.leaf_springs(mbs)) == 4
    mbs.Assemble()
    mbs.SolveDynamic(settings(len(sig) - 1, sig.time[-1]), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    for (law, _), x, sensor in zip(laws, records, sensors):
        F = mbs.GetSensorStoredData(sensor)[:, 1]
        F_core = law.simulate(x, sig.time)
        assert np.max(np.abs(F - F_core)) <= 1e-6 * np.max(np.abs(F_core))


# -- forced step rejections and extra discontinuous iterations ---------------------------------


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize("model", ["elastic-linear", "elastic-nonlinear"])
def test_rejections_and_repeated_iterations_do_not_change_history(model, compiled):
    law = EPLS(heavy_spring(model))
    sig = random_signal(-0.08, -0.01, duration=30.0, fs=5.0, cutoff=0.4, seed=7)
    run = solve_disturbed(law, sig, compiled)
    spring, mbs, x, F, count = run.spring, run.mbs, run.x, run.F, run.count
    assert count["repeats"] > 20 and count["rejections"] > 5
    F_core = law.simulate(x)  # the law on the accepted step-end deflections
    assert np.max(np.abs(F - F_core)) <= 1e-6 * np.max(np.abs(F_core))
    # the committed state (data node, or what a compiled spring published) is the law's state on
    # the accepted deflections
    np.testing.assert_allclose(spring.state(mbs), law_state_after(law, x), rtol=1e-9, atol=1e-12)


# -- two rigid bodies ---------------------------------------------------------------------------

L0 = 0.4  # chassis point above the axle point in the free spring [m]


def two_body_model(mbs, law, connection, compiled, chassis_mass=2500.0, fix_axle=True):
    """Axle (fixed) and chassis (vertical motion only) as 3-D rigid bodies; the leaf between."""
    side = 0.3
    inertia = InertiaCuboid(density=chassis_mass / side**3, sideLengths=[side] * 3)
    axle = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, 0.0], inertia=inertia, nodeType=exu.NodeType.RotationRxyz)
    chassis = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, L0], inertia=inertia, gravity=[0.0, 0.0, -G], nodeType=exu.NodeType.RotationRxyz)
    for c in range(6):
        mbs.CreateCoordinateConstraint(itemNumbers=[None, axle], coordinates=[None, c])
        if c != 2:
            mbs.CreateCoordinateConstraint(itemNumbers=[None, chassis], coordinates=[None, c])
    if connection == "relative-coordinate":
        spring = add_leaf_spring(mbs, law, bodies=[axle, chassis], axis=[0.0, 0.0, 1.0], free_length=L0, compiled=compiled)
    else:  # point to point
        spring = add_leaf_spring(mbs, law, bodies=[axle, chassis], free_length=L0, compiled=compiled)
    n_chassis = mbs.GetObject(chassis)["nodeNumber"]
    return spring, n_chassis, inertia.mass


CONNECTIONS = ["relative-coordinate", "point-to-point"]


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize("connection", CONNECTIONS)
def test_static_sag_under_gravity_is_on_loading_envelope(connection, compiled):
    params = heavy_spring("elastic-nonlinear")
    SC, mbs = fresh_system()
    spring, n_chassis, m = two_body_model(mbs, EPLS(params), connection, compiled)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.staticSolver.numberOfLoadSteps = 20
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.newton.relativeTolerance = 1e-12
    mbs.SolveStatic(ss)
    z = mbs.GetNodeOutput(n_chassis, exu.OutputVariableType.Displacement)[2]
    expected = -m * G / params.k_L
    assert z == pytest.approx(expected, rel=1e-7)
    assert spring.deflection(mbs) == pytest.approx(expected, rel=1e-7)
    assert spring.state(mbs)[1] == pytest.approx(-m * G, rel=1e-7)  # committed force
    assert spring.force(mbs) == pytest.approx(-m * G, rel=1e-7)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@pytest.mark.parametrize("connection", CONNECTIONS)
def test_free_decay_loses_the_hysteresis_work(connection, compiled):
    params = heavy_spring("elastic-nonlinear")
    SC, mbs = fresh_system()
    spring, n_chassis, m = two_body_model(mbs, EPLS(params), connection, compiled)
    OV = exu.OutputVariableType
    s_pos = mbs.AddSensor(ii.SensorNode(nodeNumber=n_chassis, storeInternal=True, outputVariableType=OV.Displacement))
    s_vel = mbs.AddSensor(ii.SensorNode(nodeNumber=n_chassis, storeInternal=True, outputVariableType=OV.Velocity))
    s_F = mbs.AddSensor(ii.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=spring.force_output))
    mbs.Assemble()
    ss = settings(12000, 2.4)
    ss.timeIntegration.generalizedAlpha.spectralRadius = 1.0  # no numerical damping
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    z = mbs.GetSensorStoredData(s_pos)[:, 3]
    v = mbs.GetSensorStoredData(s_vel)[:, 3]
    F = mbs.GetSensorStoredData(s_F)[:, 1]
    x = z  # axle fixed: the deflection is the chassis displacement
    energy = 0.5 * m * v**2 + m * G * z
    work = np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(x))  # ∫F dx along the path traversed
    lost = energy[0] - energy[-1]
    reversals = np.sum(np.diff(np.sign(np.diff(x))) != 0)
    assert reversals >= 4  # it oscillated
    assert abs(v[-1]) < 0.2 * np.max(np.abs(v))  # and decayed
    assert lost > 0.1 * m * G * abs(np.min(z))  # a real loss, not rounding
    assert lost == pytest.approx(work, rel=1e-6)


# -- bad use --------------------------------------------------------------------------------------


class NoState:
    def force(self, x, state, t=0.0):
        return 0.0, state


def test_bad_use_gets_clear_errors():
    SC, mbs = fresh_system()
    law = EPLS(heavy_spring("elastic-linear"))
    n0 = mbs.AddNode(ii.NodePointGround())
    n1 = mbs.AddNode(ii.NodePoint())
    mbs.AddObject(ii.ObjectMassPoint(nodeNumber=n1, mass=1.0))
    mc0 = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n0, coordinate=2))
    mc1 = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n1, coordinate=2))
    mp1 = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=n1))
    mvec = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=n1))

    with pytest.raises(TypeError, match="state_size"):
        add_leaf_spring(mbs, NoState(), markers=[mc0, mc1])
    with pytest.raises(TypeError, match="force law"):
        add_leaf_spring(mbs, lambda x: x, markers=[mc0, mc1])
    with pytest.raises(ExleafError, match="NodeCoordinate and NodePosition"):
        add_leaf_spring(mbs, law, markers=[mc0, mp1])
    with pytest.raises(ExleafError, match="NodeCoordinates"):
        add_leaf_spring(mbs, law, markers=[mvec, mvec])
    with pytest.raises(ExleafError, match="exactly two"):
        add_leaf_spring(mbs, law, markers=[mc0, mc1, mc1])
    with pytest.raises(ExleafError, match="does not exist"):
        add_leaf_spring(mbs, law, markers=[mc0, 999])
    with pytest.raises(ExleafError, match="either markers"):
        add_leaf_spring(mbs, law)
    with pytest.raises(ExleafError, match="EPLS"):
        add_leaf_spring(mbs, LinearSpring(LinearParams(k=1.0)), markers=[mc0, mc1], compiled=True)
    with pytest.raises(ExleafError, match="axis"):
        add_leaf_spring(mbs, law, bodies=[0, 0], axis=[0.0, 0.0, 0.0])
    with pytest.raises(ExleafError, match="finite"):
        add_leaf_spring(mbs, law, markers=[mc0, mc1], x0=float("nan"))
    assert connector.leaf_springs(mbs) == []  # nothing half-built was registered
    spring = add_leaf_spring(mbs, law, markers=[mc0, mc1], x0=-0.01)
    assert spring.kind == "coordinate" and spring.compiled is False
    assert connector.leaf_springs(mbs) == [spring]


# -- the compiled path is the same law -----------------------------------------------------------


def bench_vehicle_run(law, compiled, steps=20000, solver=None, post_step=None, post_newton=None):
    """The bench's quarter vehicle: chassis coordinate, leaf deflection and force, solver statistics
    (``post_step(mbs, t, spring)`` and ``post_newton(mbs, t, spring)``, if given, are the system's
    post-step and post-Newton functions)."""
    from exleaf.exudyn.bench_model import QuarterVehicle, build_quarter_vehicle, solve_quarter_vehicle

    SC, mbs = fresh_system()

    def leaf(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x0, compiled=compiled)

    items = build_quarter_vehicle(mbs, leaf, QuarterVehicle(), law.params.k_L)
    OV = exu.OutputVariableType
    sensors = [mbs.AddSensor(ii.SensorNode(nodeNumber=items["nodes"][1], storeInternal=True, outputVariableType=OV.Coordinates))]
    sensors += [
        mbs.AddSensor(ii.SensorObject(objectNumber=items["spring"].object, storeInternal=True, outputVariableType=v))
        for v in (OV.Displacement, OV.Force)
    ]
    if post_step is not None:
        mbs.SetPostStepUserFunction(lambda mbs, t: post_step(mbs, t, items["spring"]))
    if post_newton is not None:
        mbs.SetPostNewtonUserFunction(lambda mbs, t: post_newton(mbs, t, items["spring"]))
    mbs.Assemble()
    if solver is None:
        solve_quarter_vehicle(mbs, steps, 1e-4)
    else:
        ss = settings(steps, steps * 1e-4)
        mbs.SolveDynamic(ss, solverType=solver)
    z, x, F = (mbs.GetSensorStoredData(s)[:, 1] for s in sensors)
    return z, x, F, mbs.sys["dynamicSolver"].it


@pytest.mark.parametrize("solver", ["GeneralizedAlpha", "RK44"])
@pytest.mark.parametrize("model", ["elastic-linear", "elastic-nonlinear"])
def test_compiled_and_python_paths_agree_in_the_bench_vehicle(model, solver):
    # RK44: the compiled spring reads its deflection from the connector output there (only a
    # Newton solver's last force evaluation is at the converged configuration)
    law = EPLS(heavy_spring(model))
    solver = getattr(exu.DynamicSolverType, solver)
    (z0, _, F0, _), (z1, x1, F1, _) = (bench_vehicle_run(law, compiled, solver=solver) for compiled in (False, True))
    assert np.ptp(F0) > 0.3 * np.max(np.abs(F0))  # the spring really cycled
    assert np.max(np.abs(z1 - z0)) <= 1e-6 * np.ptp(z0)
    assert np.max(np.abs(F1 - F0)) <= 1e-6 * np.max(np.abs(F0))
    assert np.max(np.abs(F1 - law.simulate(x1))) <= 1e-6 * np.max(np.abs(F0))


@pytest.mark.parametrize("model", ["elastic-linear", "elastic-nonlinear"])
def test_compiled_spring_is_the_core_law_whether_or_not_it_publishes_x_prev(model):
    # An elastic-linear spring inside the band publishes no x_prev (a reversal there leaves along
    # the same solid line); on the envelope, and for elastic-nonlinear always, it publishes every
    # step.  Either way the force and the committed state are the core law's on the path.
    # The force the solver used in each step is checked at its converged configuration, before
    # the post-step commits (a force sensor, evaluated after the commit, would not see it).
    law = EPLS(heavy_spring(model))
    quiet = []
    check, step_error = step_force_check(law)

    def count_quiet(mbs, t, spring):
        done = connector.post_step(mbs, t)
        quiet.append(connector.spring_registry(mbs).compiled[0].compiled.hot[3] is None)
        return done

    _, x, F, it = bench_vehicle_run(law, compiled=True, post_step=count_quiet, post_newton=check)
    assert np.count_nonzero(np.diff(np.sign(np.diff(x)))) >= 5  # turning points, in the band too
    share = np.mean(quiet)
    assert (0.2 < share < 0.9) if model == "elastic-linear" else share == 0.0
    assert step_error[0] <= 1e-9 * np.max(np.abs(F))
    assert np.max(np.abs(F - law.simulate(x))) <= 1e-9 * np.max(np.abs(F))
    if model == "elastic-nonlinear":  # kinks inside the transition bring new Jacobians
        assert it.newtonStepsCount <= 1.2 * len(x)


def step_force_check(law):
    """``(check, error)``: ``check(mbs, t, spring)``, a post-Newton function, records in ``error[0]``
    the largest difference [N] between the connector's force at a step's converged
    configuration (before the post-step commits it; a force sensor, evaluated after the commit,
    would not see it) and the core law's from the committed state."""
    error = [0.0]
    OV = exu.OutputVariableType

    def check(mbs, t, spring):
        x = mbs.GetObjectOutput(spring.object, OV.Displacement)
        # the committed state (LeafSpring.state would put the current deflection into it)
        state = connector.spring_registry(mbs).compiled[0].compiled.state
        F_core = law.force(x, state)[0]
        error[0] = max(error[0], abs(mbs.GetObjectOutput(spring.object, OV.Force) - F_core))
        return [0.0, -1.0]

    return check, error


@pytest.mark.parametrize("model", ["elastic-linear", "elastic-nonlinear"])
def test_compiled_spring_bouncing_off_the_envelope_it_starts_on(model):
    # A mass at rest on the spring's loading envelope, pushed further into loading: the first
    # steps are on the envelope (x_prev must be published from the first one), then it bounces
    # back along the solid line and rings inside the band.
    law = EPLS(heavy_spring(model))
    mass = 3000.0
    x0 = -mass * G / law.params.k_L
    SC, mbs = fresh_system()
    ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    node = mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[x0], initialVelocities=[-0.05]))
    mbs.AddObject(ii.ObjectMass1D(nodeNumber=node, mass=mass))
    markers = [mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in (ground, node)]
    mbs.AddLoad(ii.LoadCoordinate(markerNumber=markers[1], load=-mass * G))
    spring = add_leaf_spring(mbs, law, markers=markers, x0=x0, compiled=True)
    sensor = mbs.AddSensor(ii.SensorNode(nodeNumber=node, storeInternal=True, outputVariableType=exu.OutputVariableType.Coordinates))
    check, error = step_force_check(law)
    mbs.SetPostNewtonUserFunction(lambda mbs, t: check(mbs, t, spring))
    mbs.Assemble()
    mbs.SolveDynamic(settings(4000, 0.4), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    x = mbs.GetSensorStoredData(sensor)[:, 1]
    assert np.min(x) < x0 - 1e-3 and np.count_nonzero(np.diff(np.sign(np.diff(x)))) >= 3  # it bounced
    assert error[0] <= 1e-9 * mass * G


def test_compiled_spring_keeps_modified_newton_at_one_iteration_per_step():
    # The compiled spring tells Exudyn at turning points and kinks that its stiffness changed
    # (mbs.solverSignalJacobianUpdate); with an old Jacobian, modified Newton needs two
    # iterations in every step.
    law = EPLS(heavy_spring("elastic-linear"))
    steps = 20000
    _, x, _, it = bench_vehicle_run(law, compiled=True, steps=steps)
    turning_points = np.count_nonzero(np.diff(np.sign(np.diff(x))))
    assert turning_points >= 5
    assert turning_points <= it.newtonJacobiCount <= 0.01 * steps
    assert it.newtonStepsCount <= 1.1 * steps


# -- step-size recommendation ---------------------------------------------------------------------


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_recommended_steps_land_on_turning_points_and_keep_history(compiled):
    from exleaf.exudyn.bench_model import QuarterVehicle, build_quarter_vehicle

    law = EPLS(heavy_spring("elastic-linear"))
    SC, mbs = fresh_system()

    def leaf(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x0, compiled=compiled, recommend_step=True)

    items = build_quarter_vehicle(mbs, leaf, QuarterVehicle(), law.params.k_L)
    spring = items["spring"]
    s_x = mbs.AddSensor(ii.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Displacement))
    s_F = mbs.AddSensor(ii.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=spring.force_output))
    mbs.Assemble()
    fixed_steps = 500
    mbs.SolveDynamic(settings(fixed_steps, 2.0, adaptive=True), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    x = mbs.GetSensorStoredData(s_x)[:, 1]
    F = mbs.GetSensorStoredData(s_F)[:, 1]
    assert len(x) - 1 > fixed_steps  # the recommendations shortened steps
    dx = np.diff(x)
    reversal_steps = np.flatnonzero(np.sign(dx[1:]) != np.sign(dx[:-1]))
    assert reversal_steps.size >= 4
    F_core = law.simulate(x)
    assert np.max(np.abs(F - F_core)) <= 1e-6 * np.max(np.abs(F_core))


def test_second_solve_after_sync_repeats_the_first():
    # compiled springs carry their published history between solves; sync_leaf_springs puts
    # them back on the initial state, from which Exudyn starts every solve
    from exleaf.exudyn.connector import sync_leaf_springs

    law = EPLS(heavy_spring("elastic-nonlinear"))
    sig = signal1([-0.05], [0.01], period=6.0, cycles=1, fs=10.0)
    SC, mbs = fresh_system()
    _, s_py, _ = build_rig(mbs, law, sig.time, sig.displacement, compiled=False)
    _, s_c, _ = build_rig(mbs, law, sig.time, sig.displacement, compiled=True)
    mbs.Assemble()
    runs = []
    for _ in range(2):
        sync_leaf_springs(mbs)
        mbs.SolveDynamic(settings(len(sig) - 1, sig.time[-1]), solverType=exu.DynamicSolverType.GeneralizedAlpha)
        runs.append([mbs.GetSensorStoredData(s)[:, 1].copy() for s in (s_py, s_c)])
    F_core = law.simulate(sig.displacement)
    for F_py, F_c in runs:
        assert np.max(np.abs(F_py - F_core)) <= 1e-6 * np.max(np.abs(F_core))
        assert np.max(np.abs(F_c - F_core)) <= 1e-6 * np.max(np.abs(F_core))
