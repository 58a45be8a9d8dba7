"""EPLS laws: the seed's tables, rate independence, envelopes, energy, limits, edge cases."""

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exleaf.analysis.metrics import loop_area, work
from exleaf.analysis.signals import piecewise_linear
from exleaf.laws import EPLS
from exleaf.params import EPLSParams


def envelopes(params, x):
    """The two layered-beam lines at x as (lower, upper) force, N."""
    x = np.asarray(x)
    a, b = params.k_L * x, params.k_UL * x
    return np.minimum(a, b), np.maximum(a, b)


BOTH = ("elastic-linear", "elastic-nonlinear")


def law_of(model, k=2.6e6, k_L=1.0e6, k_UL=0.8e6, fy=0.88):
    return EPLS(EPLSParams(model, k=k, k_L=k_L, k_UL=k_UL, yield_fraction=fy if model == "elastic-nonlinear" else None))


# k/k_L from 1.5: nearer 1 the small elastic-nonlinear cycles take ~1000 cycles to shake down
stiffness = st.tuples(st.floats(0.2e6, 2e6), st.floats(0.3, 1.0), st.floats(1.5, 5.0)).map(
    lambda t: (t[0] * t[2], t[0], t[0] * t[1])
)  # (k, k_L, k_UL)
paths = st.lists(st.floats(-0.15, -0.001), min_size=2, max_size=8)


@pytest.mark.parametrize("model", BOTH)
def test_first_loading_follows_loading_envelope(model):
    law = law_of(model)
    x = np.linspace(0.0, -0.1, 101)
    np.testing.assert_allclose(law.simulate(x), 1.0e6 * x, rtol=0, atol=1e-9)


def test_table_3_1_elastic_linear_turning_point():
    # Table 3.1: after the turning point the solid beam (k) holds until F_y,elastin on k_UL x
    law = law_of("elastic-linear")
    x = np.concatenate([np.linspace(0, -0.1, 11), np.linspace(-0.1, -0.02, 81)])
    F = law.simulate(x)
    unload_x = x[11:]
    solid = -1.0e5 + 2.6e6 * (unload_x + 0.1)
    expected = np.minimum(solid, 0.8e6 * unload_x)
    np.testing.assert_allclose(F[11:], expected, atol=1e-6)
    # the elastic-linear frictional yield force: solid line meets k_UL x at x = x_tp (k - k_L)/(k - k_UL)
    x_meet = -0.1 * (2.6e6 - 1.0e6) / (2.6e6 - 0.8e6)
    assert law.branch(x_meet, -0.1, -1.0e5, 1.0)[0] == pytest.approx(0.8e6 * x_meet, rel=1e-12)


def test_table_3_3_nonlinear_regimes(multileaf_nonlinear):
    """Unloading from TP: solid until f_y·TP, transition, then the k_UL envelope (Table 3.3)."""
    p = multileaf_nonlinear
    law = EPLS(p)
    x_tp, F_tp = -0.1, -1.0e5
    F_y = p.yield_fraction * F_tp
    x_y = x_tp + (F_y - F_tp) / p.k
    xs = np.linspace(x_tp, -0.02, 4001)
    F = law.branch(xs, x_tp, F_tp, 1.0)
    solid = xs <= x_y
    np.testing.assert_allclose(F[solid], F_tp + p.k * (xs[solid] - x_tp), atol=1e-6)
    gap = p.k_UL * x_y - F_y
    w = 2 * gap / (p.k - p.k_UL)
    layered = xs >= x_y + w
    np.testing.assert_allclose(F[layered], p.k_UL * xs[layered], atol=1e-6)
    trans = ~solid & ~layered
    assert trans.sum() > 100
    # in the transition the stiffness falls monotonically from k to k_UL
    slope = np.gradient(F[trans], xs[trans])
    assert np.all(np.diff(slope) <= 1e-3 * p.k)
    assert slope[0] == pytest.approx(p.k, abs=5e-3 * p.k)
    assert slope[-1] == pytest.approx(p.k_UL, abs=5e-3 * p.k)


def test_transition_is_c1_continuous(multileaf_nonlinear):
    p = multileaf_nonlinear
    law = EPLS(p)
    x_tp, F_tp = -0.1, -1.0e5
    F_y = p.yield_fraction * F_tp
    x_y = x_tp + (F_y - F_tp) / p.k
    w = 2 * (p.k_UL * x_y - F_y) / (p.k - p.k_UL)
    h = 1e-7
    for xk in (x_y, x_y + w):
        f = law.branch(np.array([xk - h, xk, xk + h]), x_tp, F_tp, 1.0)
        left, right = (f[1] - f[0]) / h, (f[2] - f[1]) / h
        assert abs(f[2] - f[0]) < 3 * h * p.k  # no jump
        assert left == pytest.approx(right, rel=1e-3)  # no kink


