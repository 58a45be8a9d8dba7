"""Metrics against hand results; signals start at rest and span their range."""

import numpy as np
import pytest

from exleaf.analysis import metrics, signals
from exleaf.errors import ExleafError


def test_nrmse_of_constant_offset():
    F = np.linspace(-1e5, -2e4, 101)
    assert metrics.nrmse(F, F + 800.0) == pytest.approx(800.0 / 8e4)


def test_loop_area_and_work_of_a_rectangle():
    x = np.array([0.0, 1.0, 1.0, 0.0, 0.0])
    F = np.array([0.0, 0.0, 2.0, 2.0, 0.0])
    assert metrics.loop_area(x[:-1], F[:-1]) == pytest.approx(2.0)
    assert metrics.work(x, F) == pytest.approx(-2.0)


def test_energy_error_and_dissipation_per_cycle():
    t = np.linspace(0, 3, 3001)
    x = -0.05 - 0.03 * np.cos(2 * np.pi * t)
    F_ref = 1e6 * x + 1e3 * np.sin(2 * np.pi * t)  # an ellipse: area pi * a * b per cycle
    e = metrics.dissipated_energy_per_cycle(x, F_ref)
    assert abs(e) == pytest.approx(np.pi * 0.03 * 1e3, rel=1e-3)
    F_pred = 1e6 * x + 1.1e3 * np.sin(2 * np.pi * t)
    assert metrics.energy_error(F_ref, F_pred, x) == pytest.approx(0.1, rel=1e-3)


def test_relative_error_metric_floor_near_zero():
    F_ref = np.array([-100.0, -50.0, 0.0, 50.0])
    F_pred = F_ref + 5.0
    # denominators 100, 50, 10 (floor 10 % of 100), 50
    assert metrics.relative_error_metric(F_ref, F_pred) == pytest.approx(np.mean([0.05, 0.1, 0.5, 0.1]))


def test_turning_points_ignore_noise_below_tolerance():
    rng = np.random.default_rng(0)
    sig = signals.outer_loop(-0.1, -0.02, cycles=3, fs=50)
    noisy = sig.displacement + rng.normal(0, 1e-4, len(sig))
    idx = metrics.turning_indices(noisy, tol=0.005)
    assert len(idx) == 5  # 3 minima and 2 inner maxima


@pytest.mark.parametrize("name", ["outer", "signal1", "random", "outer_f2"])
def test_named_signals_start_at_rest_and_stay_in_range(name):
    s = signals.named_signal(name, -0.1, -0.02)
    x = s.displacement
    assert x.min() >= -0.1 - 1e-12 and x.max() <= -0.02 + 1e-12
    assert abs(x[1] - x[0]) < 1e-3 * 0.08
    assert np.all(np.diff(s.time) > 0)


def test_frequency_variant_is_the_same_path_faster():
    base = signals.named_signal("outer", -0.1, -0.02)
    fast = signals.named_signal("outer_f2", -0.1, -0.02)
    assert fast.time[-1] == pytest.approx(base.time[-1] / 2, rel=1e-3)
    np.testing.assert_allclose(fast.displacement[::2], base.displacement, atol=1e-12)


def test_random_signal_reproducible_and_bad_input():
    a = signals.random_signal(-0.1, -0.02, seed=4)
    b = signals.random_signal(-0.1, -0.02, seed=4)
    np.testing.assert_array_equal(a.displacement, b.displacement)
    with pytest.raises(ExleafError, match="x_min < x_max"):
        signals.outer_loop(-0.02, -0.1)
    with pytest.raises(ExleafError, match="unknown signal"):
        signals.named_signal("square", -0.1, -0.02)
