"""The truck's small-angle matrices against the exact rigid-body kinematics (finite differences)."""

import numpy as np
import pytest

from exleaf.descriptions import vehicle as vdesc
from exleaf.descriptions.suspension import GRAVITY
from exleaf.descriptions.vehicle_small_angle import COORDINATES, SIDES, small_angle_model
from exleaf.paths import data_dir


def _rot(axis, a):
    """Rotation by ``a`` about the coordinate axis ``axis`` (right hand)."""
    c, s = np.cos(a), np.sin(a)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _chassis_rotation(q):
    return _rot(0, q[3]) @ _rot(1, q[4]) @ _rot(2, q[5])  # Tait-Bryan x, y, z (Exudyn's Rxyz)


def _axle(spec, axle, q):
    """Exact position of the axle centre and the axle's rotation matrix for coordinates ``q``."""
    ax = spec.axles[axle]
    cg = np.array([-spec.cg_from_front, 0.0, spec.cg_height])
    centre = np.array([0.0 if axle == "front" else -spec.wheelbase, 0.0, ax.wheel_radius - vdesc.static_tyre_deflection(spec, axle)])
    sL, sR = q[COORDINATES.index(f"s_{axle}_left")], q[COORDINATES.index(f"s_{axle}_right")]
    half = 0.5 * ax.spring_track
    u, rho = 0.5 * (sL + sR), np.arcsin(np.clip((sL - sR) / (2 * half), -1, 1))
    A = _chassis_rotation(q)
    return cg + q[:3] + A @ (centre - cg + [0.0, 0.0, u]), A @ _rot(0, rho)


def _wheel_height(spec, axle, sign, q):
    r, A = _axle(spec, axle, q)
    return (r + A @ [0.0, sign * 0.5 * spec.axles[axle].track, 0.0])[2]


def _jacobian(f, n, eps=1e-6):
    return np.column_stack([(f(eps * e) - f(-eps * e)) / (2 * eps) for e in np.eye(n)])


def _hessian(f, n, eps=1e-4):
    H = np.empty((n, n))
    E = np.eye(n) * eps
    for i in range(n):
        for j in range(n):
            H[i, j] = (f(E[i] + E[j]) - f(E[i] - E[j]) - f(E[j] - E[i]) + f(-E[i] - E[j])) / (4 * eps * eps)
    return H


@pytest.fixture(scope="module")
def spec():
    return vdesc.load_vehicle(data_dir() / "vehicle" / "truck_4x2.json")


def test_mass_matrix_is_the_kinetic_energy_of_the_exact_motion(spec):
    model = small_angle_model(spec)
    n = len(COORDINATES)
    ch = spec.chassis
    M = np.zeros((n, n))
    M[:3, :3] = ch.mass * np.eye(3)
    M[3:6, 3:6] = np.diag(ch.inertia)
    for axle in vdesc.AXLES:
        J = _jacobian(lambda q: _axle(spec, axle, q)[0], n)
        dA = [(_axle(spec, axle, 1e-6 * e)[1] - _axle(spec, axle, -1e-6 * e)[1]) / 2e-6 for e in np.eye(n)]
        W = np.column_stack([[d[2, 1], d[0, 2], d[1, 0]] for d in dA])  # ω = vee(dA/dt Aᵀ) at rest
        body = spec.axles[axle].body
        M += body.mass * J.T @ J + W.T @ np.diag(body.inertia) @ W
    np.testing.assert_allclose(model.mass_matrix, M, rtol=1e-7, atol=1e-6 * np.abs(M).max())


def test_wheel_rows_and_geometric_stiffness_follow_the_exact_heights(spec):
    model = small_angle_model(spec)
    n = len(COORDINATES)
    K = np.zeros((n, n))
    for axle in vdesc.AXLES:
        ax = spec.axles[axle]
        K += ax.body.mass * GRAVITY * _hessian(lambda q: _axle(spec, axle, q)[0][2], n)
        tyre_load = ax.tyre.stiffness * vdesc.static_tyre_deflection(spec, axle)
        for side, sign in SIDES:
            height = lambda q: _wheel_height(spec, axle, sign, q)  # noqa: E731
            np.testing.assert_allclose(_jacobian(lambda q: np.atleast_1d(height(q)), n)[0], model.wheel_rows[axle, side], atol=1e-8)
            K -= tyre_load * _hessian(height, n)
    np.testing.assert_allclose(model.geometric_stiffness, K, atol=1e-4 * np.abs(K).max())
    # the wheel loads below the centre of gravity tip the chassis over: negative roll and pitch stiffness
    assert model.geometric_stiffness[3, 3] < 0 and model.geometric_stiffness[4, 4] < 0


def test_gravity_is_the_weight_on_the_exact_heights(spec):
    model = small_angle_model(spec)
    n = len(COORDINATES)
    g = np.zeros(n)
    g[2] = -spec.chassis.mass * GRAVITY
    for axle in vdesc.AXLES:
        g -= spec.axles[axle].body.mass * GRAVITY * _jacobian(lambda q: np.atleast_1d(_axle(spec, axle, q)[0][2]), n)[0]
    np.testing.assert_allclose(model.gravity, g, atol=1e-6 * np.abs(g).max())


