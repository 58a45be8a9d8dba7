"""The transition length's settling rule: an exponential transition too short for the record to
see is settled at its short end; one the record resolves is fitted."""

import numpy as np
import pytest

from exleaf.analysis.signals import outer_loop
from exleaf.fit.coordinates import SHORTEST_LENGTH
from exleaf.fit.covariance import epls_covariance
from exleaf.fit.identify import identify
from exleaf.laws import EPLS
from exleaf.params import EPLSParams

LINES = dict(k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)
SIG = outer_loop(-0.1, -0.02, cycles=2, fs=50)  # 0.16 mm between samples
SPAN = float(np.ptp(SIG.displacement))


def record(length, noise, seed=0):
    """An exponential-transition EPLS record (transition length ``length`` [m]) with force noise
    ``noise`` of the force range, and its noise-free force [N]."""
    truth = EPLSParams("elastic-nonlinear", transition="exponential", transition_length=length, **LINES)
    F = EPLS(truth).simulate(SIG.displacement)
    noisy = F + np.random.default_rng(seed).normal(0, noise * float(np.ptp(F)), F.size)
    return noisy, F


def test_a_transition_too_short_to_see_through_the_noise_is_settled_at_its_short_end_and_gives_the_true_force():
    F, F_true = record(3e-6, 0.01)  # a fiftieth of the sample spacing; 1 % force noise
    p, report = identify(SIG.time, SIG.displacement, F, "elastic-nonlinear", transition="exponential")
    assert report.settled["transition_length"].startswith("not determined by the record")
    assert "short end" in report.settled["transition_length"]
    assert p.transition_length == pytest.approx(SHORTEST_LENGTH * SPAN, rel=1e-12)
    assert "settled at its short end" in report.parameters["transition_length"]["method"]
    assert report.undetermined() == []
    error = EPLS(p).simulate(SIG.displacement) - F_true
    assert np.sqrt(np.mean(error**2)) < 0.002 * np.ptp(F_true)  # a fifth of the noise
    for name in ("k_L", "k_UL", "yield_fraction"):
        assert getattr(p, name) == pytest.approx(LINES[name], rel=0.01), name
    # the covariance on the same record holds the settled length, as the fit did
    cov = epls_covariance(SIG.time, SIG.displacement, F, p)
    assert cov.coordinates.fixed_length == p.transition_length and "transition_length" not in cov.coordinates.names


def test_a_transition_shorter_than_the_shortest_length_fitted_is_settled_at_the_bound():
    F, _ = record(1e-6, 0.0)
    p, report = identify(SIG.time, SIG.displacement, F, "elastic-nonlinear", transition="exponential")
    assert report.settled["transition_length"].startswith("at the lower bound of its coordinate")
    assert p.transition_length == pytest.approx(SHORTEST_LENGTH * SPAN, rel=1e-12)
    assert report.nrmse < 1e-4


def test_a_resolved_transition_is_fitted_not_settled():
    F, _ = record(0.005, 0.002)  # 30 samples per transition length
    p, report = identify(SIG.time, SIG.displacement, F, "elastic-nonlinear", transition="exponential")
    assert "transition_length" not in report.settled
    se = report.parameters["transition_length"]["std_error"]
    assert se < 0.1 * p.transition_length
    assert abs(p.transition_length - 0.005) < 4 * se + 1e-4


def test_a_curved_fit_of_a_transition_too_short_to_see_settles_it_at_its_short_end():
    F, F_true = record(3e-6, 0.01, seed=1)
    p, report = identify(SIG.time, SIG.displacement, F, "elastic-nonlinear", envelope="curve", transition="exponential")
    assert "short end" in report.settled["transition_length"]
    assert p.transition_length == pytest.approx(SHORTEST_LENGTH * SPAN, rel=1e-12)
    error = EPLS(p).simulate(SIG.displacement) - F_true
    assert np.sqrt(np.mean(error**2)) < 0.002 * np.ptp(F_true)
