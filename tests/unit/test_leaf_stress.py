"""Leaf stress from the seat force (exleaf.geometry.leaf_stress): beam theory, S-N damage, redesign."""

import math

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.geometry import leaf_stress as ls
from exleaf.geometry.layout import Layout
from exleaf.geometry.stack import load_spring, spring_from_dict


def _uniform(n=4, w=0.08, t=0.01, c=0.05):
    leaves = [{"half_length": 0.6 - 0.1 * i, "width": w, "thickness": t} for i in range(n)]
    return spring_from_dict({"name": "u", "camber_radius": 1.5, "clamp": {"half_length": c}, "leaves": leaves})


def test_clamp_edge_stress_of_equal_leaves_is_the_textbook_6M_over_n_w_t2():
    n, w, t, c = 4, 0.08, 0.01, 0.05
    lay = Layout(0.5, 0.45)
    f = ls.stress_factors(_uniform(n, w, t, c), lay)
    L = lay.a + lay.b
    M_front = (lay.b / L) * (lay.a - c)  # moment at the front clamp edge per newton of seat force
    assert f["clamp"] == pytest.approx(6 * M_front / (n * w * t**2), rel=1e-9)
    # the graduated leaves end where the moment is small: the clamp edge is the peak
    assert f["peak"] == pytest.approx(f["clamp"]) and f["peak_s"] == pytest.approx(c)


def test_a_single_short_leaf_stack_peaks_beyond_the_short_leaves():
    # two leaves; the second ends at 0.15 m: beyond it the main leaf carries the whole moment alone
    spec = spring_from_dict(
        {
            "name": "s",
            "camber_radius": 1.5,
            "clamp": {"half_length": 0.05},
            "leaves": [{"half_length": 0.6, "width": 0.08, "thickness": 0.01}, {"half_length": 0.15, "width": 0.08, "thickness": 0.01}],
        }
    )
    f = ls.stress_factors(spec, Layout(0.5, 0.5))
    assert f["peak"] > f["clamp"] and 0.15 <= f["peak_s"] <= 0.16
    # just past the short leaf: the moment (0.5 * 0.35) on one leaf
    assert f["peak"] == pytest.approx(6 * 0.5 * (0.5 - f["peak_s"]) / (0.08 * 0.01**2), rel=1e-9)


def test_shipped_springs_are_rated_and_a_hanger_inside_the_clamp_is_refused():
    for name in ("multileaf", "parabolic"):
        f = ls.stress_factors(load_spring(name), Layout(0.51, 0.478))
        assert 1e4 < f["clamp"] <= f["peak"] < 1e5  # Pa per N: 10-100 MPa per kN
    with pytest.raises(ExleafError, match="inside the clamp"):
        ls.stress_factors(_uniform(c=0.05), Layout(0.04, 0.5))


def test_damage_of_constant_cycles_is_their_count_over_the_basquin_life():
    line = ls.SPRING_STEEL
    t = np.linspace(0.0, 100.0, 20001)
    mean, amp = 500e6, 200e6
    stress = mean + amp * np.sin(2 * np.pi * t)
    N = 0.5 * (amp / (line.sigma_f - mean)) ** (1 / line.b)  # Basquin with Morrow's mean
    assert ls.fatigue_damage(stress, line) == pytest.approx(100 / N, rel=0.02)
    summary = ls.stress_summary(stress, 100.0, static=mean)
    assert summary["max"] == pytest.approx(mean + amp, rel=1e-6) and summary["warnings"] == []
    assert summary["life_h"] == pytest.approx(100.0 / summary["damage"] / 3600)
    assert len(ls.stress_summary(stress + 500e6, 100.0, static=mean + 500e6)["warnings"]) == 2
    with pytest.raises(ExleafError, match="Basquin"):
        ls.BasquinLine(1e9, 0.1)


def test_redesign_meets_the_limits_at_the_same_rate():
    spring = load_spring("multileaf")
    p = ls.redesign(spring, static=900e6, peak=1300e6)
    t0, n, w = spring.leaves[0].thickness_at(0.0), len(spring.leaves), spring.leaves[0].width
    assert p["static"] <= ls.STATIC_LIMIT and p["peak"] <= ls.PEAK_LIMIT
    assert p["thickness"] == pytest.approx(t0 * p["ratio"])
    assert p["width"] * n * p["thickness"] ** 3 == pytest.approx(w * n * t0**3)  # same n w t^3
    assert p["leaves"] * w * p["thickness"] ** 3 >= n * w * t0**3 * (1 - 1e-9)
    assert math.isclose(p["thickness"] / 0.5e-3, round(p["thickness"] / 0.5e-3))


