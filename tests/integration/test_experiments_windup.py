"""Axle wind-up cases and the leaf-stack check (exleaf.experiments.windup, exleaf.exudyn.windup)."""

import numpy as np
import pytest

from exleaf.descriptions.suspension import static_deflection
from exleaf.descriptions.vehicle import load_vehicle
from exleaf.descriptions.windup import HalfSpringWindup
from exleaf.experiments.windup import Config, hanger_friction, lifted_hangers, run, stack_check
from exleaf.laws import EPLS
from exleaf.paths import data_dir


@pytest.fixture(scope="module")
def result():
    return run(Config(stack_axles=()))


def test_brake_windup_sits_in_the_loop_and_springs_back(result):
    spec = load_vehicle(data_dir() / "vehicle" / "truck_4x2.json")
    for axle, df in result.curves["brake"].items():
        p = result.metrics["windup_law"][axle]
        torque = df["torque"].to_numpy()
        hold = (df["time"] > 1.5) & (df["time"] < result.metrics["cases"]["brake"]["stop_s"])
        theta, T = df["angle"][hold].mean(), torque[hold].mean()
        # the relieved front half between its solid and unloading rates, the rear one loading
        # (the mean of the swing the ramp leaves: inside the loop the spring is the undamped solid beam)
        assert 0.98 * T / (0.5 * (p["k"] + p["k_L"])) <= theta <= 1.02 * T / (0.5 * (p["k_L"] + p["k_UL"]))
        assert 0 < df["angle"].iloc[-1] < 0.2 * theta  # released: a small residual turn
        # the hangers carry the static load and the couple: braking relieves the front one
        np.testing.assert_allclose(df["front_vertical"] + df["rear_vertical"], -p["static_force"], rtol=1e-9)
        L = spec.axles[axle].spring.geometry.loaded_length(p["static_deflection"])
        change = df["front_vertical"] - df["front_vertical"].iloc[0]
        np.testing.assert_allclose(change[hold], -df["spring_torque"][hold] / L, rtol=0.05)


def test_traction_winds_the_rear_axle_the_other_way(result):
    brake, launch = result.curves["brake"]["rear"], result.curves["traction"]["rear"]
    assert launch["angle"].iloc[-1] < 0 < brake["angle"].max()
    assert "front" not in result.curves["traction"]
    assert launch["front_vertical"].iloc[-1] > launch["front_vertical"].iloc[0]
    assert not result.curves["stack"]


def test_simplified_model_follows_the_leaf_stack_under_seat_torque():
    """A small case of study 07's check: the rear spring's stack, three steps per ramp."""
    spec = load_vehicle(data_dir() / "vehicle" / "truck_4x2.json")
    mount = spec.axles["rear"].spring
    vertical = EPLS(mount.params)
    law = HalfSpringWindup(vertical, mount.stack, mount.layout, static_deflection(vertical, -0.5 * spec.axle_load("rear")))
    m, frame = stack_check(mount, law, [6000.0, -7000.0], steps=3)
    assert m["angle_nrmse"] < 0.06
    for hanger in ("front", "rear"):
        assert m[f"{hanger}_longitudinal_nrmse"] < 0.10 < m[f"{hanger}_longitudinal_nrmse_frictionless"]
        assert m[f"{hanger}_vertical_nrmse"] < 0.05
    assert 0.6 < m["energy_ratio"] < 1.4  # the halves' loop dissipates about the stack's energy
    assert abs(m["max_torque"] - 7000.0) < 0.15 * 7000.0  # the stack carried about the torque asked for
    assert abs(frame["stack_angle"].iloc[0]) < 1e-12 and frame["torque"].iloc[0] == 0.0
    assert m["rig_sub_steps"] == 0  # every sample solved as it is, none interpolated


def test_hanger_friction_of_a_mount_without_one_is_fitted_on_its_rig_record():
    front = load_vehicle(data_dir() / "vehicle" / "truck_4x2.json").axles["front"].spring
    assert front.hanger_friction is None
    fr = hanger_friction(front)
    assert fr.mu == front.stack.hangers.contact.friction and 1e5 < fr.stick_stiffness < 1e8
    assert "parabolic_normal_outer" in fr.source


def test_minimum_hanger_forces_and_lift_off_are_reported(result):
    cases = result.metrics["cases"]
    for case, per in cases.items():
        for axle, v in per.items():
            if isinstance(v, dict):
                df = result.curves[case][axle]
                assert v["min_front_vertical"] == pytest.approx(df["front_vertical"].min())
    assert lifted_hangers(cases) == []  # the shipped cases keep contact
    harder = {"brake": {"front": {**cases["brake"]["front"], "min_front_vertical": -5.0}}}
    assert lifted_hangers(harder) == ["brake, front front"]
