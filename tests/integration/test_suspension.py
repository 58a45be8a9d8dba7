"""Simplified suspension (exleaf.exudyn.suspension): statics, hanger forces, dynamics, data files."""

import json
import math

import numpy as np
import pytest
from portable import absolute_spring_paths

from exleaf.descriptions import suspension as desc
from exleaf.errors import ExleafError
from exleaf.geometry.hanger import HangerGeometry, HangerProfile, Hangers
from exleaf.geometry.hanger_friction import HangerFriction
from exleaf.params import Layout
from exleaf.paths import data_dir

exs = pytest.importorskip("exleaf.exudyn.suspension")

SPEC_FILE = data_dir() / "suspension" / "multileaf_rig.json"
G = 9.81


@pytest.fixture(scope="module")
def spec():
    return desc.load_suspension(SPEC_FILE)


def _ramp(n=11, x0=-0.01, x1=-0.07, T=1.0):
    return np.linspace(0.0, T, n), np.linspace(x0, x1, n)


@pytest.mark.exudyn
@pytest.mark.parametrize("solver, sign", [("static", -1.0), ("dynamic", 1.0)])
def test_hanger_forces_sum_to_the_chassis_support_reaction(spec, solver, sign):
    """Static check: the two hangers' vertical forces carry what the ground joint measures."""
    t, x = _ramp()
    law = desc.connector_law(spec.spring, "epls_variable")
    df, _ = exs.simulate_suspension(spec, law, t, x, solver=solver)
    df = df.iloc[1:]  # the t = 0 row is the state before the first load step
    hangers = df.front_vertical + df.rear_vertical
    # the ground joint holds the chassis: its reaction balances the spring's push and the weight
    # (Exudyn reports constraint forces with opposite signs in static and dynamic solves)
    reaction = sign * df.support_force_z + spec.chassis.mass * G
    assert np.all(np.abs(hangers - reaction) <= 1e-3 * np.abs(reaction))
    assert np.all(np.abs(hangers + df.seat_force) <= 1e-3 * np.abs(df.seat_force))


@pytest.mark.exudyn
@pytest.mark.parametrize("kind", ["epls", "epls_variable", "linear"])
def test_seat_force_is_the_law_on_the_prescribed_deflection(spec, kind):
    """Chassis fixed: the actuator sets the deflection, the connector gives the law's force."""
    t = np.linspace(0.0, 4.0, 81)
    x = -0.045 + 0.03 * np.cos(2 * np.pi * t / 2.0)
    law = desc.connector_law(spec.spring, kind)
    df, info = exs.simulate_suspension(spec, law, t, x)
    assert np.max(np.abs(df.seat_deflection - x)) < 1e-9
    F = law.simulate(x, t)
    assert np.max(np.abs(df.seat_force - F)) <= 1e-8 * np.ptp(F)
    assert info["steps"] == 80


@pytest.mark.exudyn
def test_compiled_epls_connector_agrees(spec):
    t = np.linspace(0.0, 2.0, 41)
    x = -0.04 + 0.025 * np.sin(2 * np.pi * t) * np.exp(-t)
    law = desc.connector_law(spec.spring, "epls")
    df, _ = exs.simulate_suspension(spec, law, t, x, compiled=True)
    assert np.max(np.abs(df.seat_force - law.simulate(x, t))) <= 1e-8 * np.ptp(law.simulate(x, t))


def _geometry(kind, radius=None, camber=1.5, seat="pinned"):
    prof = HangerProfile(kind, radius)
    return HangerGeometry(Hangers(Layout(0.51, 0.478), prof, prof, source="test"), camber, seat)


def test_longitudinal_forces_follow_the_contact_directions():
    """Arc hangers: each hanger force leans along the contact normal, by beam-theory slopes."""
    g = _geometry("arc", 0.05)
    delta = np.linspace(-0.005, -0.08, 16)
    F = 1.2e6 * delta * (1 - 3 * delta)
    out = desc.chassis_attachment_forces(g, delta, F)
    a, b, rho = 0.51, 0.478, 1.5
    # DESIGN.md: theta = theta0 + delta*(a + 2b)/(2ab) at the front, (b + 2a)/(2ab) at the rear
    th_f = math.asin(a / rho) + delta * (a + 2 * b) / (2 * a * b)
    th_r = math.asin(b / rho) + delta * (b + 2 * a) / (2 * a * b)
    # the spring pushes each hanger up and inwards, towards the seat
    assert np.allclose(out["front_longitudinal"] / out["front_vertical"], -np.tan(th_f), rtol=1e-12)
    assert np.allclose(out["rear_longitudinal"] / out["rear_vertical"], np.tan(th_r), rtol=1e-12)
    assert np.all(out["front_vertical"] > 0) and np.all(out["rear_vertical"] > 0)
    # as the spring flattens, the forces turn towards the vertical
    ratio = -out["front_longitudinal"] / out["front_vertical"]
    assert np.all(np.diff(ratio) < 0)
    # pinned seat: moment balance about the seat (vehicle frame, contacts above the seat)
    st = g.state(delta)
    zf = -(st.front_contact[1] - delta)
    zr = -(st.rear_contact[1] - delta)
    moment = (
        st.front_contact[0] * out["front_vertical"]
        - zf * out["front_longitudinal"]
        + st.rear_contact[0] * out["rear_vertical"]
        - zr * out["rear_longitudinal"]
    )
    assert np.max(np.abs(moment)) < 1e-9 * np.max(np.abs(F))


