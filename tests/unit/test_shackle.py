"""Eye-and-shackle geometry (exleaf.geometry.shackle): kinematics, statics, input checks."""

import json
import math

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.geometry.layout import Layout
from exleaf.geometry.shackle import (
    EyeShackleGeometry,
    Shackle,
    eye_shackle_from_dict,
    load_eye_shackle,
    shackle_from_dict,
)


def geometry(kind="compression", end="rear", angle=10.0, a=0.58, b=0.55, drop=(0.13, 0.12), length=0.1):
    return EyeShackleGeometry(Layout(a, b), drop, Shackle(end, length, math.radians(angle), kind), "test")


DELTA = np.linspace(-0.09, 0.02, 23)


@pytest.mark.parametrize("kind", ["tension", "compression"])
@pytest.mark.parametrize("end", ["front", "rear"])
@pytest.mark.parametrize("angle", [-5.0, 0.0, 12.0])
def test_design_angle_and_layout_at_zero_deflection(kind, end, angle):
    g = geometry(kind, end, angle)
    assert g.angle(0.0) == pytest.approx(math.radians(angle), abs=1e-10)
    a, b = g.spans(0.0)
    assert (a, b) == pytest.approx((0.58, 0.55), abs=1e-10)
    st = g.state(np.array([0.0]))
    assert st.seat_x[0] == pytest.approx(0.0, abs=1e-10)


def test_arc_is_inextensible_and_through_the_seat():
    g = geometry()
    st = g.state(DELTA)
    # the eye does not move; the shackle eye stays on its circle about the chassis pin
    assert np.allclose(st.eye_x, g.eye_pin[0]) and np.allclose(st.eye_z, g.eye_pin[1])
    r = np.hypot(st.shackle_x - g.shackle_pin[0], st.shackle_z - g.shackle_pin[1])
    assert np.allclose(r, 0.1, atol=1e-12)
    # the seat reaches the requested deflection
    qz = g._seat(st.angle)[1]
    assert np.allclose(qz, DELTA, atol=1e-10)


@pytest.mark.parametrize("kind", ["tension", "compression"])
@pytest.mark.parametrize("end", ["front", "rear"])
def test_loaded_length_grows_as_the_spring_is_compressed(kind, end):
    g = geometry(kind, end)
    st = g.state(DELTA)
    # compression (delta decreasing) flattens the arc: the eye-to-eye length grows, and the
    # shackle swings outboard, for either kind
    assert np.all(np.diff(st.loaded_length) < 0)
    assert np.all(np.diff(st.angle) < 0)


def test_tension_and_compression_shackle_eyes_move_opposite_ways():
    """Swinging outboard from a positive design angle, a compression shackle's eye (on the seat's
    side of its pin) moves towards the chassis pin's level, a tension shackle's away from it;
    the compression shackle's eye drop adds to the seat deflection, so for the same deflection
    its arc flattens less and its loaded length grows less."""
    c, t = geometry("compression"), geometry("tension")
    d = np.array([-0.06, -0.03])
    sc, stt = c.state(d), t.state(d)
    z0 = -0.12  # rear eye (the shackle's) height at zero deflection
    assert np.all(sc.shackle_z < z0) and np.all(stt.shackle_z > z0)
    assert np.all(sc.loaded_length < stt.loaded_length)


@pytest.mark.parametrize("kind", ["tension", "compression"])
def test_pin_forces_balance_seat_force_and_moment(kind):
    g = geometry(kind)
    F = -3e4 * (1 + 0.1 * DELTA / DELTA.min())
    for M, H in ((0.0, 0.0), (1500.0, -800.0)):
        p = g.pin_forces(DELTA, F, seat_couple=M, seat_horizontal=H)
        st = g.state(DELTA)
        qx, qz = g._seat(st.angle)
        # force balance
        assert np.allclose(p["eye_x"] + p["shackle_x"] + H, 0.0, atol=1e-6)
        assert np.allclose(p["eye_z"] + p["shackle_z"] + F, 0.0, atol=1e-6)
        # moment balance about the seat (any point will do)
        m = (
            (st.eye_x - qx) * p["eye_z"]
            - (st.eye_z - qz) * p["eye_x"]
            + (st.shackle_x - qx) * p["shackle_z"]
            - (st.shackle_z - qz) * p["shackle_x"]
            + M
        )
        assert np.allclose(m, 0.0, atol=1e-6)
        # the shackle is a two-force member: its force lies along the link
        ux = st.shackle_x - g.shackle_pin[0]
        uz = st.shackle_z - g.shackle_pin[1]
        assert np.allclose(p["shackle_x"] * uz - p["shackle_z"] * ux, 0.0, atol=1e-6)
    sign = 1 if kind == "tension" else -1
    assert np.all(np.sign(p["shackle_tension"]) == sign)  # the kinds carry the load as named
    assert np.all(p["eye_z"] > 0) and np.all(p["shackle_z"] > 0)  # both pins hold the spring up


def test_spans_interface_of_the_continuous_length_law():
    from exleaf.laws.epls_variable import EPLSVariable
    from exleaf.params import EPLSParams

    g = geometry()
    p = EPLSParams("elastic-linear", k=3e6, k_L=1e6, k_UL=0.8e6, layout=Layout(0.58, 0.55))
    law = EPLSVariable(p, g)
    assert law.ratio(0.0) == pytest.approx(1.0)
    assert law.ratio(-0.05) < 1.0  # longer loaded length, Eq. 3.8: softer
    F = law.simulate(np.concatenate([np.linspace(0, -0.05, 20), np.linspace(-0.05, 0, 20)]))
    assert np.all(np.isfinite(F))


