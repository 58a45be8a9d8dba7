"""Levenberg–Marquardt training: fit, reproducibility, early stopping, leaf-spring networks."""

import numpy as np
import pytest

from exleaf.analysis.metrics import nrmse
from exleaf.analysis.signals import signal1, with_period_scaled
from exleaf.errors import ExleafError
from exleaf.experiments import load_record
from exleaf.fit.training import Record, TrainingOptions, fit_mlp, train_network
from exleaf.laws import EPLS
from exleaf.laws.network import TurningPointNetwork, VelocityNetwork
from exleaf.laws.network_inputs import smoothed_velocity
from exleaf.laws.network_mlp import forward_scaled
from exleaf.params import EPLSParams

SPRING = EPLS(EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88))
FAST = TrainingOptions(seed=0, restarts=1, max_epochs=60)


def small_signal1(fs=10.0):
    return signal1([-0.07, -0.05], [0.005, 0.015], period=10.0, cycles=1, fs=fs)


def record_of(sig, name="rec"):
    return Record(sig.time, sig.displacement, SPRING.simulate(sig.displacement), name)


def test_lm_fits_a_smooth_function():
    p = np.linspace(-2, 2, 41)
    g = 1 + np.sin(np.pi * p / 4)
    net, report = fit_mlp(p, g, "1-3-1", TrainingOptions(seed=1, restarts=2, validation_fraction=0.0))
    assert np.sqrt(np.mean((net(p[:, None]) - g) ** 2)) < 5e-3
    runs = report["restarts"]
    assert [r["seed"] for r in runs] == [1, 2]
    # LM converges (each initialisation to a minimum of its own) rather than stalls at the epoch limit
    assert [r["stop"] for r in runs] == ["converged", "converged"]


def test_same_seed_same_weights_other_seed_other_weights():
    p = np.linspace(-2, 2, 30)
    g = np.tanh(2 * p) + 0.1 * p**2
    a, _ = fit_mlp(p, g, "1-4-1", TrainingOptions(seed=7, restarts=2))
    b, _ = fit_mlp(p, g, "1-4-1", TrainingOptions(seed=7, restarts=2))
    c, _ = fit_mlp(p, g, "1-4-1", TrainingOptions(seed=8, restarts=2))
    np.testing.assert_array_equal(a.theta, b.theta)
    assert not np.array_equal(a.theta, c.theta)


def test_same_weights_whatever_the_heap_held_before():
    # study 04's extrapolation network: a training on which MINPACK's qrfac recomputes the
    # last column's norm, whose over-read past the Jacobian once made the weights depend on
    # what earlier work had left in freed memory
    o = load_record("multileaf_normal_outer")
    x, t, F = (o[c].to_numpy() for c in ("displacement", "time", "force"))
    keep = x >= x.min() + 0.3 * np.ptp(x)
    U = np.column_stack([x, smoothed_velocity(x, t, 4)])[keep]

    def weights():
        return fit_mlp(U, F[keep], "2-15-1", TrainingOptions(seed=0, restarts=1))[0].theta

    first = weights()
    sizes = np.random.default_rng(0).integers(1, 20000, 200)
    for sign in (1.0, -1.0):  # free memory full of huge numbers of either sign, in blocks of many sizes
        blocks = [np.full(n, sign * 1e300) for n in sizes]
        del blocks[::2]
        np.testing.assert_array_equal(weights(), first)
        del blocks


def test_best_restart_is_kept_and_reported_validation_error_is_real():
    rng = np.random.default_rng(0)
    p = np.linspace(-2, 2, 80)
    g = np.sin(2 * p) + rng.normal(0, 0.05, p.size)
    opts = TrainingOptions(seed=3, restarts=3, validation_fraction=0.25)
    net, report = fit_mlp(p, g, "1-6-1", opts)
    runs = report["restarts"]
    best = min(runs, key=lambda r: r["validation_mse"])
    assert report["chosen_seed"] == best["seed"]
    # recompute the validation error on the split the trainer used
    val = np.sort(np.random.default_rng(3).permutation(p.size)[: report["n_validation"]])
    A = net.scale_inputs(p[val, None])
    v = np.mean((forward_scaled(net.sizes, net.theta, A) - net.scale_output(g[val])) ** 2)
    assert v == pytest.approx(best["validation_mse"], rel=1e-12)
    assert all(r["stop"] in ("validation", "converged", "max_epochs", "max_nfev") for r in runs)


