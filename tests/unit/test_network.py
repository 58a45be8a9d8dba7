"""Network force laws: forward pass, inputs, state interface, files."""

import json

import numpy as np
import pytest

from exleaf.analysis.signals import piecewise_linear, signal1
from exleaf.errors import ExleafError
from exleaf.laws import EPLS
from exleaf.laws.base import ForceLaw
from exleaf.laws.network import RecurrentNetworkPair, TurningPointNetwork, VelocityNetwork
from exleaf.laws.network_files import load_network, network_from_dict, save_network
from exleaf.laws.network_inputs import smoothed_velocity, turning_point_inputs
from exleaf.laws.network_mlp import MLP, forward_and_jacobian, forward_scaled, n_parameters, parse_architecture
from exleaf.laws.registry import MODEL_NAMES, load_law
from exleaf.params import EPLSParams


def random_net(sizes, seed=0, in_lo=None, in_hi=None, out=(-1e5, 0.0)):
    rng = np.random.default_rng(seed)
    n_in = sizes[0]
    return MLP(
        sizes,
        rng.normal(0, 0.8, n_parameters(sizes)),
        np.full(n_in, -1.0) if in_lo is None else in_lo,
        np.full(n_in, 1.0) if in_hi is None else in_hi,
        *out,
    )


def laws(seed=0):
    v = VelocityNetwork(random_net((2, 6, 1), seed, [-0.12, -0.05], [0.0, 0.05]))
    tp = TurningPointNetwork(random_net((3, 6, 1), seed + 1, [-0.12, -0.1, -1e5], [0.0, 0.1, 0.0]))
    rec = RecurrentNetworkPair(
        random_net((3, 4, 5, 1), seed + 2, [-0.12, 0, -1e5], [0, 0.01, 0]), random_net((3, 4, 5, 1), seed + 3, [-0.12, 0, -1e5], [0, 0.01, 0]), k0=9e5
    )
    return [v, tp, rec]


def test_forward_pass_matches_the_formula():
    # 1-2-1: F = unscale(w2 . tanh(w1 * s(x) + b1) + b2), s maps [0, 2] to [-1, 1]
    theta = np.array([0.3, -0.7, 0.1, 0.2, 1.5, -0.4, 0.05])
    net = MLP((1, 2, 1), theta, [0.0], [2.0], -10.0, 30.0)
    x = np.array([0.0, 0.5, 2.0, 3.0])
    s = x - 1.0
    h = np.tanh(np.outer(s, [0.3, -0.7]) + [0.1, 0.2])
    y = h @ [1.5, -0.4] + 0.05
    expected = -10.0 + 0.5 * (y + 1.0) * 40.0
    np.testing.assert_allclose(net(x[:, None]), expected, rtol=1e-14)
    np.testing.assert_allclose([net.eval_one(np.array([xi])) for xi in x], expected, rtol=1e-14)


@pytest.mark.parametrize("sizes", [(1, 3, 1), (2, 5, 1), (3, 4, 6, 1)])
def test_jacobian_matches_finite_differences(sizes):
    rng = np.random.default_rng(1)
    theta = rng.normal(size=n_parameters(sizes))
    A = rng.uniform(-1, 1, (7, sizes[0]))
    y, J = forward_and_jacobian(sizes, theta, A)
    np.testing.assert_allclose(y, forward_scaled(sizes, theta, A), rtol=1e-14)
    h = 1e-6
    J_fd = np.column_stack(
        [(forward_scaled(sizes, theta + h * e, A) - forward_scaled(sizes, theta - h * e, A)) / (2 * h) for e in np.eye(theta.size)]
    )
    np.testing.assert_allclose(J, J_fd, atol=1e-8)


def test_smoothed_velocity_is_the_trailing_four_point_average():
    t = np.array([0.0, 0.1, 0.3, 0.4, 0.6, 0.7, 1.0])
    x = np.array([0.0, 0.1, 0.5, 0.4, 0.8, 0.8, 0.2])
    raw = np.concatenate([[0.0], np.diff(x) / np.diff(t)])
    expected = [np.mean(np.concatenate([np.zeros(3), raw])[i : i + 4]) for i in range(len(x))]
    np.testing.assert_allclose(smoothed_velocity(x, t, 4), expected, rtol=1e-14)
    np.testing.assert_allclose(smoothed_velocity(x, t, 1), raw, rtol=1e-14)
    # a ramp at 2 m/s is exact once the window is full
    tt = np.linspace(0, 1, 11)
    assert np.allclose(smoothed_velocity(2 * tt, tt, 4)[4:], 2.0)


@pytest.mark.parametrize("law", laws(), ids=lambda law: law.model)
def test_simulate_equals_the_step_by_step_state_interface(law):
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.02, 0.08, 300))
    x = -0.06 + 0.04 * np.sin(1.3 * t) + 0.005 * np.sin(7 * t)
    F_fast = law.simulate(x, t)
    F_loop = ForceLaw.simulate(law, x, t)
    assert np.max(np.abs(F_fast - F_loop)) <= 1e-12 * np.max(np.abs(F_loop))
    s = law.initial_state(x[0], t[0])
    assert s.shape == (law.state_size,)
    before = s.copy()
    law.force(x[1], s, t[1])
    np.testing.assert_array_equal(s, before)  # force() is pure


@pytest.mark.parametrize("law", laws(4), ids=lambda law: law.model)
def test_first_call_at_rest_is_idempotent(law):
    # the Exudyn connector evaluates at t0 with the initial state; that must not change the history
    s0 = law.initial_state(-0.05, 2.0)
    F0, s1 = law.force(-0.05, s0, 2.0)
    F1, s2 = law.force(-0.05, s1, 2.0)
    assert F0 == F1
    np.testing.assert_array_equal(s1, s2)