def test_the_hangers_split_loads_each_cantilever_with_its_share():
    n, w, t, c = 4, 0.08, 0.01, 0.05
    lay, share = Layout(0.5, 0.45), 0.40
    f = ls.stress_factors(_uniform(n, w, t, c), lay, front_share=share)
    assert f["clamp_front"] == pytest.approx(6 * share * (lay.a - c) / (n * w * t**2), rel=1e-9)
    assert f["clamp_rear"] == pytest.approx(6 * (1 - share) * (lay.b - c) / (n * w * t**2), rel=1e-9)
    assert f["peak_side"] == "rear" and f["clamp"] == f["clamp_rear"]
    pinned = ls.stress_factors(_uniform(n, w, t, c), lay)
    assert pinned["front_share"] == pytest.approx(lay.b / (lay.a + lay.b)) and pinned["peak_side"] == "front"
    with pytest.raises(ExleafError, match="front_share"):
        ls.stress_points(_uniform(), lay, front_share=1.2)


def test_nip_of_full_contact_leaves_stresses_them_by_their_departure_from_the_mean_curvature():
    spring = load_spring("multileaf")
    c, E = spring.clamp.half_length, spring.material.E
    sigma = ls.assembly_stress(spring, [c, 0.999 * spring.leaves[1].half_length])
    nips = np.array([lf.nip for lf in spring.leaves])
    t = np.array([lf.thickness_at(c) for lf in spring.leaves])
    dkappa = np.sum(t**3 * nips) / np.sum(t**3)  # one width, every leaf reaches the clamp edge
    np.testing.assert_allclose(sigma[:, 0], E * t * (nips - dkappa) / 2, rtol=1e-9)
    assert sigma[0, 0] < -50e6 and np.all(sigma[2:, 0] > 0)  # the main leaf against the load, the nipped with it
    # the free spring carries no moment: the leaves' moments cancel wherever they are
    w = np.array([lf.width for lf in spring.leaves])
    assert abs(np.sum(sigma[:, 0] * w * t**2 / 6)) < 1e-6 * np.sum(abs(sigma[:, 0]) * w * t**2 / 6)
    assert np.all(sigma[2:, 1] == 0.0) and sigma[0, 1] == pytest.approx(-sigma[1, 1])


def test_nip_of_two_tip_contact_leaves_is_the_cantilevers_compatibility_force():
    # equal uniform cantilevers from c; the upper (nip nu) wants its tip nu*L^2/2 lower than the main
    # leaf's: compatibility gives Q = 3 EI nu / (4 L) and the stress 3 E nu t / 8 at the clamp edge
    c, t, w, nu = 0.05, 0.01, 0.08, 0.03
    spec = spring_from_dict(
        {
            "name": "p",
            "camber_radius": 1.5,
            "clamp": {"half_length": c},
            "leaves": [
                {"half_length": 0.6, "width": w, "thickness": t},
                {"half_length": 0.45, "width": w, "thickness": t, "nip": nu, "contact": "tip"},
            ],
        }
    )
    sigma = ls.assembly_stress(spec, [c, 0.3, 0.5])
    E = spec.material.E
    assert sigma[0, 0] == pytest.approx(-3 * E * nu * t / 8, rel=2e-3)
    assert sigma[1, 0] == pytest.approx(3 * E * nu * t / 8, rel=2e-3)
    L = 0.45 - c
    assert sigma[1, 1] == pytest.approx(sigma[1, 0] * (0.45 - 0.3) / L, rel=2e-3)  # linear to the tip
    assert sigma[0, 2] == 0.0 and sigma[1, 2] == 0.0


def test_stress_points_add_the_nip_and_a_history_is_read_where_it_peaks():
    spring, lay = load_spring("multileaf"), Layout(0.51, 0.478)
    pts = ls.stress_points(spring, lay, front_share=0.4327)
    W = 26e3
    with_nip, without = pts.at(-W), pts.at(-W, assembly=False)
    g = pts.governing(-W)
    assert pts.describe(g)["side"] == "rear" and pts.describe(g)["leaf"] > 0
    assert with_nip[g] > without.max()
    main = pts.describe(pts.governing(-W, assembly=False))
    assert main == {"side": "rear", "s": spring.clamp.half_length, "leaf": 0}
    F = -W * (1 + 0.3 * np.sin(np.linspace(0, 20, 500)))
    history, p = pts.history(F)
    assert history.max() == pytest.approx(pts.at(F.min()).max())
    np.testing.assert_allclose(history, -F * pts.per_newton[p] + pts.assembly[p])
    front = pts.main_leaf("front")
    assert np.all(np.diff(pts.s[front]) > 0) and np.all(pts.leaf[front] == 0)
