"""The leaf stack under a free chassis (exleaf.exudyn.leafstack_free): its static start is the
leaf stack's loading branch at the chassis weight, and the dynamic run obeys Newton's law for
the chassis.  Real Exudyn solves (static settle, generalized-alpha), about 20 s in all."""

from __future__ import annotations

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.geometry.stack import load_spring
from exleaf.params import Layout

pytestmark = pytest.mark.exudyn

LAYOUT = Layout(0.510, 0.478)  # data/suspension/multileaf_rig.json's hangers
MASS = 3500.0  # its chassis mass [kg]
G = 9.81


@pytest.mark.slow
def test_static_sag_is_the_loading_branch_at_the_chassis_weight():
    """Two independent paths to the same point: the free chassis settled by its weight (held,
    then released under force control, hangers moving) and the fixed-hanger rig driven by the
    seat's displacement; the rig's loading curve crosses -m g where the chassis comes to rest."""
    from exleaf.exudyn.leafstack_free import build_free_chassis, settle_weight
    from exleaf.exudyn.leafstack_run import run_rig

    spec = load_spring("multileaf")
    fr = build_free_chassis(spec, LAYOUT, MASS)
    eq = settle_weight(fr)
    weight = MASS * G
    assert eq["hanger_vertical_sum"] == pytest.approx(weight, rel=1e-4)
    assert eq["seat_force"] == pytest.approx(-weight, rel=1e-4)
    assert eq["held_steps"] >= 10  # it was held most of the way (force control from rest fails)

    x = np.linspace(0.0, -0.056, 57)  # 1 mm load steps, from rest, past the sag
    F = run_rig(spec, LAYOUT, np.arange(x.size, dtype=float), x)["force"].to_numpy()
    assert np.all(np.diff(F) < 0)  # a loading branch
    x_at_weight = float(np.interp(-weight, F[::-1], x[::-1]))
    # measured: 6 µm apart at a 52.9 mm sag; 0.1 mm is 0.2 % of the sag
    assert abs(eq["sag"] - x_at_weight) < 1e-4


@pytest.mark.slow
def test_dynamic_run_starts_at_rest_and_obeys_newton_for_the_chassis():
    """0.2 s with the axle held, then the axle lowered 4 mm in 0.2 s: the chassis stays put while
    the axle is held (the start is an equilibrium), and at every sample its mass times its
    acceleration is the sum of the hanger vertical forces minus its weight."""
    from exleaf.exudyn.leafstack_free import leafstack_suspension_free
    from exleaf.exudyn.suspension import COLUMNS

    t = np.arange(0.0, 0.4 + 1e-9, 0.02)
    x0 = -0.045
    x = x0 + np.where(t <= 0.2, 0.0, 0.004 * 0.5 * (1 - np.cos(np.pi * (t - 0.2) / 0.2)))
    df, info = leafstack_suspension_free("multileaf", LAYOUT, t, x, MASS, step=0.01)
    assert tuple(df.columns) == COLUMNS
    weight = MASS * G
    hold = df["time"] <= 0.2
    assert df["seat_deflection"].iloc[0] == pytest.approx(info["sag"], abs=1e-6)
    assert np.ptp(df.loc[hold, "chassis_z"]) < 5e-5
    assert np.max(np.abs(df.loc[hold, "chassis_acceleration"])) * MASS < 0.01 * weight
    hangers = df["front_vertical"] + df["rear_vertical"]
    newton = MASS * df["chassis_acceleration"] - (hangers - weight)
    assert np.max(np.abs(newton)) < 1e-3 * weight
    # the axle went down 4 mm in 0.2 s; the chassis (about 3 Hz on the spring) follows, overshooting
    assert -0.008 < df["chassis_z"].iloc[-1] - df["chassis_z"].iloc[0] < -0.002
    # the seat carries what the hangers carry, up to the leaves' inertia (36 kg)
    assert np.max(np.abs(df["seat_force"] + hangers)) < 0.01 * weight
    assert info["steps"] == 40 and info["reduced_steps"] == 0  # one commit per 0.01 s step


def test_bad_input_is_refused():
    from exleaf.exudyn.leafstack_free import leafstack_suspension_free

    t = np.array([0.0, 0.1])
    with pytest.raises(ExleafError, match="chassis mass"):
        leafstack_suspension_free("multileaf", LAYOUT, t, -0.04 + 0 * t, -1.0)
    with pytest.raises(ExleafError, match="spectral radius"):
        leafstack_suspension_free("multileaf", LAYOUT, t, -0.04 + 0 * t, MASS, spectral_radius=1.5)
    with pytest.raises(ExleafError, match="increase"):
        leafstack_suspension_free("multileaf", LAYOUT, t[::-1], -0.04 + 0 * t, MASS)


def test_friction_commit_is_idempotent():
    """The committed stick force re-clips to the same friction force (a step without slip keeps
    it); committing the clipped force itself would lower it inside the rounded corner."""
    from exleaf.exudyn.leafstack_contact import CORNER, clip
    from exleaf.exudyn.leafstack_free import unclip

    limit = 500.0
    for v in np.linspace(-1.5 * limit, 1.5 * limit, 61):
        f = clip(v, limit)
        assert clip(unclip(f, limit), limit) == pytest.approx(f, abs=1e-9)
    v = (1.0 + 0.5 * CORNER) * limit  # inside the corner: the plain re-clip shrinks it
    assert clip(clip(v, limit), limit) < clip(v, limit) - 1.0
    assert unclip(limit, limit) == pytest.approx((1.0 + CORNER) * limit)
    assert unclip(123.0, 0.0) == 0.0