@pytest.mark.parametrize("model", BOTH)
@settings(max_examples=40, deadline=None)
@given(stiff=stiffness, pts=paths, fy=st.floats(0.5, 0.98))
def test_rate_independence_4x_finer(model, stiff, pts, fy):
    k, k_L, k_UL = stiff
    law = law_of(model, k, k_L, k_UL, fy)
    pts = [0.0] + pts
    coarse = piecewise_linear(pts, fs=10.0, rate=0.01)
    # same path, same turning points, four times the samples
    fine_x = np.concatenate(
        [[coarse.displacement[0]]] + [np.linspace(a, b, 5)[1:] for a, b in zip(coarse.displacement[:-1], coarse.displacement[1:])]
    )
    F_coarse = law.simulate(coarse.displacement)
    F_fine = law.simulate(fine_x)
    scale = max(np.max(np.abs(F_coarse)), 1.0)
    assert np.max(np.abs(F_fine[::4] - F_coarse)) <= 1e-9 * scale


@pytest.mark.parametrize("model", BOTH)
@settings(max_examples=60, deadline=None)
@given(stiff=stiffness, x=st.lists(st.floats(-0.2, 0.05), min_size=2, max_size=60), fy=st.floats(0.05, 0.99))
def test_force_between_envelopes(model, stiff, x, fy):
    k, k_L, k_UL = stiff
    p = EPLSParams(model, k=k, k_L=k_L, k_UL=k_UL, yield_fraction=fy if model == "elastic-nonlinear" else None)
    F = EPLS(p).simulate(np.array(x))
    lo, hi = envelopes(p, x)
    tol = 1e-9 * (1 + np.abs(F))
    assert np.all(F >= lo - tol) and np.all(F <= hi + tol)


def test_elastic_linear_loop_area_is_analytic(multileaf_linear):
    """Steady cycle x1 <-> x2: ∮F dx equals the area of the exact polygon of Table 3.1."""
    p = multileaf_linear
    k, kL, kUL = p.k, p.k_L, p.k_UL
    x1, x2 = -0.1, -0.03
    x_m = x1 * (k - kL) / (k - kUL)  # unloading solid line meets k_UL x
    x_n = x2 * (k - kUL) / (k - kL)  # loading solid line meets k_L x
    cycle = np.concatenate([np.linspace(x1, x_m, 50), np.linspace(x_m, x2, 50)[1:], np.linspace(x2, x_n, 50)[1:], np.linspace(x_n, x1, 50)[1:]])
    x = np.concatenate([np.linspace(0, x1, 30), cycle[1:], cycle[1:]])
    F = EPLS(p).simulate(x)
    second = slice(len(x) - len(cycle), len(x))
    polygon = [(x1, kL * x1), (x_m, kUL * x_m), (x2, kUL * x2), (x_n, kL * x_n)]
    px, pf = np.array(polygon).T
    area = abs(loop_area(px, pf))
    assert work(x[second], F[second]) == pytest.approx(area, rel=1e-9)
    assert area > 0


@pytest.mark.slow
@pytest.mark.parametrize("model", BOTH)
@settings(max_examples=25, deadline=None)
@given(stiff=stiffness, x1=st.floats(-0.15, -0.05), frac=st.floats(0.05, 0.9), fy=st.floats(0.3, 0.98))
def test_closed_cycle_energy_equals_loop_area_and_is_positive(model, stiff, x1, frac, fy):
    """Cycles x1 <-> x2 settle to a closed loop (small elastic-nonlinear cycles shake down, over
    thousands of cycles when they are small: the seed's compounding); on it ∮F dx equals the
    enclosed area and is >= 0."""
    k, k_L, k_UL = stiff
    law = law_of(model, k, k_L, k_UL, fy)
    x2 = x1 * (1 - frac)
    cycle = np.concatenate([np.linspace(x1, x2, 60), np.linspace(x2, x1, 60)[1:]])
    # elastic-linear closes its loop on the first reversal; elastic-nonlinear may take thousands:
    # longer runs only while the last cycle has not closed to round-off (up to 30 000 cycles)
    n = len(cycle)
    for cycles in (3,) if model == "elastic-linear" else (30, 300, 3000, 30000):
        x = np.concatenate([np.linspace(0, x1, 100)] + [cycle[1:]] * cycles)
        F = law.simulate(x)
        xc, Fc = x[-n:], F[-n:]
        if abs(Fc[-1] - Fc[0]) <= 1e-9 * abs(Fc[0]):
            break
    assert Fc[-1] == pytest.approx(Fc[0], rel=1e-5)  # the cycle has closed
    e = work(xc, Fc)
    assert e >= -1e-9 * abs(Fc).max() * abs(x1)
    # shoelace area of the traversed polygon, clockwise in (x, F) for dissipation
    assert e == pytest.approx(-loop_area(xc[:-1], Fc[:-1]), rel=1e-4, abs=1e-6)


