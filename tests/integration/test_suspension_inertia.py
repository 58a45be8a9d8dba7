"""The leaves' inertia in the simplified suspension (exleaf.exudyn.suspension_inertia)."""

import numpy as np
import pytest

from exleaf.descriptions import suspension as desc
from exleaf.errors import ExleafError
from exleaf.geometry.leaf_mass import LeafMass
from exleaf.laws.linear import LinearSpring
from exleaf.params import LinearParams
from exleaf.paths import data_dir

exs = pytest.importorskip("exleaf.exudyn.suspension")
G = 9.81
K = 1.5e6
#: A leaf mass far above a real spring's, so that its effect stands out of the solver's error.
HEAVY = LeafMass(front=(60.0, 150.0, 90.0), rear=(40.0, 100.0, 110.0))


@pytest.fixture(scope="module")
def spec():
    return desc.load_suspension(data_dir() / "suspension" / "multileaf_rig.json")


def _record():
    t = np.linspace(0.0, 1.0, 201)
    return t, -0.01 * np.sin(2 * np.pi * 3 * t) ** 2


def _free(spec, leaf_mass, law=None):
    t, x = _record()
    law = law or LinearSpring(LinearParams(k=K))
    return exs.simulate_suspension(spec, law, t, x, chassis="free", steps_per_sample=4, tolerance=1e-12, leaf_mass=leaf_mass)[0]


