"""Hanger friction with elastic stick, and the nip preload of the assembled free shape."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exleaf.errors import ExleafError
from exleaf.geometry.beam import nip_preload
from exleaf.geometry.hanger_friction import HangerFriction, identify_stick_stiffness
from exleaf.geometry.stack import Leaf


def test_stick_spans_two_mu_n_over_ks_after_a_reversal():
    fr = HangerFriction(0.1, 1.0e6)
    N = 20_000.0  # stick span 2·μ·N/k_s = 4 mm of seat travel
    down = np.linspace(-0.010, -0.050, 401)  # compress (λ = +1), then release 10 mm
    up = np.linspace(-0.050, -0.040, 101)[1:]
    lam = fr.utilisation(np.concatenate([down, up]), N)
    assert np.all(lam[:401] == 1.0)
    rel = up - (-0.050)
    expected = np.clip(1.0 - fr.stick_stiffness * rel / (fr.mu * N), -1.0, 1.0)
    assert np.allclose(lam[401:], expected, atol=1e-12)
    first_slip = rel[np.argmax(lam[401:] <= -1.0)]
    assert first_slip == pytest.approx(2 * fr.mu * N / fr.stick_stiffness, abs=1.01e-4)  # one sample


@settings(max_examples=40, deadline=None)
@given(points=st.lists(st.floats(-0.08, 0.0), min_size=3, max_size=12), refine=st.integers(2, 6))
def test_utilisation_is_rate_independent(points, refine):
    """Sampling the same piecewise-linear path finer leaves λ unchanged at the corners."""
    fr = HangerFriction(0.1, 3.0e6)
    corners = np.array(points)
    fine = np.concatenate([np.linspace(a, b, refine + 1)[:-1] for a, b in zip(corners[:-1], corners[1:])] + [corners[-1:]])
    lam_c = fr.utilisation(corners, 15_000.0)
    lam_f = fr.utilisation(fine, 15_000.0)
    assert np.allclose(lam_f[::refine], lam_c, atol=1e-9)


def test_instant_switch_is_the_limit_of_a_stiff_stick():
    t = np.linspace(0.0, 2.0, 201)
    d = -0.04 + 0.03 * np.cos(2 * np.pi * t)
    rigid = HangerFriction(0.1).utilisation(d, 30_000.0)
    stiff = HangerFriction(0.1, 1e12).utilisation(d, 30_000.0)
    assert set(np.unique(rigid)) <= {-1.0, 1.0}
    assert np.max(np.abs(rigid - stiff)) < 1e-3


def test_stick_stiffness_is_recovered_from_forces_it_made():
    t = np.linspace(0.0, 4.0, 161)
    d = -0.045 + 0.03 * np.cos(np.pi * t) + 0.005 * np.sin(5.3 * t)
    N = 4.0e5 * np.abs(d)
    k_true = 2.0e6

    def predict(fr):
        return fr.mu * N * fr.utilisation(d, N)

    measured = predict(HangerFriction(0.1, k_true))
    k, err = identify_stick_stiffness([(predict, measured)], mu=0.1)
    assert k == pytest.approx(k_true, rel=0.01)
    assert err < 1e-3


def test_bad_friction_values_are_refused():
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(ExleafError):
            HangerFriction(bad)
    with pytest.raises(ExleafError):
        HangerFriction(0.1, -5.0)
    with pytest.raises(ExleafError, match="unknown"):
        HangerFriction.from_value({"mu": 0.1, "stiffness": 1e6})
    assert HangerFriction.from_value(0.0) is None
    assert HangerFriction.from_value({"mu": 0.2, "stick_stiffness": 1e6}).stick_stiffness == 1e6


def test_nip_preload_of_equal_leaves_is_their_mean_nip():
    leaves = [Leaf(half_length=0.6, width=0.08, thickness=0.01, nip=n) for n in (0.0, 0.1, 0.2)]
    c, a = 0.05, 0.5
    (dth,), (dz,) = nip_preload(leaves, c, [a])
    dk = 0.1
    assert dth == pytest.approx(dk * (a - c), rel=1e-3)
    assert dz == pytest.approx(-dk * (a - c) ** 2 / 2, rel=1e-3)
