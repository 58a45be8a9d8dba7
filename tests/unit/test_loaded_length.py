"""Eq. 3.6 and Eq. 3.8: the seed's worked example and Table 3.4."""

import pytest

from exleaf.geometry.loaded_length import beam_stiffness, scale_stiffness
from exleaf.params import TABLE_3_4, EPLSParams, Layout


def test_worked_example_eq_3_6():
    # seed §4.1: layout 1 (a, b = 2, 1) gives -2.25 EI, layout 2 (4, 2) gives -0.28 EI
    assert beam_stiffness(2, 1, 1.0) == pytest.approx(-2.25)
    assert beam_stiffness(4, 2, 1.0) == pytest.approx(-0.28, abs=0.005)
    assert beam_stiffness(4, 2, 1.0) == pytest.approx(-36 / 128)


def test_worked_example_eq_3_8_matches_eq_3_6():
    k2 = scale_stiffness(-2.25, Layout(2, 1), Layout(4, 2))
    assert k2 == pytest.approx(beam_stiffness(4, 2, 1.0), rel=1e-12)
    assert round(k2, 2) == -0.28


@pytest.mark.parametrize("name", ["min", "pos3", "pos5"])
def test_table_3_4_layouts_eq_3_8_equals_eq_3_6(name):
    ref, lay = TABLE_3_4["normal"], TABLE_3_4[name]
    EI = 7.3e4  # any bending stiffness: Eq. 3.8 must not need it
    k_ref = beam_stiffness(ref.a, ref.b, EI)
    assert scale_stiffness(k_ref, ref, lay) == pytest.approx(beam_stiffness(lay.a, lay.b, EI), rel=1e-12)


def test_table_3_4_loaded_lengths_and_stiffness_order():
    mm = {n: round(l.loaded_length * 1000) for n, l in TABLE_3_4.items()}
    # as printed, except Pos3: the table gives L = 908 mm but a + b = 490 + 458 = 948 mm
    assert mm == {"normal": 988, "min": 828, "pos3": 948, "pos5": 1048}
    ks = {n: scale_stiffness(1.0, TABLE_3_4["normal"], l) for n, l in TABLE_3_4.items()}
    # seed §4.2.1: the stiffness decreases from Lay 1 (min) to Lay 3 (pos5) as L grows
    assert ks["min"] > ks["pos3"] > ks["normal"] == 1.0 > ks["pos5"]
    # k ∝ L / (a b)^2
    l = TABLE_3_4["min"]
    n = TABLE_3_4["normal"]
    assert ks["min"] == pytest.approx((l.loaded_length / n.loaded_length) * (n.a * n.b) ** 2 / (l.a * l.b) ** 2)


def test_all_three_stiffnesses_carried_and_round_trip():
    p = EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.88)
    q = p.with_layout(TABLE_3_4["min"])
    s = scale_stiffness(1.0, TABLE_3_4["normal"], TABLE_3_4["min"])
    assert (q.k, q.k_L, q.k_UL) == pytest.approx((p.k * s, p.k_L * s, p.k_UL * s))
    assert q.yield_fraction == p.yield_fraction and q.layout == TABLE_3_4["min"]
    back = q.with_layout(TABLE_3_4["normal"])
    assert (back.k, back.k_L, back.k_UL) == pytest.approx((p.k, p.k_L, p.k_UL), rel=1e-12)


def test_clamped_stack_stiffness_of_a_uniform_beam_is_two_cantilevers():
    import numpy as np

    from exleaf.errors import ExleafError
    from exleaf.geometry.loaded_length import clamped_stack_stiffness, scale_stiffness_clamped_stack

    EI = 7.3e4

    def uniform(s):
        return np.full_like(np.asarray(s, dtype=float), EI)

    a, b, c = 0.51, 0.478, 0.05
    assert clamped_stack_stiffness(a, b, uniform, c) == pytest.approx(3 * EI / (a - c) ** 3 + 3 * EI / (b - c) ** 3, rel=1e-6)
    # symmetric and unclamped, it is Eq. 3.6's pinned-seat beam (6 EI / a³), and scales as Eq. 3.8
    assert clamped_stack_stiffness(0.5, 0.5, uniform, 0.0) == pytest.approx(-beam_stiffness(0.5, 0.5, EI), rel=1e-6)
    assert scale_stiffness_clamped_stack(1.0, Layout(0.5, 0.5), Layout(0.4, 0.4), uniform, 0.0) == pytest.approx(
        scale_stiffness(1.0, Layout(0.5, 0.5), Layout(0.4, 0.4)), rel=1e-6
    )
    with pytest.raises(ExleafError):
        clamped_stack_stiffness(a, b, uniform, 0.5)
