"""EPLS with continuous loaded length (exleaf.laws.epls_variable)."""

from __future__ import annotations

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.geometry.hanger import HangerGeometry, HangerProfile, Hangers
from exleaf.geometry.loaded_length import stiffness_ratio as stiffness_ratio_scalar
from exleaf.laws import EPLS
from exleaf.laws.epls_variable import EPLSVariable
from exleaf.params import TABLE_3_4, EPLSParams, Layout

NORMAL = TABLE_3_4["normal"]
PARAMS = {
    "elastic-linear": EPLSParams("elastic-linear", k=2.4e6, k_L=8.0e5, k_UL=6.5e5, layout=NORMAL),
    "elastic-nonlinear": EPLSParams("elastic-nonlinear", k=2.4e6, k_L=8.0e5, k_UL=6.5e5, yield_fraction=0.9, layout=NORMAL),
}
MODELS = tuple(PARAMS)


def geometry(profile, rho=1.5, layout=NORMAL):
    return HangerGeometry(Hangers(layout, profile, profile, source="test"), rho)


ARC = geometry(HangerProfile("arc", 0.1))


def path(n_per_leg=60):
    """Piecewise-linear path with major and minor reversals [m] (every vertex is a sample)."""
    vertices = [0.0, -0.08, -0.05, -0.07, -0.02, -0.06, -0.055, -0.075, -0.01, -0.04]
    legs = [np.linspace(v0, v1, n_per_leg, endpoint=False) for v0, v1 in zip(vertices, vertices[1:])]
    return np.concatenate(legs + [[vertices[-1]]])


@pytest.mark.parametrize("model", MODELS)
def test_fixed_spans_give_plain_epls_exactly(model):
    flat = geometry(HangerProfile("flat"), rho=None)
    x = path()
    F_var = EPLSVariable(PARAMS[model], flat).simulate(x)
    F_plain = EPLS(PARAMS[model]).simulate(x)
    assert np.array_equal(F_var, F_plain)
    knife = geometry(HangerProfile("arc", 0.0))  # knife edges: fixed contact points
    assert np.array_equal(EPLSVariable(PARAMS[model], knife).simulate(x), F_plain)


def test_ratio_is_eq_3_8():
    law = EPLSVariable(PARAMS["elastic-linear"], ARC)
    x = np.linspace(-0.1, 0.0, 11)
    a, b = ARC.spans(x)
    expected = [stiffness_ratio_scalar(ai, bi, NORMAL) for ai, bi in zip(a, b)]
    np.testing.assert_allclose(law.ratio(x), expected, rtol=1e-13)
    assert [law.ratio(float(xi)) for xi in x] == pytest.approx(expected, rel=1e-13)
    assert law.ratio(0.0) == pytest.approx(1.0)
    assert law.ratio(-0.08) > 1.05  # contacts rolled inwards: stiffer


def test_reference_layout_other_than_the_free_spans():
    law = EPLSVariable(PARAMS["elastic-linear"], ARC, layout_ref=TABLE_3_4["min"])
    assert law.ratio(0.0) == pytest.approx(stiffness_ratio_scalar(NORMAL.a, NORMAL.b, TABLE_3_4["min"]))


@pytest.mark.parametrize("model", MODELS)
def test_force_stays_between_the_moving_envelopes(model):
    law = EPLSVariable(PARAMS[model], ARC)
    x = path()
    F = law.simulate(x)
    eL, eUL = law.envelopes(x)
    lo, hi = np.minimum(eL, eUL), np.maximum(eL, eUL)
    assert np.all(F >= lo - 1e-9) and np.all(F <= hi + 1e-9)
    # and the envelopes are not those of fixed length
    assert np.max(np.abs(eL - PARAMS[model].k_L * x)) > 0.05 * np.max(np.abs(eL))


@pytest.mark.parametrize("model", MODELS)
def test_first_loading_follows_s_times_kL_x(model):
    law = EPLSVariable(PARAMS[model], ARC)
    x = np.linspace(0.0, -0.09, 91)
    F = law.simulate(x)
    np.testing.assert_allclose(F, law.ratio(x) * PARAMS[model].k_L * x, rtol=1e-12, atol=1e-9)


def test_solid_branch_moves_with_k_times_delta_s_x():
    p = PARAMS["elastic-linear"]
    law = EPLSVariable(p, ARC)
    x = np.concatenate([np.linspace(0.0, -0.08, 81), np.linspace(-0.0795, -0.076, 8)])
    F = law.simulate(x)
    i_tp = 80
    xi = law.xi(x)
    solid = F[i_tp] + p.k * (xi[i_tp + 1 :] - xi[i_tp])
    np.testing.assert_allclose(F[i_tp + 1 :], solid, rtol=1e-12)
    # the solid line is not the fixed-length one k·Δx
    assert np.max(np.abs(F[i_tp + 1 :] - (F[i_tp] + p.k * (x[i_tp + 1 :] - x[i_tp])))) > 10.0


@pytest.mark.parametrize("model", MODELS)
def test_rate_independent(model):
    law = EPLSVariable(PARAMS[model], ARC)
    coarse = path(40)
    fine = path(160)
    F_coarse = law.simulate(coarse, t=np.arange(coarse.size) * 0.01)
    F_fine = law.simulate(fine, t=np.arange(fine.size) * 0.5)  # 4x the samples, 50x slower
    np.testing.assert_allclose(F_fine[::4], F_coarse, rtol=1e-11, atol=1e-8)


@pytest.mark.parametrize("model", MODELS)
def test_state_interface_equals_simulate(model):
    law = EPLSVariable(PARAMS[model], ARC)
    x = path(15)
    state = law.initial_state(x[0])
    assert state.shape == (law.state_size,)
    out = []
    for xi in x:
        before = state.copy()
        F, state = law.force(xi, state)
        out.append(F)
    np.testing.assert_allclose(out, law.simulate(x), rtol=1e-13, atol=1e-9)
    F1, s1 = law.force(-0.03, before)
    F2, s2 = law.force(-0.03, before)
    assert F1 == F2 and np.array_equal(s1, s2)  # pure: the state passed in is not changed


def test_mapping_that_reverses_is_refused():
    # spans that grow so fast under compression that s(x)·x turns back
    law = EPLSVariable(PARAMS["elastic-linear"], lambda x: (0.5 - 20.0 * x, 0.5 - 20.0 * x), layout_ref=Layout(0.5, 0.5))
    x = np.linspace(0.0, -0.05, 51)
    with pytest.raises(ExleafError, match="too fast"):
        law.simulate(x)
    state = law.initial_state(0.0)
    with pytest.raises(ExleafError, match="too fast"):
        for xi in x:
            _, state = law.force(xi, state)


def test_bad_construction_is_refused():
    with pytest.raises(ExleafError):
        EPLSVariable("not params", ARC)
    with pytest.raises(ExleafError):
        EPLSVariable(PARAMS["elastic-linear"], 3.0)
    law = EPLSVariable(PARAMS["elastic-linear"], lambda x: (x - 1.0, 0.5 + 0 * x))
    with pytest.raises(ExleafError, match="span"):
        law.simulate(np.array([0.0, -0.01]))