def test_elastic_linear_is_the_small_yield_fraction_limit():
    x = np.concatenate(
        [
            np.linspace(0, -0.1, 50),
            np.linspace(-0.1, -0.02, 200),
            np.linspace(-0.02, -0.09, 200),
            np.linspace(-0.09, -0.05, 100),
            np.linspace(-0.05, -0.1, 100),
        ]
    )
    F_lin = law_of("elastic-linear").simulate(x)
    diffs = [np.max(np.abs(law_of("elastic-nonlinear", fy=fy).simulate(x) - F_lin)) for fy in (0.95, 0.9, 0.85, 0.8, 0.75, 0.7, 0.6, 0.4, 0.1, 1e-3)]
    assert diffs[0] > 1e3  # a real transition at f_y = 0.95
    assert all(b <= a + 1e-9 for a, b in zip(diffs, diffs[1:]))  # shrinks as f_y falls
    assert diffs[-1] == 0.0  # and vanishes exactly


def test_minor_loop_inside_band_nonlinear(multileaf_nonlinear):
    """A turning point inside the band: solid line from the TP itself, yield at F_tp / f_y."""
    p = multileaf_nonlinear
    law = EPLS(p)
    x = np.concatenate(
        [np.linspace(0, -0.1, 101), np.linspace(-0.1, -0.096, 9)[1:], np.linspace(-0.096, -0.09, 61)[1:], np.linspace(-0.09, -0.12, 601)[1:]]
    )
    F = law.simulate(x)
    # the first 4 mm of unloading stay on the solid line through the turning point (yield at -88 kN)
    np.testing.assert_allclose(F[100:109], -1.0e5 + p.k * (x[100:109] + 0.1), atol=1e-6)
    i_tp = 100 + 8 + 60
    assert x[i_tp] == pytest.approx(-0.09)
    lo, hi = envelopes(p, x[i_tp])
    assert lo < F[i_tp] < hi  # interior turning point, reached inside the transition
    F_y = F[i_tp] / p.yield_fraction
    on_solid = F[i_tp:] >= F_y
    assert on_solid.sum() > 10
    np.testing.assert_allclose(F[i_tp:][on_solid], F[i_tp] + p.k * (x[i_tp:][on_solid] - x[i_tp]), atol=1e-6)
    assert F[-1] == pytest.approx(p.k_L * -0.12, rel=1e-12)  # back on the loading envelope


def test_yield_beyond_meeting_point_acts_elastic_linear():
    """If the solid line meets the envelope before F_y, the branch is elastic-linear."""
    lin, non = law_of("elastic-linear"), law_of("elastic-nonlinear", fy=0.5)
    x_tp, F_tp = -0.1, -1.0e5
    xs = np.linspace(-0.1, -0.02, 500)
    np.testing.assert_array_equal(non.branch(xs, x_tp, F_tp, 1.0), lin.branch(xs, x_tp, F_tp, 1.0))


@pytest.mark.parametrize("model", BOTH)
def test_force_is_pure_and_matches_simulate(model):
    law = law_of(model)
    x = np.concatenate([np.linspace(0, -0.1, 60), np.linspace(-0.1, -0.03, 60), np.linspace(-0.03, -0.08, 60)])
    state = law.initial_state(x[0])
    out = []
    for xi in x:
        before = state.copy()
        F, new = law.force(xi, state)
        np.testing.assert_array_equal(state, before)  # not modified in place
        out.append(F)
        state = new
    np.testing.assert_allclose(out, law.simulate(x), rtol=0, atol=1e-9)
    assert len(state) == law.state_size


def test_laws_do_not_import_exudyn():
    code = (
        "import sys, exleaf.laws, exleaf.laws.epls, exleaf.laws.fancher, exleaf.fit.identify; "
        "assert not any(m.startswith('exudyn') for m in sys.modules), 'exudyn imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_doctests():
    import doctest

    import exleaf.geometry.loaded_length
    import exleaf.laws.epls
    import exleaf.laws.linear

    for mod in (exleaf.laws.epls, exleaf.laws.linear, exleaf.geometry.loaded_length):
        result = doctest.testmod(mod)
        assert result.failed == 0 and result.attempted > 0, mod.__name__
