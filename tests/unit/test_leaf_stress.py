"""Leaf stress from the seat force (exleaf.geometry.leaf_stress): beam theory, S-N damage, redesign."""

import math

import numpy as np
import pytest

from exleaf.geometry import leaf_stress as ls
from exleaf.errors import ExleafError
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
    M_front = (lay.b / L) * (lay.a - c)     # moment at the front clamp edge per newton of seat force
    assert f["clamp"] == pytest.approx(6 * M_front / (n * w * t ** 2), rel=1e-9)
    # the graduated leaves end where the moment is small: the clamp edge is the peak
    assert f["peak"] == pytest.approx(f["clamp"]) and f["peak_s"] == pytest.approx(c)


def test_a_single_short_leaf_stack_peaks_beyond_the_short_leaves():
    # two leaves; the second ends at 0.15 m: beyond it the main leaf carries the whole moment alone
    spec = spring_from_dict({"name": "s", "camber_radius": 1.5, "clamp": {"half_length": 0.05},
                             "leaves": [{"half_length": 0.6, "width": 0.08, "thickness": 0.01},
                                        {"half_length": 0.15, "width": 0.08, "thickness": 0.01}]})
    f = ls.stress_factors(spec, Layout(0.5, 0.5))
    assert f["peak"] > f["clamp"] and 0.15 <= f["peak_s"] <= 0.16
    # just past the short leaf: the moment (0.5 * 0.35) on one leaf
    assert f["peak"] == pytest.approx(6 * 0.5 * (0.5 - f["peak_s"]) / (0.08 * 0.01 ** 2), rel=1e-9)


def test_shipped_springs_are_rated_and_a_hanger_inside_the_clamp_is_refused():
    for name in ("multileaf", "parabolic"):
        f = ls.stress_factors(load_spring(name), Layout(0.51, 0.478))
        assert 1e4 < f["clamp"] <= f["peak"] < 1e5           # Pa per N: 10-100 MPa per kN
    with pytest.raises(ExleafError, match="inside the clamp"):
        ls.stress_factors(_uniform(c=0.05), Layout(0.04, 0.5))


def test_damage_of_constant_cycles_is_their_count_over_the_basquin_life():
    line = ls.SPRING_STEEL
    t = np.linspace(0.0, 100.0, 20001)
    mean, amp = 500e6, 200e6
    stress = mean + amp * np.sin(2 * np.pi * t)
    N = 0.5 * (amp / (line.sigma_f - mean)) ** (1 / line.b)          # Basquin with Morrow's mean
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
    assert p["width"] * n * p["thickness"] ** 3 == pytest.approx(w * n * t0 ** 3)   # same n w t^3
    assert p["leaves"] * w * p["thickness"] ** 3 >= n * w * t0 ** 3 * (1 - 1e-9)
    assert math.isclose(p["thickness"] / 0.5e-3, round(p["thickness"] / 0.5e-3))
