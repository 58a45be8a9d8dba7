"""Parameter covariance of a fit, draws from it, and the spread arithmetic of the uncertainty rung."""

import math

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.spread import band, coverage, inside, spread, spread_table
from exleaf.experiments import load_record
from exleaf.fit.covariance import covariance_block, covariance_from_jacobian, delta_method, draw_epls, draw_theta, epls_covariance
from exleaf.fit.report import FitReport
from exleaf.params import load_params
from exleaf.paths import data_dir


def _linear_problem(seed=0, n=200, sigma=0.3):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n)
    A = np.column_stack([np.ones(n), t, t**2])
    y = A @ np.array([1.0, -2.0, 0.5]) + sigma * rng.standard_normal(n)
    beta, *_ = np.linalg.lstsq(A, y, rcond=None)
    return A, y, beta


def test_covariance_of_a_linear_least_squares_problem_is_the_textbook_one_also_with_a_finite_difference_jacobian():
    A, y, beta = _linear_problem()
    r = A @ beta - y
    n, p = A.shape
    exact = (r @ r) / (n - p) * np.linalg.inv(A.T @ A)
    np.testing.assert_allclose(covariance_from_jacobian(A, r), exact, rtol=1e-10)
    h = 1e-6
    fd = np.column_stack([((A @ (beta + h * e) - y) - (A @ (beta - h * e) - y)) / (2 * h) for e in np.eye(p)])
    np.testing.assert_allclose(covariance_from_jacobian(fd, r), exact, rtol=1e-6)
    # the delta method through a linear map is exact: B cov B^T
    B = np.array([[1.0, 1.0, 0.0], [0.0, 2.0, -1.0]])
    names, cov = delta_method(lambda th: {"u": float(B[0] @ th), "v": float(B[1] @ th)}, beta, exact)
    assert names == ["u", "v"]
    np.testing.assert_allclose(cov, B @ exact @ B.T, rtol=1e-6)


def test_a_direction_the_data_do_not_determine_gives_inf_to_what_depends_on_it():
    A, y, beta = _linear_problem()
    J = np.column_stack([A, A[:, 0]])  # the fourth coordinate duplicates the first
    cov = covariance_from_jacobian(J, A @ beta - y)
    assert np.isinf(cov[0, 0]) and np.isinf(cov[3, 3]) and np.isfinite(cov[1, 1]) and np.isfinite(cov[2, 1])
    with pytest.raises(Exception, match="undetermined"):
        draw_theta(np.zeros(4), cov, 3, seed=1)


def test_draws_reproduce_the_covariance_stay_inside_the_bounds_and_follow_the_seed():
    cov = np.array([[1.0, 0.6], [0.6, 2.0]])
    theta = np.array([0.5, -1.0])
    d = draw_theta(theta, cov, 20000, seed=3)
    np.testing.assert_allclose(np.cov(d.T), cov, rtol=0.05, atol=0.03)
    np.testing.assert_allclose(d.mean(axis=0), theta, atol=0.03)
    np.testing.assert_array_equal(d[:10], draw_theta(theta, cov, 10, seed=3))
    assert not np.array_equal(d[:10], draw_theta(theta, cov, 10, seed=4))
    lower, upper = np.array([0.0, -np.inf]), np.array([np.inf, 0.0])
    inside_ = draw_theta(theta, cov, 500, seed=5, lower=lower, upper=upper)
    assert np.all(inside_[:, 0] > 0) and np.all(inside_[:, 1] < 0)


