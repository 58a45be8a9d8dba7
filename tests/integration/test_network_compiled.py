"""The compiled connectors of the rate-independent and velocity networks (issue 16): the same law
as the core network on the rig and in the bench vehicle, history safe under step rejection."""

from dataclasses import replace

import numpy as np
import pytest

from exleaf.analysis.signals import random_signal, signal1
from exleaf.errors import ExleafError
from exleaf.fit.training import Record, TrainingOptions, train_network
from exleaf.laws import EPLS
from exleaf.laws.network import TurningPointNetwork
from exleaf.laws.network_mlp import MLP
from exleaf.params import EPLSParams

exu = pytest.importorskip("exudyn")
from exudyn import itemInterface as ii  # noqa: E402
from rejection import settings, solve_disturbed

from exleaf.exudyn.bench_model import QuarterVehicle, build_quarter_vehicle, solve_quarter_vehicle  # noqa: E402
from exleaf.exudyn.connector import add_leaf_spring, sync_leaf_springs  # noqa: E402
from exleaf.exudyn.rig import build_rig, simulate_record  # noqa: E402

pytestmark = pytest.mark.exudyn

SPRING = EPLS(EPLSParams("elastic-nonlinear", k=2.4e6, k_L=0.9e6, k_UL=0.75e6, yield_fraction=0.87))


def training_records():
    records = []
    for sig in (
        random_signal(-0.08, -0.005, duration=200.0, fs=5.0, cutoff=0.4, seed=3),
        signal1([-0.06, -0.03], [0.004, 0.012], period=8.0, cycles=1, fs=5.0),
    ):
        records.append(Record(sig.time, sig.displacement, SPRING.simulate(sig.displacement), sig.name))
    return records


@pytest.fixture(scope="module", params=["rate-independent", "velocity"])
def network(request):
    """A trained rate-independent 3-8-1 with a force band and a reversal dead band (both in the
    compiled path), or a velocity 2-8-1."""
    options = TrainingOptions(seed=1, restarts=1, max_epochs=40)
    if request.param == "velocity":
        # the dropped chassis below bounces only if the network's damping at velocities it never
        # saw in training is light, which is luck of the weights: seed 2's is (1, 3 and 4 overdamp)
        return train_network(training_records(), "velocity", "2-8-1", replace(options, seed=2))[0]
    law, _ = train_network(training_records(), "rate-independent", "3-8-1", options, reversal_tolerance=2e-4)
    assert law.force_band is not None
    return law


def unseen_record():
    return random_signal(-0.085, -0.004, duration=40.0, fs=5.0, cutoff=0.4, seed=11)


@pytest.mark.parametrize("solver", ["static", "dynamic"])
def test_compiled_rig_equals_the_core_network(network, solver):
    sig = unseen_record()
    F_core = network.simulate(sig.displacement, sig.time)
    F = simulate_record(network, sig.time, sig.displacement, solver=solver, compiled=True)
    assert np.ptp(F_core) > 0.3 * np.max(np.abs(F_core))
    assert np.max(np.abs(F - F_core)) <= 1e-9 * np.max(np.abs(F_core))


def test_window_polynomials_are_the_branch_force_within_their_tolerance(network):
    """Inside a window the connector evaluates a polynomial instead of the network: wherever the
    fit says it holds, it is the clipped branch force to its tolerance (clipped by the expression
    where the band may cut in), and narrower windows hold where wider ones do not."""
    from exleaf.exudyn.network_windows import WINDOW_DEGREE, NetworkAlgebra

    if not isinstance(network, TurningPointNetwork):
        pytest.skip("windows are for the rate-independent network")
    algebra = NetworkAlgebra(network)
    sig = unseen_record()
    F_core = network.simulate(sig.displacement, sig.time)
    fitted = {}
    for i in range(5, len(sig), 40):  # branches through points of the record
        B, C = algebra.branch(sig.displacement[i], F_core[i])
        for x0 in np.linspace(-0.08, -0.01, 15):
            for width in (2e-4, 1e-3, 4e-3):
                fits, P, m, clipped = algebra.window(x0, x0 - width, WINDOW_DEGREE, B, C)
                fitted[width] = fitted.get(width, 0) + fits
                if not fits:
                    continue
                x = np.linspace(x0 - width, x0, 400)
                F = np.polyval(P[::-1], x - m)
                if not clipped:
                    F = network.force_band.clip(x, F)
                exact = np.array([algebra.force(xi, B, C) for xi in x])
                assert np.max(np.abs(F - exact)) <= algebra.window_tolerance
    assert fitted[2e-4] > fitted[1e-3] > fitted[4e-3]