def test_more_weights_than_samples_still_trains():
    # the seed's 1-9-1 (28 weights) on 11 points: MINPACK needs padding; the fit interpolates
    p = np.linspace(-2, 2, 11)
    g = 1 + np.sin(np.pi * p / 4)
    net, report = fit_mlp(p, g, "1-9-1", TrainingOptions(seed=0, restarts=1, validation_fraction=0.0, max_epochs=300))
    assert report["restarts"][0]["training_mse"] < 1e-8
    assert np.max(np.abs(net(p[:, None]) - g)) < 1e-3


def test_velocity_network_learns_inner_loops():
    rec = record_of(small_signal1())
    law, report = train_network([rec], "velocity", "2-8-1", FAST)
    assert isinstance(law, VelocityNetwork)
    assert report["fit_nrmse"]["rec"] < 0.05
    assert report["fit_nrmse"]["rec"] == pytest.approx(nrmse(rec.force, law.simulate(rec.displacement, rec.time)))


def test_rate_independent_network_is_frequency_independent_and_accurate():
    sig = small_signal1()
    law, report = train_network([record_of(sig)], "rate-independent", "3-8-1", TrainingOptions(seed=0, restarts=2, max_epochs=60))
    assert isinstance(law, TurningPointNetwork)
    assert report["fit_nrmse"]["rec"] < 0.02
    # a law that feeds back its own force is chosen by its free-run error
    runs = report["free_run_nrmse"]
    assert report["chosen_seed"] == min(runs, key=lambda r: r["nrmse"])["seed"]
    assert min(r["nrmse"] for r in runs) == pytest.approx(report["fit_nrmse"]["rec"])
    fast = with_period_scaled(sig, 8.0)
    np.testing.assert_array_equal(law.simulate(fast.displacement, fast.time), law.simulate(sig.displacement, sig.time))


def test_recurrent_pair_trains_both_branches():
    rec = record_of(small_signal1())
    law, report = train_network([rec], "recurrent", "3-4-4-1", FAST)
    assert set(report["networks"]) == {"loading", "unloading"}
    assert report["networks"]["unloading"]["restarts"][0]["seed"] == 1000
    assert report["k0"] == pytest.approx(1.0e6)  # starts on the loading envelope
    assert report["fit_nrmse"]["rec"] < 0.1


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(kind="banana"), "unknown network kind"),
        (dict(kind="velocity", architecture="3-15-1"), "must start with 2"),
        (dict(kind="recurrent", architecture="2-15-1"), "must start with 3"),
    ],
)
def test_bad_training_requests(kwargs, message):
    with pytest.raises(ExleafError, match=message):
        train_network([record_of(small_signal1())], **kwargs)


@pytest.mark.parametrize("kwargs", [dict(restarts=0), dict(validation_fraction=0.95), dict(seed=-1), dict(max_epochs=1.5)])
def test_bad_options_are_refused(kwargs):
    with pytest.raises(ExleafError):
        TrainingOptions(**kwargs)


def test_auto_reversal_tolerance_follows_the_displacement_noise():
    sig = small_signal1()
    rec = record_of(sig)
    noisy = rec._replace(displacement=rec.displacement + np.random.default_rng(2).normal(0, 2e-5, rec.time.size))
    law, _ = train_network([noisy], "rate-independent", "3-4-1", TrainingOptions(restarts=1, max_epochs=5), reversal_tolerance="auto")
    assert law.reversal_tolerance == pytest.approx(4 * 2e-5, rel=0.3)
    with pytest.raises(ExleafError, match="auto"):
        train_network([rec], "rate-independent", reversal_tolerance="often")


def test_the_force_band_polynomial_is_the_least_squares_fit():
    from exleaf.fit.force_band import exact_polyfit as _polyfit

    rng = np.random.default_rng(5)
    x = rng.uniform(-0.1, -0.02, 400)
    y = 4e5 * x + 3e6 * x**2 + rng.normal(0.0, 50.0, x.size)
    for degree in (1, 2, 3):
        np.testing.assert_allclose(_polyfit(x, y, degree), np.polyfit(x, y, degree), rtol=1e-8)