@pytest.mark.parametrize("spring", ["parabolic", "multileaf"])
def test_epls_draws_are_valid_springs_that_explain_the_record_and_match_the_reported_standard_errors(spring):
    path = data_dir() / "params" / f"{spring}_epls.json"
    params = load_params(path)
    df = load_record(f"{spring}_normal_outer")
    cov = epls_covariance(df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy(), params)
    reported = __import__("json").loads(path.read_text())["fit"]["parameters"]
    for name, se in cov.std_errors.items():
        if params.envelope is None:  # the identification's own standard errors
            assert se == pytest.approx(reported[name]["std_error"], rel=0.02)
        else:  # a curved fit carries a weak prior, which only narrows; the covariance is the record's alone
            assert se >= 0.98 * reported[name]["std_error"]
    draws = draw_epls(cov, 20, seed=11)
    assert draws[0] == draw_epls(cov, 20, seed=11)[0]
    for p in draws:
        assert p.k > 0
        if p.envelope is None:
            assert p.k > p.k_L > p.k_UL > 0
        else:  # the unloading curve inside the loading one at every knot
            assert all(u > f for u, f in zip(p.envelope.unloading.force, p.envelope.loading.force))
        if p.model == "elastic-nonlinear":  # the multileaf's: settled at 1 (no elastic branch), held
            assert 0 < p.yield_fraction < 1 or p.yield_fraction == params.yield_fraction == 1.0
        assert cov.record_nrmse(cov.coordinates.theta(cov.coordinates.values_of(p))) < 2 * cov.record_nrmse(cov.theta)
    block = cov.block()
    assert block["parameters"] == cov.names and len(block["matrix"]) == len(cov.names)
    np.testing.assert_allclose(np.diag(block["matrix"]), np.array(list(cov.std_errors.values())) ** 2)


def test_fit_report_carries_the_covariance_block_only_when_given():
    base = dict(
        model="elastic-linear",
        envelope="line",
        transition="none",
        parameters={"k": {"value": 2.0, "std_error": 0.1}},
        nrmse=0.01,
        energy_error=0.0,
        rms_residual=1.0,
        n_samples=100,
        n_turning_points=3,
        n_major_branches=2,
        noise_displacement=0.0,
        noise_force=0.0,
        at_bound=[],
        refined=True,
    )
    assert "covariance" not in FitReport(**base).to_dict()
    block = covariance_block(["k"], np.array([[0.01]]))
    assert FitReport(**base, covariance=block).to_dict()["covariance"] == {"parameters": ["k"], "matrix": [[0.01]]}
    assert covariance_block(["k"], np.array([[math.inf]]))["matrix"] == [[None]]


def test_band_spread_shares_and_coverage_on_synthetic_numbers():
    assert band([1, 2, 3, 4, 5]) == {"median": 3.0, "low": 1.2, "high": 4.8}
    assert math.isnan(band([])["median"])
    draws = np.array([9.0, 10.0, 11.0])  # deviations -1, 0, 1 around the nominal 10: variance 1
    laws = np.array([10.0, 13.0])  # variance 4.5
    s = spread(draws, 10.0, laws)
    assert s["var_parameters"] == pytest.approx(1.0) and s["var_laws"] == pytest.approx(4.5)
    assert s["share_parameters"] == pytest.approx(1 / 5.5) and s["share_laws"] == pytest.approx(4.5 / 5.5)
    assert s["laws"]["min"] == 10.0 and s["laws"]["max"] == 13.0
    total = np.array([9, 10, 11, 12, 13, 14], dtype=float)  # each law with each deviation
    assert s["total"] == band(total)
    assert spread(draws, None, [])["total"] == band(draws)
    assert inside(10.0, 9.0, 11.0) and not inside(float("nan"), 0, 1) and not inside(12.0, 9.0, 11.0)
    assert coverage([True, False, True, True]) == 0.75


def test_spread_table_leaves_the_reference_out_of_the_band_and_counts_its_coverage():
    rows = []
    for road, shift in (("r1", 0.0), ("r2", 5.0)):
        rows += [{"source": "parameters", "law": "a", "road": road, "admitted": True, "m": shift + v} for v in (9.0, 10.0, 11.0)]
        rows += [
            {"source": "law", "law": law, "road": road, "admitted": ok, "m": shift + v}
            for law, v, ok in (("a", 10.0, True), ("b", 13.0, True), ("ref", 12.5, True), ("bad", 99.0, False))
        ]
    table, cover = spread_table(pd.DataFrame(rows), "a", "ref", ["m"])
    assert list(table["laws_in_band"]) == ["a+b", "a+b"]  # neither the reference nor the misfit law
    assert table["reference_value"].tolist() == [12.5, 17.5] and table["inside"].all()
    assert not table["inside_parameters"].any()
    assert cover == {"reference": "ref", "cases": 2, "total": 1.0, "parameters": 0.0, "laws": ["a", "b"]}