def test_point_height_is_second_order_exact(spec):
    model = small_angle_model(spec)
    point = np.asarray(spec.seat_point)
    rng = np.random.default_rng(3)
    for scale in (1e-2, 2e-2):
        q = rng.normal(size=len(COORDINATES)) * scale
        exact = q[2] + (_chassis_rotation(q) @ point)[2] - point[2]
        error = abs(model.point_height(point, q) - exact)
        first_order = abs(q @ model.point_row(point) - exact)
        assert error < 5 * np.linalg.norm(q[3:6]) ** 3 and error < 0.1 * first_order


def _contact(spec, axle, sign, q):
    """Exact position of a tyre's contact point (below the wheel centre by its height at rest)."""
    ax = spec.axles[axle]
    r, A = _axle(spec, axle, q)
    z0 = ax.wheel_radius - vdesc.static_tyre_deflection(spec, axle)
    return r + A @ [0.0, sign * 0.5 * ax.track, -z0]


def test_contact_rows_follow_the_exact_contact_points_and_hold_every_horizontal_coordinate(spec):
    model = small_angle_model(spec)
    n = len(COORDINATES)
    for axle in vdesc.AXLES:
        for side, sign in SIDES:
            J = _jacobian(lambda q: _contact(spec, axle, sign, q)[:2], n)
            np.testing.assert_allclose(model.contact_rows[axle, side], J, atol=1e-8)
    K = model.restraint_stiffness
    for name in ("x", "y", "yaw"):
        i = COORDINATES.index(name)
        assert K[i, i] > 0 and model.restraint_damping[i, i] > 0, name
    np.testing.assert_allclose(K, K.T, atol=1e-9 * np.abs(K).max())
    assert np.all(np.linalg.eigvalsh(K) > -1e-6 * np.abs(K).max())  # a restraint stores energy


def test_springs_roll_stiffness_acts_on_the_axles_roll_relative_to_the_chassis(spec):
    model = small_angle_model(spec)
    base = small_angle_model(_without_spring_restraint(spec, lateral=False))
    for axle in vdesc.AXLES:
        half = 0.5 * spec.axles[axle].spring_track
        q = np.zeros(len(COORDINATES))
        rho = 1e-3
        q[COORDINATES.index(f"s_{axle}_left")], q[COORDINATES.index(f"s_{axle}_right")] = half * rho, -half * rho
        extra = 0.5 * q @ (model.restraint_stiffness - base.restraint_stiffness) @ q
        assert extra == pytest.approx(0.5 * spec.axles[axle].spring_roll_stiffness * rho**2, rel=1e-9)
    # and the springs' lateral compliance in series with the tyres' softens the lateral restraint
    base = small_angle_model(_without_spring_restraint(spec))
    i = COORDINATES.index("y")
    assert 0 < model.restraint_stiffness[i, i] < base.restraint_stiffness[i, i]


def _without_spring_restraint(spec, lateral=True):
    from dataclasses import replace

    return replace(
        spec,
        axles={
            a: replace(ax, spring_roll_stiffness=0.0, spring_lateral_stiffness=0.0 if lateral else ax.spring_lateral_stiffness)
            for a, ax in spec.axles.items()
        },
    )


def test_every_one_of_the_ten_modes_has_a_frequency(spec):
    from dataclasses import replace

    from exleaf.descriptions.vehicle_small_angle import linear_stiffness, modes

    rates = {"front": 5.3e5, "rear": 6.9e5}
    model = small_angle_model(spec)
    found = modes(model, linear_stiffness(spec, model, rates))
    freqs = np.array([m["frequency_hz"] for m in found])
    assert len(freqs) == 10 and np.all(np.isfinite(freqs)) and np.all(freqs > 0.2), freqs
    names = {m["coordinate"] for m in found}
    assert {"x", "y", "yaw", "roll", "pitch", "z"} <= names
    # without the tyres' horizontal stiffness x, y and yaw have none
    bare = replace(
        spec, axles={a: replace(ax, tyre=replace(ax.tyre, lateral_stiffness=0.0, longitudinal_stiffness=0.0)) for a, ax in spec.axles.items()}
    )
    bare_model = small_angle_model(bare)
    bare_freqs = np.array([m["frequency_hz"] for m in modes(bare_model, linear_stiffness(bare, bare_model, rates))])
    assert np.sum(~(bare_freqs > 1e-3)) >= 3


def test_seat_horizontal_acceleration_is_the_chassis_point_s_with_the_tilted_weight(spec):
    model = small_angle_model(spec)
    point = np.asarray(spec.seat_point)
    n = len(COORDINATES)
    J = _jacobian(lambda q: q[:3] + _chassis_rotation(q) @ point, n)
    rng = np.random.default_rng(5)
    q_tt = rng.normal(size=n)
    ax, ay = model.point_horizontal_acceleration(point, np.zeros(n), q_tt)
    assert ax == pytest.approx(J[0] @ q_tt, rel=1e-6) and ay == pytest.approx(J[1] @ q_tt, rel=1e-6)
    tilt = np.zeros(n)
    tilt[COORDINATES.index("roll")], tilt[COORDINATES.index("pitch")] = 0.01, 0.02
    ax, ay = model.point_horizontal_acceleration(point, tilt, np.zeros(n))
    # at rest, rolled left side up: the seat's y axis tilts up and the weight pulls along -y, which an
    # accelerometer reads as +g*roll; pitched nose down, the x axis tilts down: -g*pitch
    assert ay == pytest.approx(GRAVITY * 0.01) and ax == pytest.approx(-GRAVITY * 0.02)
