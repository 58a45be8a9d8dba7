"""Hanger geometry (exleaf.geometry.hanger): beam-theory end slopes, contact motion, forces, data files."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from exleaf.descriptions.suspension import chassis_attachment_forces
from exleaf.errors import ExleafError
from exleaf.geometry.hanger import HangerGeometry, HangerProfile, Hangers
from exleaf.geometry.hanger_files import geometry_from_dict, hangers_from_dict, load_geometry, load_hangers
from exleaf.geometry.hanger_split import fit_vertical_share
from exleaf.geometry.loaded_length import stiffness_ratio as stiffness_ratio_scalar
from exleaf.geometry.loaded_length import stiffness_ratio_array as stiffness_ratio
from exleaf.params import TABLE_3_4, Layout
from exleaf.paths import data_dir

DATA = data_dir() / "hangers"
NORMAL = TABLE_3_4["normal"]
FLAT = HangerProfile("flat")


def arc(r):
    return HangerProfile("arc", r)


def geometry(front, rear=None, layout=NORMAL, rho=None, seat="pinned", c=0.0):
    return HangerGeometry(Hangers(layout, front, rear or front, source="test"), rho, seat, c)


def simply_supported_beam(a, b, EI, P=1000.0, n=20001):
    """Deflection of a simply supported beam under a point load, by integrating M/EI twice.

    Independent of the closed forms: ``u`` from the front support, moment diagram from statics,
    ``v'' = M/EI`` integrated numerically, the integration constant from ``v(L) = 0``.
    Returns u [m], v [m], v' [-] (load ``P`` downward, so ``v < 0``).
    """
    L = a + b
    u = np.linspace(0.0, L, n)
    M = P * b / L * u - P * np.clip(u - a, 0.0, None)  # sagging moment
    slope_rel = cumulative_trapezoid(M / EI, u, initial=0.0)
    v_rel = cumulative_trapezoid(slope_rel, u, initial=0.0)
    slope0 = -v_rel[-1] / L
    return u, v_rel + slope0 * u, slope_rel + slope0


def clamped_seat_beam(span, c, EI, delta, n=20001):
    """One side of a clamped seat: root (|x| <= c) held level at height ``delta``, support at
    ``span`` at height 0.  Shooting on the tip force with the moment–curvature relation
    integrated numerically.  Returns s (distance from the seat) [m], w [m], w' [-] (d/ds)."""
    s = np.linspace(0.0, span, n)

    def shape(P):
        M = -P * np.clip(span - s, 0.0, None) * (s >= c)  # hogging towards the clamp
        slope = cumulative_trapezoid(M / EI, s, initial=0.0)
        return delta + cumulative_trapezoid(slope, s, initial=0.0), slope

    w1, _ = shape(1.0)
    w0, _ = shape(0.0)
    P = -w0[-1] / (w1[-1] - w0[-1])  # w is affine in P: make w(span) = 0
    w, slope = shape(P)
    return s, w, slope


# --- end slopes ------------------------------------------------------------------------------


@pytest.mark.parametrize("a,b", [(0.510, 0.478), (0.430, 0.398), (2.0, 1.0), (0.3, 0.7)])
@pytest.mark.parametrize("EI", [1.0e3, 7.5e4])
def test_end_slope_gains_match_numerical_beam(a, b, EI):
    u, v, dv = simply_supported_beam(a, b, EI)
    delta = np.interp(a, u, v)
    assert delta < 0  # compression negative
    rise_front = dv[0]  # rise from the front support towards the seat
    rise_rear = -dv[-1]  # rise from the rear support towards the seat
    g = geometry(FLAT, layout=Layout(a, b))
    gf, gr = g.slope_gains
    assert rise_front / delta == pytest.approx(gf, rel=1e-6)
    assert rise_rear / delta == pytest.approx(gr, rel=1e-6)
    tf, tr = g.end_slopes(delta)
    assert float(tf) == pytest.approx(rise_front, rel=1e-6)
    assert float(tr) == pytest.approx(rise_rear, rel=1e-6)


