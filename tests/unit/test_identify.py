"""Identification: known EPLS parameters back from noisy records; non-EPLS springs predicted."""

import numpy as np
import pytest

from exleaf.analysis.metrics import nrmse
from exleaf.analysis.signals import outer_loop, signal1
from exleaf.errors import ExleafError
from exleaf.experiments.aside import aside_record
from exleaf.fit.identify import identify
from exleaf.laws import EPLS
from exleaf.params import EPLSParams

TRUE = dict(k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)


def noisy_record(model, sig, seed=0, sx=1e-5, sF=100.0):
    p = EPLSParams(model, **{k: v for k, v in TRUE.items() if model == "elastic-nonlinear" or k != "yield_fraction"})
    F = EPLS(p).simulate(sig.displacement)
    rng = np.random.default_rng(seed)
    return sig.time, sig.displacement + rng.normal(0, sx, len(F)), F + rng.normal(0, sF, len(F))


@pytest.mark.parametrize("model", ["elastic-linear", "elastic-nonlinear"])
@pytest.mark.parametrize("seed", [0, 1])
def test_recovers_known_parameters_from_noisy_outer_loop(model, seed):
    t, x, F = noisy_record(model, outer_loop(-0.1, -0.02, cycles=2, fs=50), seed)
    p, report = identify(t, x, F, model)
    assert p.k_L == pytest.approx(TRUE["k_L"], rel=0.01)
    assert p.k_UL == pytest.approx(TRUE["k_UL"], rel=0.01)
    assert p.k == pytest.approx(TRUE["k"], rel=0.05)
    if model == "elastic-nonlinear":
        assert p.yield_fraction == pytest.approx(TRUE["yield_fraction"], abs=0.02)
    assert report.refined and report.nrmse < 0.005
    assert set(report.parameters) == set(TRUE) - ({"yield_fraction"} if model == "elastic-linear" else set())


def test_several_loops_with_minor_cycles():
    outer = outer_loop(-0.1, -0.02, cycles=1, fs=40)
    inner = signal1([-0.07, -0.05], [0.005, 0.015], fs=40)
    x = np.concatenate(
        [outer.displacement, inner.displacement[1:] + (outer.displacement[-1] - inner.displacement[0]) * np.exp(-np.arange(1, len(inner)) / 20.0)]
    )
    sig = type(outer)(np.arange(len(x)) / 40.0, x, "mixed")
    t, xn, F = noisy_record("elastic-nonlinear", sig, seed=3)
    p, report = identify(t, xn, F, "elastic-nonlinear")
    assert p.k_L == pytest.approx(TRUE["k_L"], rel=0.02)
    assert p.k == pytest.approx(TRUE["k"], rel=0.08)
    assert report.nrmse < 0.01


@pytest.mark.parametrize("spring, limit", [("multileaf-like", 0.03), ("parabolic-like", 0.015)])
@pytest.mark.parametrize("model", ["elastic-linear", "elastic-nonlinear"])
def test_outer_loop_identification_predicts_random_record_of_a_non_epls_spring(spring, limit, model):
    outer, F_outer = aside_record(spring, "outer")
    rand, F_rand = aside_record(spring, "random")
    p, report = identify(outer.time, outer.displacement, F_outer, model)
    assert nrmse(F_rand, EPLS(p).simulate(rand.displacement)) < limit
    assert report.nrmse < limit  # and it says how well it fits the record it saw


def test_record_without_loop_is_refused():
    t = np.linspace(0, 10, 200)
    x = np.linspace(0, -0.1, 200)
    with pytest.raises(ExleafError, match="no loop"):
        identify(t, x, 1e6 * x, "elastic-linear")
    with pytest.raises(ExleafError, match="unknown model"):
        identify(t, x, 1e6 * x, "bouc-wen")
    with pytest.raises(ExleafError, match="NaN"):
        identify(t, np.where(t > 5, np.nan, x), 1e6 * x, "elastic-linear")