def test_description_file_and_camber_radius():
    g = load_eye_shackle("eye_shackle_multileaf")
    assert g.shackle.end == "rear" and g.shackle.kind == "compression"
    assert g.angle(0.0) == pytest.approx(math.radians(10.0))
    d = {
        "source": "test",
        "layout": {"a": 0.5, "b": 0.5},
        "camber_radius": 1.5,
        "shackle": {"end": "front", "length": 0.08, "angle_deg": 5, "kind": "tension"},
    }
    g2 = eye_shackle_from_dict(d)
    assert g2.drop[0] == pytest.approx(1.5 - math.sqrt(1.5**2 - 0.25))
    assert json.loads(json.dumps(g2.to_dict()))["shackle"]["kind"] == "tension"


@pytest.mark.parametrize(
    "bad, match",
    [
        (dict(kind="pull"), "tension' or 'compression"),
        (dict(end="left"), "front' or 'rear"),
        (dict(length=-0.1), "positive"),
        (dict(length=100.0), "millimetres"),
        (dict(angle=75.0), "beyond"),
        (dict(drop=(0.7, 0.1)), "not below its span"),
        (dict(drop=(-0.01, 0.1)), "non-negative"),
        (dict(drop=(0.0, 0.0)), "above the eye-to-eye chord"),
    ],
)
def test_bad_geometry_refused(bad, match):
    with pytest.raises(ExleafError, match=match):
        geometry(**bad)


@pytest.mark.parametrize(
    "d, match",
    [
        ({"end": "rear", "length": 0.1, "angle_deg": 10}, "needs kind"),
        ({"end": "rear", "length": "0.1", "angle_deg": 10, "kind": "tension"}, "must be a number"),
        ({"end": "rear", "length": 0.1, "angle_deg": 10, "kind": "tension", "colour": 1}, "unknown key"),
        ([1, 2], "must be an object"),
    ],
)
def test_bad_shackle_block_refused(d, match):
    with pytest.raises(ExleafError, match=match):
        shackle_from_dict(d)


def test_bad_file_and_deflection_refused():
    with pytest.raises(ExleafError, match="exactly one of"):
        eye_shackle_from_dict(
            {"source": "x", "layout": {"a": 0.5, "b": 0.5}, "shackle": {"end": "rear", "length": 0.1, "angle_deg": 0, "kind": "tension"}}
        )
    with pytest.raises(ExleafError, match="source"):
        eye_shackle_from_dict(
            {"layout": {"a": 0.5, "b": 0.5}, "camber_radius": 2.0, "shackle": {"end": "rear", "length": 0.1, "angle_deg": 0, "kind": "tension"}}
        )
    g = geometry()
    with pytest.raises(ExleafError, match="past straight|shackle"):
        g.state(-0.2)  # beyond the camber: the arc would have to be flatter than straight
    with pytest.raises(ExleafError, match="finite"):
        g.angle(np.nan)
    with pytest.raises(ExleafError, match="finite"):
        g.pin_forces(-0.01, np.inf)


def test_parameter_file_with_eye_and_shackle_length(tmp_path):
    from exleaf.laws.epls_variable import EPLSVariable
    from exleaf.laws.registry import load_law

    d = {
        "model": "elastic-linear",
        "k": 3e6,
        "k_L": 7e5,
        "k_UL": 5.5e5,
        "layout": {"a": 0.57951, "b": 0.57951},
        "continuous_length": {"eye_shackle": "eye_shackle_multileaf"},
    }
    f = tmp_path / "p.json"
    f.write_text(json.dumps(d))
    law = load_law(f)
    assert isinstance(law, EPLSVariable)
    assert law.ratio(0.0) == pytest.approx(1.0, abs=1e-6)
    assert law.ratio(-0.06) < 1.0
    # written back, read again: the same law
    from exleaf.params import params_to_json

    g = tmp_path / "q.json"
    g.write_text(params_to_json(law.params))
    again = load_law(g)
    assert again.ratio(-0.06) == pytest.approx(law.ratio(-0.06))
    d["continuous_length"] = {"eye_shackle": "eye_shackle_multileaf", "hangers": "knife_normal"}
    f.write_text(json.dumps(d))
    with pytest.raises(ExleafError, match="either 'eye_shackle'"):
        load_law(f)


def test_an_eye_and_shackle_file_is_not_a_hanger_file():
    from exleaf.geometry.hanger_files import load_hangers
    from exleaf.paths import data_dir

    with pytest.raises(ExleafError, match="eye-and-shackle file"):
        load_hangers(data_dir() / "hangers" / "eye_shackle_multileaf.json")


def test_flat_deflection_is_where_the_kinematics_ends():
    """Just above the flat deflection the geometry solves (the arc nearly straight: the seat
    near the eye-to-eye chord), just below it refuses; the compiled range stops short of it."""
    g = load_eye_shackle("eye_shackle_multileaf")
    flat = g.flat_deflection
    st = g.state(0.995 * flat)
    chord_z = st.eye_z + (st.shackle_z - st.eye_z) * (st.seat_x - st.eye_x) / (st.shackle_x - st.eye_x)
    assert 0 < 0.995 * flat - chord_z < 2e-3
    with pytest.raises(ExleafError):
        g.angle(1.01 * flat)
    lo, hi = g.deflection_range
    assert lo == pytest.approx(0.98 * flat) and hi == pytest.approx(0.25 * min(g.drop))