@pytest.mark.parametrize("a,b,c", [(0.510, 0.478, 0.05), (0.510, 0.478, 0.0), (0.3, 0.7, 0.1)])
def test_clamped_seat_gains_match_numerical_cantilevers(a, b, c):
    g = geometry(FLAT, layout=Layout(a, b), seat="clamped", c=c)
    delta = -0.03
    for span, gain in zip((a, b), g.slope_gains):
        s, w, dw = clamped_seat_beam(span, c, 2.0e4, delta)
        assert abs(w[-1]) < 1e-12 and np.all(dw[s <= c] == 0)
        assert -dw[-1] == pytest.approx(gain * delta, rel=1e-4)  # rise towards the seat


def test_seat_models_agree_for_a_symmetric_point_load():
    p = geometry(FLAT, layout=Layout(0.5, 0.5))
    c = geometry(FLAT, layout=Layout(0.5, 0.5), seat="clamped")
    assert p.slope_gains == pytest.approx(c.slope_gains)
    assert p._deflection_areas() == pytest.approx(c._deflection_areas())


def test_compression_lowers_both_end_slopes_from_the_free_camber():
    g = geometry(arc(0.1), rho=1.2)
    assert g.free_slopes == pytest.approx((np.arcsin(NORMAL.a / 1.2), np.arcsin(NORMAL.b / 1.2)))
    assert float(g.free_height(NORMAL.a)) == pytest.approx(-(1.2 - np.sqrt(1.2**2 - NORMAL.a**2)))
    d = np.linspace(0.0, -0.1, 11)
    tf, tr = g.end_slopes(d)
    assert (tf[0], tr[0]) == pytest.approx(g.free_slopes)
    assert np.all(np.diff(tf) < 0) and np.all(np.diff(tr) < 0)
    # the shorter (rear) span turns faster: (b + 2a)/(2ab) > (a + 2b)/(2ab) when a > b
    assert np.all(np.diff(tr) < np.diff(tf))


# --- flat hangers and knife edges --------------------------------------------------------------


@pytest.mark.parametrize("profile,rho", [(FLAT, None), (HangerProfile("arc", 0.0), None), (HangerProfile("arc", 0.0), 1.2)])
def test_fixed_loaded_length_without_camber_or_on_knife_edges(profile, rho):
    g = geometry(profile, rho=rho)
    d = np.linspace(-0.15, 0.05, 41)
    a, b = g.spans(d)
    assert np.array_equal(a, np.full_like(d, NORMAL.a))
    assert np.array_equal(b, np.full_like(d, NORMAL.b))
    assert np.array_equal(g.stiffness_ratio(d), np.ones_like(d))


@pytest.mark.parametrize("a,b", [(0.510, 0.478), (0.3, 0.7)])
def test_flat_hanger_end_motion_matches_numerical_shallow_arch(a, b):
    """Camber flattening moves the ends outward by −∫ z0'·w' dx (integrated numerically here)."""
    rho = 1.5
    g = geometry(FLAT, layout=Layout(a, b), rho=rho)
    u, v, dv = simply_supported_beam(a, b, 2.0e4)
    delta = np.interp(a, u, v)
    x = a - u  # front support at x = +a, seat at x = 0
    dz0_dx = -x / rho  # shallow free arc, apex at the seat
    dw_dx = -dv
    order = np.argsort(x)  # integrate over increasing x
    x, product = x[order], (dz0_dx * dw_dx)[order]
    front, rear = x >= 0, x <= 0
    da_num = -np.trapezoid(product[front], x[front])
    db_num = -np.trapezoid(product[rear], x[rear])
    a_d, b_d = g.spans(delta)
    assert da_num > 0 and db_num > 0  # outward
    assert float(a_d) - a == pytest.approx(da_num, rel=1e-5)
    assert float(b_d) - b == pytest.approx(db_num, rel=1e-5)


