"""The leaf-stack rig's seat-rotation drive (exleaf.exudyn.leafstack): a turned clamp against
beam theory, no change to the rig without a rotation, the refusals."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from exleaf.descriptions.windup import seat_compliances
from exleaf.errors import ExleafError
from exleaf.geometry.stack import Clamp, ContactLaw, Leaf, RigHangers, SpringStack
from exleaf.params import Layout

SYMMETRIC = Layout(0.5, 0.5)


def _one_leaf(clamp=0.05):
    lf = Leaf(half_length=0.6, width=0.09, thickness=0.014)
    return SpringStack(
        "one leaf",
        (lf,),
        camber_radius=1e4,
        element_length=0.05,
        clamp=Clamp(clamp),
        hangers=RigHangers(0.0, ContactLaw(0.0, 1e10, 1e8)),
        working_range=(-0.01, -0.001),
    )


@pytest.mark.exudyn
def test_turned_clamp_of_one_leaf_matches_beam_theory():
    from exleaf.exudyn.leafstack_run import run_rig

    spec = _one_leaf()
    theta = np.array([0.0, 0.0, 0.002, 0.004, 0.002, 0.0, -0.002, -0.004])
    t = np.arange(theta.size, dtype=float)
    df = run_rig(spec, SYMMETRIC, t, np.full(t.size, -0.004), seat_rotation=theta)
    slope = np.polyfit(df["seat_rotation"], df["seat_torque"], 1)[0]
    f = seat_compliances(spec, SYMMETRIC)
    held = 1.0 / (f["f_tt"] - f["f_vt"] ** 2 / f["f_vv"])  # the seat's height held by the rig
    assert slope == pytest.approx(held, rel=0.02)
    # the couple is carried by the hangers as a pair whose moment balances it (turning the
    # front end up relieves the front hanger); the seat force does not move
    assert np.ptp(df["force"]) < 1e-3 * abs(df["force"].mean())
    pair = (df["front_force_y"] - df["rear_force_y"]) / 2 * (df["front_contact_x"] - df["rear_contact_x"])
    np.testing.assert_allclose(pair - pair[0], -(df["seat_torque"] - df["seat_torque"][0]), atol=1.0)
    assert df["front_force_y"][3] < df["front_force_y"][0] < df["front_force_y"][7]


@pytest.mark.exudyn
def test_no_rotation_leaves_the_rig_as_it_was():
    from exleaf.exudyn.leafstack_run import COLUMNS, run_rig

    spec = replace(_one_leaf(), hangers=RigHangers(0.04, ContactLaw(0.1, 5e8, 1e8)))
    t = np.arange(5, dtype=float)
    x = np.array([-0.002, -0.004, -0.006, -0.004, -0.005])
    plain = run_rig(spec, SYMMETRIC, t, x)
    turned = run_rig(spec, SYMMETRIC, t, x, seat_rotation=np.zeros(t.size))
    assert list(plain.columns) == list(COLUMNS)
    for column in COLUMNS:
        np.testing.assert_allclose(turned[column], plain[column], rtol=1e-9, atol=1e-9)
    assert {"seat_rotation", "seat_torque"} <= set(turned.columns)


def test_rotation_refusals():
    from exleaf.exudyn.leafstack_run import run_rig

    t = np.arange(3, dtype=float)
    with pytest.raises(ExleafError, match="clamp at least one element"):
        run_rig(_one_leaf(clamp=0.0), SYMMETRIC, t, -0.001 * t, seat_rotation=np.zeros(3))
    with pytest.raises(ExleafError, match="one value per displacement sample"):
        run_rig(_one_leaf(), SYMMETRIC, t, -0.001 * t, seat_rotation=np.zeros(2))