def test_velocity_network_depends_on_rate_and_turning_point_network_does_not():
    v, tp, _ = laws(5)
    sig = signal1([-0.07], [0.02], period=10.0, cycles=1, fs=20)
    x, t = sig.displacement, sig.time
    assert np.max(np.abs(v.simulate(x, t) - v.simulate(x, t / 4))) > 1.0
    np.testing.assert_array_equal(tp.simulate(x, t), tp.simulate(x, t / 4))


def test_turning_points_are_those_of_epls():
    law = EPLS(EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88))
    sig = piecewise_linear([-0.02, -0.09, -0.05, -0.07, -0.03, -0.1], fs=20, rate=0.01)
    x = sig.displacement
    F = law.simulate(x)
    x_tp, F_tp = turning_point_inputs(x, F)
    s = law.initial_state(x[0])
    first_reversal = np.argmax(np.diff(np.sign(np.diff(x))) != 0) + 2
    for i, xi in enumerate(x):
        _, s = law.force(xi, s)
        if i < first_reversal:
            assert x_tp[i] == 0.0 and F_tp[i] == 0.0  # virgin branch from the free shape
        else:
            assert (x_tp[i], F_tp[i]) == (s[2], s[3])


def test_turning_point_dead_band_ignores_small_wiggles():
    x = np.array([-0.01, -0.02, -0.03, -0.0299, -0.031, -0.04, -0.03, -0.02])
    F = 1e6 * x
    x_tp, _ = turning_point_inputs(x, F, reversal_tolerance=5e-4)
    assert list(x_tp) == [0, 0, 0, 0, 0, 0, -0.04, -0.04]
    x_tp0, _ = turning_point_inputs(x, F, reversal_tolerance=0.0)
    assert x_tp0[3] == -0.03 and x_tp0[4] == -0.0299


def test_recurrent_pair_switches_by_direction():
    # loading net outputs the scaled constant +1 -> output_max; unloading -> output_min
    zeros = np.zeros(n_parameters((3, 2, 1)))
    up, down = zeros.copy(), zeros.copy()
    up[-1], down[-1] = 1.0, -1.0
    rng = ([-1, 0, -1], [0, 1, 0])
    law = RecurrentNetworkPair(MLP((3, 2, 1), up, *rng, -5.0, 5.0), MLP((3, 2, 1), down, *rng, -5.0, 5.0), k0=1.0)
    F = law.simulate(np.array([-0.1, -0.2, -0.3, -0.25, -0.25, -0.2, -0.3]))
    assert F.tolist() == [-0.1, 5.0, 5.0, -5.0, -5.0, -5.0, 5.0]


@pytest.mark.parametrize("suffix", [".json", ".npz"])
@pytest.mark.parametrize("law", laws(6), ids=lambda law: law.model)
def test_files_round_trip_exactly(tmp_path, law, suffix):
    path = tmp_path / f"net{suffix}"
    save_network(law, path)
    back = load_network(path)
    assert type(back) is type(law)
    x = np.linspace(-0.02, -0.1, 50)
    np.testing.assert_array_equal(back.simulate(x), law.simulate(x))
    if suffix == ".npz":
        with np.load(path, allow_pickle=False) as z:  # no object arrays inside
            assert all(z[k].dtype != object for k in z.files)
    else:
        assert load_law(path).simulate(x).tolist() == law.simulate(x).tolist()


def test_every_network_kind_is_a_model_name():
    assert {"nn-velocity", "nn-recurrent", "nn-rate-independent"} <= set(MODEL_NAMES)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d.update(colour="red"), "unknown key"),
        (lambda d: d["networks"]["network"].update(theta=[0.0, 1.0]), "needs"),
        (lambda d: d["networks"]["network"].update(architecture="2-15"), "architecture"),
        (lambda d: d["networks"]["network"]["theta"].__setitem__(0, float("nan")), "NaN"),
        (lambda d: d["networks"].pop("network"), "needs networks"),
        (lambda d: d.update(velocity_window=0), "window"),
        (lambda d: d.update(format=99), "format"),
    ],
)
def test_bad_network_files_are_refused(change, message):
    d = json.loads(json.dumps(laws()[0].to_dict()))
    change(d)
    with pytest.raises(ExleafError, match=message):
        network_from_dict(d)


def test_architecture_parsing():
    assert parse_architecture("3-10-20-1") == (3, 10, 20, 1)
    for bad in ("2-15", "2-x-1", "2-15-2", "0-3-1"):
        with pytest.raises(ExleafError):
            parse_architecture(bad)


def test_network_package_does_not_import_exudyn():
    import subprocess
    import sys

    code = "import sys, exleaf.laws.network, exleaf.fit.training; print('exudyn' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "False", out.stderr


def test_turning_point_network_is_continuous_at_a_reversal():
    # anchored branches: whatever the weights, the force right after a reversal starts at F_tp
    law = laws(7)[1]
    s = law.initial_state(-0.02)
    for x in np.linspace(-0.02, -0.08, 13):
        F_ext, s = law.force(x, s)
    for eps in (1e-3, 1e-6, 1e-9):
        F_back, s_back = law.force(-0.08 + eps, s)
        assert s_back[2] == -0.08 and s_back[3] == F_ext  # reversal registered
        assert abs(F_back - F_ext) < 1e7 * eps  # no jump, slope bounded