@pytest.mark.exudyn
def test_a_zero_leaf_mass_is_the_massless_spring_bit_for_bit(spec):
    law = desc.connector_law(spec.spring, "epls_variable")
    a = _free(spec, None, law)
    b = _free(spec, LeafMass((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), law)
    pd_testing = pytest.importorskip("pandas.testing")
    pd_testing.assert_frame_equal(a, b, check_exact=True)


@pytest.mark.exudyn
def test_the_chassis_follows_the_two_mass_equation(spec):
    """Linear spring, chassis free: (m + M_cc) z_c'' = -k delta - m g - M_sc a_s, integrated by
    scipy from the same static start; the outputs' momentum balance holds."""
    from scipy.integrate import solve_ivp

    from exleaf.exudyn.suspension_inertia import seat_acceleration

    t, x = _record()
    m, lm = spec.chassis.mass, HEAVY
    lift = -(x - x[0])
    acc = seat_acceleration(t, lift)
    delta0 = -m * G / K

    def rhs(tt, y):
        delta = delta0 + y[0] - np.interp(tt, t, lift)
        return [y[1], (-K * delta - m * G - lm.coupling * np.interp(tt, t, acc)) / (m + lm.chassis)]

    ref = solve_ivp(rhs, (0.0, 1.0), [0.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-12, max_step=1e-3).y[0]
    df, massless = _free(spec, lm), _free(spec, None)
    z = df.chassis_z - df.chassis_z[0]
    assert np.max(np.abs(z - ref)) < 0.01 * np.ptp(ref)
    # the leaves' mass matters far beyond that tolerance
    assert np.max(np.abs(massless.chassis_z - massless.chassis_z[0] - ref)) > 0.1 * np.ptp(ref)
    # seat force and both hangers' vertical forces: minus the leaves' momentum rate
    a_c = df.chassis_acceleration
    rate = (lm.seat + lm.coupling) * acc + (lm.coupling + lm.chassis) * a_c
    assert np.max(np.abs(df.seat_force + df.front_vertical + df.rear_vertical + rate)) < 1e-6 * np.max(np.abs(df.seat_force))
    # the actuator's force: the law's on the deflection less the inertia of the seat coordinate
    assert np.max(np.abs(df.seat_force - (K * df.seat_deflection - lm.seat * acc - lm.coupling * a_c))) < 1e-6 * K * 0.01


@pytest.mark.exudyn
def test_the_chassis_carries_only_its_own_weight(spec):
    """The leaves' share on the chassis moves with it but weighs nothing (the leaf stack's leaves
    have no gravity): held seat, the chassis stays on the massless spring's static deflection."""
    t = np.linspace(0.0, 0.5, 101)
    law = LinearSpring(LinearParams(k=K))
    df, _ = exs.simulate_suspension(spec, law, t, 0.0 * t, chassis="free", tolerance=1e-12, leaf_mass=HEAVY)
    assert np.max(np.abs(df.seat_deflection + spec.chassis.mass * G / K)) < 1e-9


def test_bad_leaf_mass_is_refused(spec):
    t, x = _record()
    law = LinearSpring(LinearParams(k=K))
    with pytest.raises(ExleafError, match="leaf_mass"):
        exs.simulate_suspension(spec, law, t, x, chassis="free", leaf_mass=56.0)
    with pytest.raises(ExleafError, match="dynamic solver"):
        exs.simulate_suspension(spec, law, t, x, solver="static", leaf_mass=HEAVY)


def test_seat_acceleration_is_the_second_difference():
    from exleaf.exudyn.suspension_inertia import seat_acceleration

    t = np.linspace(0.0, 1.0, 101)
    acc = seat_acceleration(t, 1.5 * t**2)  # exact for a parabola
    assert np.allclose(acc[1:], 3.0, rtol=1e-9)
    assert acc[0] == pytest.approx(1.5, rel=1e-9)  # from rest: half the first interval's velocity change


@pytest.mark.exudyn
@pytest.mark.parametrize("rho", [0.3, 0.8])
def test_integrator_acceleration_is_exudyns_on_a_prescribed_coordinate(rho):
    """A mass on a coordinate prescribed at every step by straight lines between samples: its
    constraint force over its mass is the filter's acceleration, not the second difference."""
    import exudyn as exu
    from exudyn import itemInterface as ii

    from exleaf.exudyn.suspension_inertia import integrator_acceleration, seat_acceleration

    rng = np.random.default_rng(3)
    tau = np.arange(201) * 5e-3
    lift = np.concatenate([[0.0], np.cumsum(rng.normal(0.0, 1e-4, 200))])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    node = mbs.AddNode(
        ii.NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0], numberOfODE2Coordinates=1)
    )
    mbs.AddObject(ii.ObjectGenericODE2(nodeNumbers=[node], massMatrix=[[7.0]]))
    ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    markers = [mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in (ground, node)]
    c = mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=markers, offsetUserFunction=lambda m_, t, i, o: float(np.interp(t, tau, lift))))
    rows = []

    def post(mbs_, t):
        rows.append((t, mbs_.GetObjectOutput(c, exu.OutputVariableType.Force)))
        return True

    mbs.SetPostStepUserFunction(post)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 1e10
    ss.timeIntegration.numberOfSteps, ss.timeIntegration.endTime, ss.timeIntegration.verboseMode = 200, float(tau[-1]), 0
    ss.timeIntegration.generalizedAlpha.spectralRadius = rho
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    r = np.array(rows)
    times, keep = np.unique(r[:, 0], return_index=True)
    force = np.interp(tau, times, r[keep, 1])
    acc = integrator_acceleration(tau, lift, rho)
    # (a dynamic solve reports the constraint force with the opposite sign)
    assert np.max(np.abs(-force / 7.0 - acc)) < 1e-6 * np.max(np.abs(acc))
    # the scheme's acceleration exceeds the path's second difference on a rough path
    assert np.std(acc[1:]) > 1.2 * np.std(seat_acceleration(tau, lift)[1:])


def test_a_seat_acceleration_needs_the_leaf_mass_and_one_value_per_sample(spec):
    t, x = _record()
    law = LinearSpring(LinearParams(k=K))
    with pytest.raises(ExleafError, match="seat_acceleration"):
        exs.simulate_suspension(spec, law, t, x, chassis="free", seat_acceleration=0.0 * t)
    with pytest.raises(ExleafError, match="seat_acceleration"):
        exs.simulate_suspension(spec, law, t, x, chassis="free", leaf_mass=HEAVY, seat_acceleration=t[:-1])