def test_flat_hangers_carry_no_longitudinal_force_and_share_by_lever_arms():
    g = _geometry("flat", camber=None)
    delta = np.array([-0.02, -0.05])
    F = np.array([-20e3, -50e3])
    out = desc.chassis_attachment_forces(g, delta, F)
    assert np.all(out["front_longitudinal"] == 0) and np.all(out["rear_longitudinal"] == 0)
    a, b = 0.51, 0.478
    assert np.allclose(out["front_vertical"], -F * b / (a + b), rtol=1e-12)
    assert np.allclose(out["rear_vertical"], -F * a / (a + b), rtol=1e-12)


@pytest.mark.exudyn
def test_free_chassis_obeys_newton(spec):
    """Chassis free in heave: its acceleration is the spring's push minus its weight over its mass."""
    t = np.linspace(0.0, 1.0, 201)
    x = -0.01 * np.sin(2 * np.pi * 3 * t) ** 2
    law = desc.connector_law(spec.spring, "linear")
    df, _ = exs.simulate_suspension(spec, law, t, x, chassis="free", tolerance=1e-12)
    m = spec.chassis.mass
    expected = (-df.seat_force - m * G) / m
    assert abs(df.chassis_acceleration[0]) < 1e-6  # starts on its static equilibrium
    assert np.max(np.abs(df.chassis_acceleration - expected)) < 1e-6 * np.max(np.abs(expected)) + 1e-6
    assert np.ptp(df.chassis_z) > 1e-4  # it does move


def test_static_deflection_carries_the_weight(spec):
    law = desc.connector_law(spec.spring, "epls_variable")
    x0 = desc.static_deflection(law, -34e3)
    assert x0 < 0
    F = law.simulate(np.linspace(0, x0, 50))[-1]
    assert abs(F + 34e3) < 1e-6 * 34e3


def _absolute_paths(d):
    absolute_spring_paths(d["spring"], SPEC_FILE.parent)
    return d


def test_bad_data_files_are_refused(tmp_path, spec):
    d = _absolute_paths(json.loads(SPEC_FILE.read_text()))
    d["source"] = ""
    p = tmp_path / "s.json"
    p.write_text(json.dumps(d))
    with pytest.raises(ExleafError, match="source"):
        desc.load_suspension(p)
    d = _absolute_paths(json.loads(SPEC_FILE.read_text()))
    d["axle"]["mass"] = -1
    p.write_text(json.dumps(d))
    with pytest.raises(ExleafError, match="mass"):
        desc.load_suspension(p)
    d = _absolute_paths(json.loads(SPEC_FILE.read_text()))
    d["wheels"] = 4
    p.write_text(json.dumps(d))
    with pytest.raises(ExleafError, match="unknown key"):
        desc.load_suspension(p)
    with pytest.raises(ExleafError, match="connector"):
        desc.connector_law(spec.spring, "magic")
    with pytest.raises(ExleafError, match="chassis"):
        exs.simulate_suspension(spec, desc.connector_law(spec.spring, "epls"), *_ramp(), chassis="floating")


def test_leafstack_frame_in_suspension_convention():
    """The rig reports forces on the spring (rig frame); the suspension forces on the chassis."""
    import pandas as pd

    from exleaf.exudyn.suspension_leafstack import rig_to_suspension

    rig = pd.DataFrame(
        {
            "time": [0.0, 1.0],
            "displacement": [-0.02, -0.04],
            "force": [-2e4, -4e4],
            "front_force_x": [2e3, 3e3],
            "front_force_y": [9e3, 1.8e4],
            "rear_force_x": [-2.5e3, -3.5e3],
            "rear_force_y": [1.1e4, 2.2e4],
            "front_contact_x": [0.5, 0.49],
            "rear_contact_x": [-0.47, -0.46],
            "loaded_length": [0.97, 0.95],
        }
    )
    df = rig_to_suspension(rig)
    assert np.allclose(df.front_vertical + df.rear_vertical, -df.seat_force)
    # the hanger pushes the spring's front end forwards, so the spring pulls the chassis rearwards
    assert np.all(df.front_longitudinal < 0) and np.all(df.rear_longitudinal > 0)
    # the same sign as the hanger module's split (arc hangers lean the forces towards the seat)
    g = _geometry("arc", 0.04)
    out = desc.chassis_attachment_forces(g, df.seat_deflection.to_numpy(), df.seat_force.to_numpy())
    assert np.all(np.sign(out["front_longitudinal"]) == np.sign(df.front_longitudinal))
    assert np.all(np.sign(out["rear_longitudinal"]) == np.sign(df.rear_longitudinal))


def test_hanger_friction_leans_the_forces_and_keeps_the_vertical_sum():
    g = _geometry("arc", 0.05)
    t = np.linspace(0, 1, 21)
    delta = -0.04 + 0.03 * np.cos(2 * np.pi * t)  # compress first, then release
    F = 1.0e6 * delta
    mu = 0.1
    s = HangerFriction(mu).utilisation(delta, 1.0)  # instant switch: the slip direction
    assert s[1] == 1 and s[15] == -1 and s[0] == 1
    out = desc.chassis_attachment_forces(g, delta, F, friction=mu)
    ref = desc.chassis_attachment_forces(g, delta, F)
    assert np.allclose(out["front_vertical"] + out["rear_vertical"], -F, rtol=1e-12)
    # the force on the chassis leans by the friction angle, towards the seat less when compressing
    th = ref["front_angle"]
    assert np.allclose(out["front_angle"], th - s * np.arctan(mu), atol=1e-12)
    assert np.allclose(-out["front_longitudinal"] / out["front_vertical"], np.tan(th - s * np.arctan(mu)))
    with pytest.raises(ExleafError):
        desc.chassis_attachment_forces(g, delta, F, friction=-0.1)