# --- arc hangers --------------------------------------------------------------------------------


def test_arc_contact_is_the_tangent_point_of_the_circle():
    R = 0.08
    g = geometry(arc(R), rho=1.3)
    d = np.linspace(0.0, -0.12, 13)
    st = g.state(d)
    assert st.front_contact[0][0] == pytest.approx(NORMAL.a)
    assert st.rear_contact[0][0] == pytest.approx(-NORMAL.b)
    assert st.front_contact[1][0] == pytest.approx(float(g.free_height(NORMAL.a)))
    for contact, normal, theta, towards_seat in (
        (st.front_contact, st.front_normal, st.theta_front, -1.0),
        (st.rear_contact, st.rear_normal, st.theta_rear, 1.0),
    ):
        # circle centre from the free contact, fixed to the chassis
        cx = contact[0][0] - R * normal[0][0]
        cz = contact[1][0] - R * normal[1][0]
        rx, rz = contact[0] - cx, contact[1] - cz
        np.testing.assert_allclose(np.hypot(rx, rz), R, rtol=1e-12)
        # the spring's tangent at the contact (rising towards the seat) is normal to the radius
        tx, tz = towards_seat * np.cos(theta), np.sin(theta)
        np.testing.assert_allclose(rx * tx + rz * tz, 0.0, atol=1e-15)
        np.testing.assert_allclose(np.hypot(*normal), 1.0, rtol=1e-12)


def test_arc_contact_motion_is_proportional_to_the_radius_and_inward_under_compression():
    d = np.linspace(0.0, -0.12, 25)
    radii = (0.025, 0.05, 0.1, 0.2)
    moves = []
    for R in radii:
        a, b = geometry(arc(R), rho=1.2).spans(d)
        moves.append((a - NORMAL.a, b - NORMAL.b))
        assert np.all(np.diff(a) < 0) and np.all(np.diff(b) < 0)  # contacts roll inwards
    for (da, db), R in zip(moves, radii):
        np.testing.assert_allclose(da, moves[0][0] * R / radii[0], rtol=1e-12, atol=1e-16)
        np.testing.assert_allclose(db, moves[0][1] * R / radii[0], rtol=1e-12, atol=1e-16)
    # small-slope limit: a(δ) − a ≈ R·Δθ
    g = geometry(arc(0.1))
    a, _ = g.spans(-1e-4)
    assert float(a) - NORMAL.a == pytest.approx(0.1 * -1e-4 * g.slope_gains[0], rel=1e-6)


def test_stiffer_when_loaded_length_shrinks():
    g = geometry(arc(0.1), rho=1.2)
    d = np.linspace(0.0, -0.12, 25)
    s = g.stiffness_ratio(d)
    assert s[0] == pytest.approx(1.0)
    assert np.all(np.diff(s) > 0)


@pytest.mark.parametrize("seat,c", [("pinned", 0.0), ("clamped", 0.05)])
def test_symmetric_layout_mirrors(seat, c):
    g = geometry(arc(0.06), layout=Layout(0.5, 0.5), rho=1.4, seat=seat, c=c)
    d = np.linspace(0.02, -0.1, 13)
    st = g.state(d)
    np.testing.assert_allclose(st.a, st.b, rtol=1e-14)
    np.testing.assert_allclose(st.front_contact[0], -st.rear_contact[0], rtol=1e-14)
    np.testing.assert_allclose(st.front_contact[1], st.rear_contact[1], rtol=1e-14)
    np.testing.assert_allclose(st.front_normal[0], -st.rear_normal[0], rtol=1e-14)
    f = g.hanger_forces(d, -5000.0)
    np.testing.assert_allclose(f["N_front"], f["N_rear"], rtol=1e-12)
    np.testing.assert_allclose(f["seat_x"], 0.0, atol=1e-9)


