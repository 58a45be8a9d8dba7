"""Axle wind-up core (exleaf.descriptions.windup): beam compliances, scaled EPLS, hanger forces, load cases."""

import numpy as np
import pytest

from exleaf.descriptions import windup
from exleaf.descriptions.suspension import chassis_attachment_forces
from exleaf.descriptions.vehicle import load_vehicle
from exleaf.errors import ExleafError
from exleaf.geometry.layout import Layout
from exleaf.geometry.stack import spring_from_dict
from exleaf.laws import EPLS
from exleaf.params import EPLSParams
from exleaf.paths import data_dir

E, W, T = 206e9, 0.08, 0.012


def _single_leaf(clamp=0.0):
    return spring_from_dict(
        {
            "name": "one",
            "camber_radius": 1.5,
            "clamp": {"half_length": clamp},
            "material": {"E": E, "density": 7850.0},
            "leaves": [{"half_length": 0.6, "width": W, "thickness": T}],
        }
    )


def test_uniform_beam_compliances_are_the_textbook_ones():
    a, b = 0.55, 0.45
    L, EI = a + b, E * W * T**3 / 12
    f = windup.seat_compliances(_single_leaf(), Layout(a, b))
    assert 1 / f["f_vv"] == pytest.approx(3 * EI * L / (a * a * b * b), rel=1e-5)
    assert 1 / f["f_tt"] == pytest.approx(3 * EI * L**2 / (a**3 + b**3), rel=1e-5)
    # a rigid clamp stiffens both
    g = windup.seat_compliances(_single_leaf(0.05), Layout(a, b))
    assert g["f_vv"] < f["f_vv"] and g["f_tt"] < f["f_tt"]


def test_half_spring_law_has_the_beam_stiffness_and_a_preloaded_loop():
    p = EPLSParams("elastic-nonlinear", k=2e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.9, source="test")
    spring, layout = _single_leaf(0.05), Layout(0.5, 0.5)
    law = windup.HalfSpringWindup(EPLS(p), spring, layout, -0.04)
    f = windup.seat_compliances(spring, layout)
    assert law.stiffness(1.0) == pytest.approx(f["f_vv"] / f["f_tt"])  # small turns: r·k
    assert law.force(0.0, law.initial_state(0.0))[0] == pytest.approx(0.0, abs=1e-9)
    theta = 0.03 * np.sin(np.linspace(0, 4 * np.pi, 201))
    T = law.simulate(theta)
    # turning from rest (both halves on their loading envelope): the relieved front half turns
    # onto its solid line, the rear half goes on loading (equal halves here)
    start = (T[1] - T[0]) / (theta[1] - theta[0])
    assert start == pytest.approx(0.5 * (law.stiffness(p.k) + law.stiffness(p.k_L)), rel=1e-6)
    # the loop is open at zero turn (friction preloaded by the static load), not a wedge
    assert abs(theta[150]) < 1e-12 and abs(theta[200]) < 1e-12  # back through zero from each side
    assert T[200] - T[150] > 0.1 * np.ptp(T)  # rising above, falling below
    _, _, seat = law.forces(0.0, law.initial_state(0.0))
    assert seat == pytest.approx(1e6 * -0.04)  # both halves carry the static load


def test_angle_under_torque_inverts_the_law():
    p = EPLSParams("elastic-nonlinear", k=2e5, k_L=1.6e5, k_UL=1.3e5, yield_fraction=0.9, source="test")
    law = EPLS(p)
    T = np.concatenate([np.linspace(0, 6000, 7), [6000.0], np.linspace(6000, -7000, 14), np.linspace(-7000, 0, 8)])
    theta = windup.angle_under_torque(law, T)
    np.testing.assert_allclose(law.simulate(theta), T, atol=1e-6)
    assert theta[7] == theta[6]  # a held torque keeps its angle
    assert abs(theta[-1]) < 1e-12  # EPLS envelopes pass through the origin


def _rear_mount():
    return load_vehicle(data_dir() / "vehicle" / "truck_4x2.json").axles["rear"].spring


def test_hanger_split_with_the_couple_balances_it():
    mount = _rear_mount()
    n = 40
    d = np.full(n, -0.04)
    F = np.full(n, -26000.0)
    psi = 0.04 * np.sin(np.linspace(0, 2 * np.pi, n))
    T = 1.7e5 * psi
    for friction in (None, mount.hanger_friction):
        hf = windup.hanger_forces(mount.geometry, d, F, psi, T, friction=friction)
        np.testing.assert_allclose(hf["front_vertical"] + hf["rear_vertical"], -F, rtol=1e-12)
        st = mount.geometry.state(d)
        moment = sum(
            x * hf[f"{h}_vertical"] + (z - d) * hf[f"{h}_longitudinal"] for h, (x, z) in (("front", st.front_contact), ("rear", st.rear_contact))
        )
        if friction is None:  # with friction the clamp also takes the moment of the leaning forces
            np.testing.assert_allclose(moment - moment[0], -(T - T[0]), atol=1e-6)
        braking = np.argmax(T)
        assert (
            hf["front_vertical"][braking] < hf["front_vertical"][0] < hf["rear_vertical"][0] < hf["rear_vertical"][braking]
        )  # braking relieves the front hanger
    # without wind-up the split is the suspension's
    base = chassis_attachment_forces(mount.geometry, d, F, friction=mount.hanger_friction)
    still = windup.hanger_forces(mount.geometry, d, F, 0.0, 0.0, friction=mount.hanger_friction)
    for key, v in still.items():
        np.testing.assert_allclose(v, base[key], rtol=1e-12)
    with pytest.raises(ExleafError, match="loaded spring"):
        windup.hanger_forces(mount.geometry, d, 0.0, psi, T)


def test_brake_and_traction_cases():
    spec = load_vehicle(data_dir() / "vehicle" / "truck_4x2.json")
    b = windup.brake_stop(spec, 0.5, 60 / 3.6)
    mass = spec.chassis.mass + sum(ax.body.mass for ax in spec.axles.values())
    hold = (b["time"] > 1.0) & (b["time"] < b["stop"])
    total = b["force"]["front"] + b["force"]["rear"]
    np.testing.assert_allclose(total[hold], mass * 0.5 * 9.81)  # 0.5 g on the whole vehicle
    assert b["force"]["front"][hold][0] > b["force"]["rear"][hold][0]  # load transfer to the front
    assert total[-1] == 0.0 and b["stop"] == pytest.approx(0.5 + 0.15 + (60 / 3.6) / (0.5 * 9.81))
    t = windup.traction_launch(spec, 0.2)
    assert t["force"]["rear"][-1] == pytest.approx(-mass * 0.2 * 9.81) and not t["force"]["front"].any()
    with pytest.raises(ExleafError, match="brake_stop"):
        windup.brake_stop(spec, 0.0)
