"""One place per calculation: the linear fit, the logit pair, the law registry, the EPLS branch."""

import numpy as np
import pytest

from exleaf.analysis.transforms import expit, logit
from exleaf.errors import ExleafError
from exleaf.fit.linear import fit_linear_spring_damper
from exleaf.laws import EPLS, LinearSpring
from exleaf.laws.epls import State, make_state
from exleaf.laws.epls_variable import EPLSVariable
from exleaf.laws.registry import law_from_dict, make_law
from exleaf.params import EPLSParams, Layout, LinearParams

P = EPLSParams("elastic-nonlinear", k=3e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.85)


def test_linear_fit_recovers_a_spring_damper():
    t = np.linspace(0.0, 4.0, 801)
    x = -0.05 + 0.02 * np.sin(2 * np.pi * 0.7 * t)
    F = 2.0e5 * x + 3.0e3 * np.gradient(x, t)
    p = fit_linear_spring_damper(t, x, F, layout=Layout(0.5, 0.4), source="test")
    assert p.k == pytest.approx(2.0e5, rel=1e-9) and p.c == pytest.approx(3.0e3, rel=1e-9)
    assert p.layout == Layout(0.5, 0.4) and p.source == "test"


def test_linear_fit_with_negative_damping_refits_the_stiffness_alone():
    """The best k with c >= 0, not the k of an unconstrained fit whose damping is clipped."""
    t = np.linspace(0.0, 4.0, 801)
    x = -0.05 + 0.02 * np.sin(2 * np.pi * 0.7 * t) + 0.004 * t
    F = 2.0e5 * x - 3.0e3 * np.gradient(x, t)
    p = fit_linear_spring_damper(t, x, F)
    assert p.c == 0.0
    assert p.k == pytest.approx(np.dot(x, F) / np.dot(x, x), rel=1e-9)
    (k_free, c_free), *_ = np.linalg.lstsq(np.column_stack([x, np.gradient(x, t)]), F, rcond=None)
    assert c_free < 0 and abs(k_free - p.k) > 1e-6 * p.k


def test_linear_fit_refuses_the_wrong_sign_convention():
    t = np.linspace(0.0, 1.0, 50)
    x = -0.01 * t
    with pytest.raises(ExleafError, match="positive stiffness"):
        fit_linear_spring_damper(t, x, -1e5 * x)


def test_logit_and_expit_are_inverse():
    p = np.array([1e-6, 0.3, 0.5, 0.87, 1 - 1e-6])
    assert np.allclose(expit(logit(p)), p, rtol=1e-9)
    assert logit(0.5) == 0.0


def test_registry_builds_every_physics_law():
    assert isinstance(make_law(P), EPLS)
    assert isinstance(make_law(LinearParams(k=1e5)), LinearSpring)
    spans = lambda x: (0.51 + 0 * x, 0.478 + 0 * x)  # noqa: E731
    assert isinstance(make_law(P, spans), EPLSVariable)
    with pytest.raises(ExleafError, match="EPLS"):
        make_law(LinearParams(k=1e5), spans)
    moved = law_from_dict(P.to_dict(), layout=Layout(0.43, 0.398))
    assert moved.params.k > P.k  # shorter spans: stiffer (Eq. 3.8)
    with pytest.raises(ExleafError, match="unknown model"):
        law_from_dict({"model": "spring-of-mystery"})


def test_branch_coefficients_describe_the_branch_that_branch_force_follows():
    law = EPLS(P)
    x_tp, F_tp, d = -0.04, P.k_L * -0.04, 1.0  # unloading from the loading envelope
    c = law.branch_coefficients(x_tp, F_tp, d)
    x = np.linspace(x_tp, -0.001, 400)
    u = d * (x - c.x_y)
    gap = c.g * np.clip(1.0 - u / c.w, 0.0, None) ** 2  # linear transition: g·(1 − u/w)²
    F = np.where(u <= 0, P.k * x + c.b, P.k_UL * x - d * gap)
    F = np.clip(F, np.minimum(P.k_L * x, P.k_UL * x), np.maximum(P.k_L * x, P.k_UL * x))
    assert np.allclose(law.branch(x, x_tp, F_tp, d), F, rtol=1e-12, atol=1e-9)
    assert c.w == pytest.approx(2 * c.g / (P.k - P.k_UL)) and c.w > 0


def test_named_state_fields():
    s = make_state(1.0, 2.0, 3.0, 4.0, -1.0)
    assert [s[f] for f in State] == [1.0, 2.0, 3.0, 4.0, -1.0]
    s0 = EPLS(P).initial_state(-0.01)
    assert s0[State.F_PREV] == s0[State.F_TP] == P.k_L * -0.01 and s0[State.DIRECTION] == -1.0