# --- hanger forces -------------------------------------------------------------------------------


def test_flat_hanger_forces_are_the_lever_rule():
    g = geometry(FLAT)
    f = g.hanger_forces(np.array([-0.05, -0.1]), np.array([-4000.0, -8000.0]))
    L = NORMAL.loaded_length
    np.testing.assert_allclose(f["front"][1], [4000 * NORMAL.b / L, 8000 * NORMAL.b / L], rtol=1e-12)
    np.testing.assert_allclose(f["rear"][1], [4000 * NORMAL.a / L, 8000 * NORMAL.a / L], rtol=1e-12)
    np.testing.assert_allclose(f["front"][0], 0.0, atol=0)


def test_clamped_seat_shares_by_cantilever_stiffness():
    g = geometry(FLAT, seat="clamped", c=0.05)
    f = g.hanger_forces(-0.05, -4000.0)
    lf, lr = NORMAL.a - 0.05, NORMAL.b - 0.05
    assert float(f["front"][1] / f["rear"][1]) == pytest.approx((lr / lf) ** 3)
    assert float(f["front"][1] + f["rear"][1]) == pytest.approx(4000.0)


def test_measured_vertical_share_replaces_the_cantilever_ratio_on_arcs_too():
    beam = HangerGeometry(Hangers(NORMAL, arc(0.04), arc(0.04), source="test"), 1.5, "clamped", 0.05)
    measured = dataclasses.replace(beam, vertical_share=0.41)
    delta = np.linspace(-0.08, -0.01, 7)
    F = -5.0e5 * np.abs(delta)
    f = measured.hanger_forces(delta, F)
    np.testing.assert_allclose(f["front"][1], 0.41 * -F, rtol=1e-12)
    np.testing.assert_allclose(f["front"][1] + f["rear"][1], -F, rtol=1e-12)
    kf, kr = (NORMAL.a - 0.05) ** -3, (NORMAL.b - 0.05) ** -3
    assert beam.front_share == pytest.approx(kf / (kf + kr))
    # the spans and contact points are the beam's: only the split changes
    np.testing.assert_array_equal(measured.state(delta).L, beam.state(delta).L)


@pytest.mark.parametrize(
    "seat,share,msg",
    [
        ("clamped", 1.0, r"vertical_share must lie in \(0, 1\)"),
        ("clamped", -0.2, r"vertical_share must lie in \(0, 1\)"),
        ("pinned", 0.4, "needs a clamped seat"),
    ],
)
def test_bad_vertical_shares_are_refused(seat, share, msg):
    with pytest.raises(ExleafError, match=msg):
        HangerGeometry(Hangers(NORMAL, FLAT, FLAT, source="test"), None, seat, 0.05 if seat == "clamped" else 0.0, vertical_share=share)


def test_vertical_share_fit_recovers_the_share_of_a_split_record_with_friction():
    beam = HangerGeometry(Hangers(NORMAL, arc(0.04), arc(0.04), source="test"), 1.5, "clamped", 0.05)
    delta = -0.04 + 0.03 * np.sin(np.linspace(0.0, 12.0, 400))
    F = -7.0e5 * np.abs(delta) - 1.0e3
    hf = chassis_attachment_forces(dataclasses.replace(beam, vertical_share=0.417), delta, F, friction=0.1)
    share, misfit = fit_vertical_share(F, hf["front_vertical"], hf["rear_vertical"])
    assert share == pytest.approx(0.417, abs=1e-12)
    assert misfit < 1e-12
    with pytest.raises(ExleafError, match="one length"):
        fit_vertical_share(F, hf["front_vertical"][:-1], hf["rear_vertical"])