def test_compiled_rig_without_windows_equals_the_core_network(network, monkeypatch):
    """Where no polynomial fits, the expression evaluates the network itself (here: nowhere)."""
    from exleaf.exudyn import network_windows

    if not isinstance(network, TurningPointNetwork):
        pytest.skip("windows are for the rate-independent network")
    monkeypatch.setattr(network_windows, "WINDOW_TOLERANCE", 0.0)
    sig = unseen_record()
    F_core = network.simulate(sig.displacement, sig.time)
    F = simulate_record(network, sig.time, sig.displacement, solver="dynamic", compiled=True)
    assert np.max(np.abs(F - F_core)) <= 1e-9 * np.max(np.abs(F_core))


def law_state_after(law, x, t):
    s = law.initial_state(x[0], t[0])
    for xi, ti in zip(x, t):
        _, s = law.force(xi, s, ti)
    return s


def test_rejections_and_repeated_iterations_do_not_change_history(network):
    sig = random_signal(-0.08, -0.01, duration=30.0, fs=5.0, cutoff=0.4, seed=7)
    run = solve_disturbed(network, sig, compiled=True)
    spring, mbs, t, x, F, count = run.spring, run.mbs, run.t, run.x, run.F, run.count
    assert count["repeats"] > 20 and count["rejections"] > 5
    F_core = network.simulate(x, t)  # the law on the accepted step-end deflections
    assert np.max(np.abs(F - F_core)) <= 1e-9 * np.max(np.abs(F_core))
    np.testing.assert_allclose(spring.state(mbs), law_state_after(network, x, t), rtol=1e-9, atol=1e-9)


def bench_vehicle_run(law, compiled, solver, steps=20000):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()

    def leaf(mbs, m_axle, m_chassis, x0):
        return add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x0, compiled=compiled)

    items = build_quarter_vehicle(mbs, leaf, QuarterVehicle(), SPRING.params.k_L)
    OV = exu.OutputVariableType
    sensors = [
        mbs.AddSensor(ii.SensorObject(objectNumber=items["spring"].object, storeInternal=True, outputVariableType=v))
        for v in (OV.Displacement, OV.Force)
    ]
    mbs.Assemble()
    if solver == "GeneralizedAlpha":
        solve_quarter_vehicle(mbs, steps, 1e-4)
    else:
        ss = settings(steps, steps * 1e-4, adaptive=True)
        ss.timeIntegration.adaptiveStep = False
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.RK44)
    t, x = mbs.GetSensorStoredData(sensors[0])[:, :2].T
    F = mbs.GetSensorStoredData(sensors[1])[:, 1]
    return t, x, F, mbs.sys["dynamicSolver"].it.newtonStepsCount / steps


@pytest.mark.parametrize("solver", ["GeneralizedAlpha", "RK44"])
def test_compiled_and_python_paths_agree_in_the_bench_vehicle(network, solver):
    (_, x0, F0, _), (t1, x1, F1, _) = (bench_vehicle_run(network, compiled, solver) for compiled in (False, True))
    assert np.count_nonzero(np.diff(np.sign(np.diff(x1)))) >= 5  # the spring really reversed
    # the two paths ask for Jacobians at other steps, so Newton stops elsewhere within its tolerance
    assert np.max(np.abs(F1 - F0)) <= 1e-6 * np.max(np.abs(F0))
    # the law itself is the same: the compiled force on its own deflections is the core network's
    assert np.max(np.abs(F1 - network.simulate(x1, t1))) <= 1e-9 * np.max(np.abs(F0))


def test_stiffness_changes_ask_for_jacobians_and_save_newton_iterations(network):
    from exleaf.exudyn import network_connector

    if not isinstance(network, TurningPointNetwork):
        pytest.skip("the velocity network asks for a Jacobian every few steps")
    *_, with_signal = bench_vehicle_run(network, True, "GeneralizedAlpha")
    change = network_connector.STIFFNESS_CHANGE
    network_connector.STIFFNESS_CHANGE = 1e300  # never a kink: modified Newton keeps its Jacobian
    try:
        *_, without = bench_vehicle_run(network, True, "GeneralizedAlpha")
    finally:
        network_connector.STIFFNESS_CHANGE = change
    assert with_signal < 1.4 < without


