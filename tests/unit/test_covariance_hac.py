"""HAC covariance, the record-to-record spread and the record check of draws from a wider covariance."""

import numpy as np
import pytest
from scipy.signal import lfilter
from scipy.stats import chi2

from exleaf.errors import ExleafError
from exleaf.experiments import load_record
from exleaf.fit.covariance import covariance_from_jacobian, draw_epls, epls_covariance, misfit_limit
from exleaf.fit.hac import andrews_bandwidth, hac_covariance
from exleaf.fit.record_spread import between_records
from exleaf.params import load_params
from exleaf.paths import data_dir


def _ar1(rho, n, seed):
    """A stationary AR(1) series ``r_i = ρ r_(i−1) + e_i`` with unit innovations."""
    e = np.random.default_rng(seed).standard_normal(n)
    r, _ = lfilter([1.0], [1.0, -rho], e, zi=[e[0] * (1.0 / np.sqrt(1.0 - rho**2) - 1.0)])  # r_0 of the stationary law
    return r


def test_hac_of_a_white_residual_is_the_white_noise_covariance():
    rng = np.random.default_rng(1)
    n = 20_000
    jac = np.column_stack([np.ones(n), rng.standard_normal(n)])
    r = rng.standard_normal(n)
    r -= jac @ np.linalg.lstsq(jac, r, rcond=None)[0]  # the residual of a least-squares solution
    assert andrews_bandwidth(r) <= 3  # no memory: (almost) no lags
    white = covariance_from_jacobian(jac, r)
    np.testing.assert_allclose(hac_covariance(jac, r, lags=0), white, rtol=0.05, atol=0.05 * np.max(np.abs(white)))
    np.testing.assert_allclose(np.diag(hac_covariance(jac, r)), np.diag(white), rtol=0.05)


@pytest.mark.parametrize("rho", [0.5, 0.8])
def test_hac_variance_of_a_mean_under_an_ar1_residual_is_the_long_run_one(rho):
    # the mean of an AR(1) series: var = σ²/n·(1+ρ)/(1−ρ), the white estimate σ²/n
    n = 200_000
    r = _ar1(rho, n, seed=3)
    r -= r.mean()
    jac = np.ones((n, 1))
    ratio = hac_covariance(jac, r)[0, 0] / covariance_from_jacobian(jac, r)[0, 0]
    assert ratio == pytest.approx((1 + rho) / (1 - rho), rel=0.08)
    assert andrews_bandwidth(r) > andrews_bandwidth(_ar1(0.2, n, seed=3))  # more memory, more lags


def test_hac_keeps_an_undetermined_direction_infinite_and_refuses_a_bad_bandwidth():
    jac = np.column_stack([np.ones(50), np.ones(50), np.arange(50.0)])
    r = np.random.default_rng(0).standard_normal(50)
    cov = hac_covariance(jac, r)
    assert np.isinf(cov[0, 0]) and np.isinf(cov[1, 1]) and np.isfinite(cov[2, 2])
    with pytest.raises(ValueError, match="bandwidth"):
        hac_covariance(jac, r, lags=50)


def test_between_records_is_the_mean_square_of_the_deviations_and_the_misfit_limit_scales_with_the_covariance():
    d = np.array([[1.0, 2.0], [-1.0, -2.0]])
    np.testing.assert_allclose(between_records(d), np.outer([1.0, 2.0], [1.0, 2.0]))
    assert np.all(between_records(np.zeros((0, 3))) == 0)
    white = np.diag([1.0, 2.0, 3.0])
    assert misfit_limit(white, white, 0.99) == chi2.ppf(0.99, 3)
    assert misfit_limit(4.0 * white, white, 0.99) == pytest.approx(4.0 * chi2.ppf(0.99, 3), rel=0.02)


@pytest.mark.slow
def test_record_covariance_is_wider_than_the_fit_and_its_draws_are_valid_springs_within_the_records_misfit():
    params = load_params(data_dir() / "params" / "multileaf_epls.json")
    outer = [load_record("multileaf_normal_outer")[c].to_numpy() for c in ("time", "displacement", "force")]
    other = [tuple(load_record("multileaf_normal_signal1")[c].to_numpy() for c in ("displacement", "force"))]
    with pytest.raises(ExleafError, match="unknown covariance"):
        epls_covariance(*outer, params, kind="sandwich")
    with pytest.raises(ExleafError, match="at least one other record"):
        epls_covariance(*outer, params, kind="records")
    fit = epls_covariance(*outer, params)
    hac = epls_covariance(*outer, params, kind="hac")
    rec = epls_covariance(*outer, params, kind="records", others=other)
    assert fit.detail == {"kind": "fit"} and np.array_equal(fit.cov_theta, fit.cov_white)
    np.testing.assert_array_equal(hac.cov_white, fit.cov_theta)  # the misfit's scale stays the white one
    assert hac.detail["bandwidth"] > 0  # the lack of fit is smooth along the record: lags
    # records = HAC + a positive semi-definite between-record part, which the signal record makes non-zero
    gap = np.linalg.eigvalsh(rec.cov_theta - hac.cov_theta)
    assert gap.min() > -1e-9 * gap.max() and gap.max() > 0
    limit = rec.detail["misfit_limit"]
    assert limit >= chi2.ppf(0.99, rec.theta.size)
    for p in draw_epls(rec, 6, seed=4):
        assert all(u > f for u, f in zip(p.envelope.unloading.force, p.envelope.loading.force))  # unloading inside loading
        assert rec.misfit(rec.coordinates.theta(rec.coordinates.values_of(p))) <= limit * (1 + 1e-9)