def test_beam_block_takes_a_vertical_share_number_or_file(tmp_path):
    hangers = Hangers(NORMAL, arc(0.04), arc(0.04), source="test")
    beam = {"camber_radius": 1.5, "seat": "clamped", "clamp_half_length": 0.05}
    (tmp_path / "split.json").write_text(json.dumps({"vertical_share": 0.43, "source": "test"}))
    assert geometry_from_dict(dict(beam, vertical_share=0.41), hangers, tmp_path).front_share == 0.41
    assert geometry_from_dict(dict(beam, vertical_share="split.json"), hangers, tmp_path).front_share == 0.43
    (tmp_path / "bad.json").write_text(json.dumps({"source": "test"}))
    with pytest.raises(ExleafError, match="no 'vertical_share'"):
        geometry_from_dict(dict(beam, vertical_share="bad.json"), hangers, tmp_path)


def test_arc_hanger_forces_balance_the_seat_force():
    g = geometry(arc(0.1), rear=arc(0.05), rho=1.2)
    d = np.linspace(-0.01, -0.16, 16)
    F = 9.0e4 * d
    f = g.hanger_forces(d, F)
    st = g.state(d)
    np.testing.assert_allclose(f["front"][1] + f["rear"][1] + F, 0.0, atol=1e-9)
    np.testing.assert_allclose(f["front"][0] + f["rear"][0] + f["seat_x"], 0.0, atol=1e-9)
    moment = (
        st.front_contact[0] * f["front"][1]
        - (st.front_contact[1] - d) * f["front"][0]
        + st.rear_contact[0] * f["rear"][1]
        - (st.rear_contact[1] - d) * f["rear"][0]
    )
    np.testing.assert_allclose(moment, 0.0, atol=1e-9)
    assert np.all(f["N_front"] > 0) and np.all(f["N_rear"] > 0)
    # ends that still rise towards the seat are pushed outward, sagging ends inward
    np.testing.assert_array_equal(np.sign(f["front"][0]), np.sign(st.theta_front))
    np.testing.assert_array_equal(np.sign(f["rear"][0]), -np.sign(st.theta_rear))
    assert st.theta_front[0] > 0 > st.theta_front[-1]


# --- Eq. 3.8 on arrays ----------------------------------------------------------------------------


def test_vectorised_ratio_is_eq_3_8():
    ref = TABLE_3_4["normal"]
    for lay in TABLE_3_4.values():
        assert float(stiffness_ratio(lay.a, lay.b, ref)) == pytest.approx(stiffness_ratio_scalar(lay.a, lay.b, ref), rel=1e-13)
    # the seed's worked example: (2, 1) -> (4, 2) takes k from -2.25 EI to -0.28125 EI
    assert float(stiffness_ratio(4.0, 2.0, Layout(2.0, 1.0))) == pytest.approx(0.28125 / 2.25)


# --- data files and validation ---------------------------------------------------------------------


def test_data_files_load_with_sources():
    files = sorted(p for p in DATA.glob("*.json") if not p.stem.startswith("eye_shackle"))
    assert {"flat_normal", "knife_normal", "arc_R50_normal", "arc_R100_normal", "arc_R200_normal"} <= {p.stem for p in files}
    for p in files:
        h = load_hangers(p)
        assert h.source.strip()
        assert h.name == p.stem
        assert h.layout == NORMAL
        assert load_hangers(p) == hangers_from_dict(h.to_dict(), name=p.stem)
    assert load_hangers(DATA / "arc_R50_normal.json").front == arc(0.05)
    assert load_hangers(DATA / "arc_R100_normal.json").label == "R=100"
    assert load_geometry(DATA / "flat_normal.json", 1.2).camber_radius == 1.2


@pytest.mark.parametrize(
    "bad,msg",
    [
        ({"kind": "arc"}, "needs a radius"),
        ({"kind": "arc", "radius": -0.1}, ">= 0"),
        ({"kind": "arc", "radius": "x"}, "number"),
        ({"kind": "flat", "radius": 0.1}, "no radius"),
        ({"kind": "elliptic"}, "unknown hanger profile"),
        ({"kind": "arc", "radius": 0.1, "colour": 1}, "unknown key"),
    ],
)
def test_bad_profiles_are_refused(bad, msg):
    d = {"source": "t", "layout": {"a": 0.5, "b": 0.5}, "hangers": bad}
    with pytest.raises(ExleafError, match=msg):
        hangers_from_dict(d)