def test_second_solve_after_sync_repeats_the_first(network):
    sig = unseen_record()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    _, sensor, tau = build_rig(mbs, network, sig.time, sig.displacement, compiled=True)
    mbs.Assemble()
    runs = []
    for _ in range(2):
        ss = settings(len(sig) - 1, tau[-1], adaptive=True)
        ss.timeIntegration.adaptiveStep = False
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        runs.append(mbs.GetSensorStoredData(sensor)[:, 1].copy())
        sync_leaf_springs(mbs)
    np.testing.assert_array_equal(runs[0], runs[1])


def test_only_one_hidden_layer_compiles():
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = [mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0])) for _ in range(2)]
    m = [mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=k, coordinate=0)) for k in n]
    deep = TurningPointNetwork(MLP((3, 2, 2, 1), np.zeros(17), [-1, -1, -1], [0, 1, 1], -1.0, 1.0))
    with pytest.raises(ExleafError, match="one hidden"):
        add_leaf_spring(mbs, deep, markers=m, compiled=True)


@pytest.mark.parametrize("connection", ["relative-coordinate", "point-to-point"])
def test_both_connector_kinds_between_rigid_bodies(network, connection):
    # a chassis body dropped onto the spring from its free length: the two connector kinds
    # have different force-function signatures
    from exudyn.rigidBodyUtilities import InertiaCuboid

    L0, mass, runs = 0.4, 2500.0, []
    for compiled in (False, True):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        inertia = InertiaCuboid(density=mass / 0.3**3, sideLengths=[0.3] * 3)
        axle = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, 0.0], inertia=inertia, nodeType=exu.NodeType.RotationRxyz)
        chassis = mbs.CreateRigidBody(
            referencePosition=[0.0, 0.0, L0], inertia=inertia, gravity=[0.0, 0.0, -9.81], nodeType=exu.NodeType.RotationRxyz
        )
        for c in range(6):
            mbs.CreateCoordinateConstraint(itemNumbers=[None, axle], coordinates=[None, c])
            if c != 2:
                mbs.CreateCoordinateConstraint(itemNumbers=[None, chassis], coordinates=[None, c])
        axis = [0.0, 0.0, 1.0] if connection == "relative-coordinate" else None
        spring = add_leaf_spring(mbs, network, bodies=[axle, chassis], axis=axis, free_length=L0, compiled=compiled)
        n_chassis = mbs.GetObject(chassis)["nodeNumber"]
        s_z = mbs.AddSensor(ii.SensorNode(nodeNumber=n_chassis, storeInternal=True, outputVariableType=exu.OutputVariableType.Displacement))
        s_F = mbs.AddSensor(ii.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=spring.force_output))
        mbs.Assemble()
        ss = settings(4000, 0.8, adaptive=True)
        ss.timeIntegration.adaptiveStep = False
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        t, z = mbs.GetSensorStoredData(s_z)[:, [0, 3]].T
        runs.append((t, z, mbs.GetSensorStoredData(s_F)[:, 1]))
    (_, _, F0), (t1, z1, F1) = runs
    assert np.count_nonzero(np.diff(np.sign(np.diff(z1)))) >= 2  # it bounced
    assert np.max(np.abs(F1 - F0)) <= 1e-6 * np.max(np.abs(F0))
    assert np.max(np.abs(F1 - network.simulate(z1, t1))) <= 1e-9 * np.max(np.abs(F0))


def test_compiled_networks_and_epls_share_one_system():
    # one post-step function serves every compiled spring; each keeps its own history
    options = TrainingOptions(seed=2, restarts=1, max_epochs=30)
    laws = [
        train_network(training_records(), "rate-independent", "3-6-1", options)[0],
        train_network(training_records(), "velocity", "2-6-1", options)[0],
        SPRING,
    ]
    sig = unseen_record()
    records = [sig.displacement * s for s in (1.0, 0.8, 1.1)]
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    sensors = [build_rig(mbs, law, sig.time, x, compiled=True)[1] for law, x in zip(laws, records)]
    mbs.Assemble()
    ss = settings(len(sig) - 1, sig.time[-1], adaptive=True)
    ss.timeIntegration.adaptiveStep = False
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    for law, x, sensor in zip(laws, records, sensors):
        F_core = law.simulate(x, sig.time)
        assert np.max(np.abs(mbs.GetSensorStoredData(sensor)[:, 1] - F_core)) <= 1e-9 * np.max(np.abs(F_core))