def test_bad_files_are_refused(tmp_path):
    good = {"source": "t", "layout": {"a": 0.5, "b": 0.5}, "hangers": {"kind": "flat"}}
    for change, msg in [
        ({"source": ""}, "source"),
        ({"layout": {"a": 0.5}}, "layout"),
        ({"layout": {"a": -0.5, "b": 0.5}}, "positive"),
        ({"extra": 1}, "unknown key"),
        ({"front": {"kind": "flat"}}, "either"),
    ]:
        with pytest.raises(ExleafError, match=msg):
            hangers_from_dict({**good, **change})
    p = tmp_path / "broken.json"
    p.write_text('{"source": ')
    with pytest.raises(ExleafError, match="broken JSON"):
        load_hangers(p)
    with pytest.raises(ExleafError, match="not found"):
        load_hangers(tmp_path / "missing.json")
    with pytest.raises(ExleafError, match="shallow-arch"):
        geometry(FLAT, rho=0.6)
    with pytest.raises(ExleafError, match="finite"):
        geometry(FLAT, rho=float("nan"))
    with pytest.raises(ExleafError, match="seat must be"):
        geometry(FLAT, seat="welded")
    with pytest.raises(ExleafError, match="clamp"):
        geometry(FLAT, c=0.05)
    with pytest.raises(ExleafError, match="clamp_half_length"):
        geometry(FLAT, seat="clamped", c=0.6)


def test_modules_do_not_import_exudyn():
    code = "import sys, exleaf.geometry.hanger, exleaf.laws.epls_variable; sys.exit(1 if 'exudyn' in sys.modules else 0)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_json_round_trip_is_plain_json():
    h = load_hangers(DATA / "arc_R100_normal.json")
    assert json.loads(json.dumps(h.to_dict()))["front"] == {"kind": "arc", "radius": 0.1}


# --- varying bending stiffness ----------------------------------------------------------------------


@pytest.mark.parametrize("seat,c", [("pinned", 0.0), ("clamped", 0.05), ("clamped", 0.0)])
def test_numerical_beam_with_uniform_EI_reproduces_the_closed_forms(seat, c):
    closed = geometry(FLAT, rho=1.5, seat=seat, c=c)
    numeric = HangerGeometry(closed.hangers, 1.5, seat, c, bending_stiffness=lambda s: 3.0e4 + 0 * s)
    assert numeric.slope_gains == pytest.approx(closed.slope_gains, rel=1e-6)
    assert numeric._deflection_areas() == pytest.approx(closed._deflection_areas(), rel=1e-6)
    d = np.linspace(0, -0.08, 9)
    np.testing.assert_allclose(numeric.spans(d), closed.spans(d), rtol=1e-7)


def test_stiffer_centre_turns_the_ends_faster():
    """A beam of uniform strength (EI ∝ distance from the tip) turns its tip by 2Δ/l, not 1.5Δ/l."""
    span, c = 0.5, 0.0
    g = HangerGeometry(Hangers(Layout(span, span), FLAT, FLAT, source="t"), None, "clamped", c, bending_stiffness=lambda s: 1.0e4 * (span - s) + 1e-9)
    assert g.slope_gains[0] == pytest.approx(2.0 / span, rel=1e-3)
    with pytest.raises(ExleafError, match="positive"):
        HangerGeometry(g.hangers, None, "clamped", 0.0, bending_stiffness=lambda s: -1.0 + 0 * s)


def test_layered_stack_and_spring_geometry():
    from types import SimpleNamespace as NS

    from exleaf.geometry.beam import layered_bending_stiffness
    from exleaf.geometry.hanger_files import geometry_for_spring

    def leaf(half_length, t=0.01):
        return NS(half_length=half_length, width=0.08, thickness_at=lambda s, t=t: t)

    E = 2.0e11
    one = E * 0.08 * 0.01**3 / 12.0
    EI = layered_bending_stiffness([leaf(0.6), leaf(0.6), leaf(0.4), leaf(0.2)], E)
    np.testing.assert_allclose(EI(np.array([0.1, 0.3, 0.5, -0.5])), [4 * one, 3 * one, 2 * one, 2 * one])
    spring = NS(camber_radius=1.5, clamp=NS(half_length=0.05), material=NS(E=E), leaves=[leaf(0.6), leaf(0.6), leaf(0.4), leaf(0.2)])
    hangers = load_hangers(DATA / "arc_R100_normal.json")
    design = geometry_for_spring(spring, hangers, "design")
    stack = geometry_for_spring(spring, hangers)
    assert design.seat == "pinned" and design.bending_stiffness is None
    assert stack.seat == "clamped" and stack.clamp_half_length == 0.05
    uniform_clamped = geometry(arc(0.1), rho=1.5, seat="clamped", c=0.05)
    # a stack stiffer near the seat turns its ends faster than a uniform beam
    assert all(s > u for s, u in zip(stack.slope_gains, uniform_clamped.slope_gains))
    with pytest.raises(ExleafError, match="beam"):
        geometry_for_spring(spring, hangers, "exact")


def test_tip_coupled_leaves():
    from types import SimpleNamespace as NS

    from exleaf.geometry.beam import beam_gains, tip_coupled_response
    from exleaf.geometry.hanger_files import geometry_for_spring

    def leaf(half_length, t=0.01, contact="full"):
        return NS(half_length=half_length, width=0.08, thickness_at=lambda s, t=t: t, contact=contact)

    E, c, span = 2.0e11, 0.05, 0.5
    # one leaf: the clamped cantilever of the numerical beam
    g1, a1 = tip_coupled_response([leaf(0.6)], E, span, c)
    (gf, _), (af, _) = beam_gains(span, span, "clamped", c, lambda s: E * 0.08 * 0.01**3 / 12 + 0 * s)
    assert (g1, a1) == pytest.approx((gf, af), rel=1e-5)
    # identical leaves whose tips sit on the hanger share the load: a plain tip-loaded cantilever
    g2, a2 = tip_coupled_response([leaf(span), leaf(span), leaf(span)], E, span, c)
    assert (g2, a2) == pytest.approx((1.5 / (span - c), c + 5 * (span - c) / 8), rel=1e-5)
    # a shorter leaf stiffens the main leaf only inboard of its tip: the end turns faster
    g3, _ = tip_coupled_response([leaf(0.6), leaf(0.3)], E, span, c)
    assert g3 > 1.5 / (span - c)
    spring = NS(camber_radius=1.5, clamp=NS(half_length=c), material=NS(E=E), leaves=[leaf(0.6), leaf(0.55, contact="tip"), leaf(0.5, contact="tip")])
    hangers = load_hangers(DATA / "arc_R100_normal.json")
    geo = geometry_for_spring(spring, hangers)
    assert geo.response is not None and geo.bending_stiffness is None
    assert geo.slope_gains[0] == pytest.approx(tip_coupled_response(spring.leaves, E, NORMAL.a, c)[0])
    assert geometry_for_spring(spring, hangers, "layered").bending_stiffness is not None
    mixed = NS(**{**vars(spring), "leaves": [leaf(0.6), leaf(0.5), leaf(0.4, contact="tip")]})
    with pytest.raises(ExleafError, match="mixing"):
        geometry_for_spring(mixed, hangers)
    with pytest.raises(ExleafError, match="response"):
        HangerGeometry(hangers, 1.5, "clamped", c, response=((1.0,), (2.0,)))
