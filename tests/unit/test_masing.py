"""The Masing law (exleaf.laws.masing) and the identification of its reversal curve
(exleaf.fit.reversal): return-point memory, the band, rate independence, refusals, the fit."""

from __future__ import annotations

import json

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.fit.reversal import identify_reversal
from exleaf.laws.epls import EPLS
from exleaf.laws.masing import Masing, MasingParams
from exleaf.laws.registry import load_law, make_law
from exleaf.params import EPLSParams, Layout

BAND = EPLSParams("elastic-linear", k=3e6, k_L=1e6, k_UL=0.8e6)
A, LAM, B = 600.0, 3e-4, 1.8e6
A2, LAM2 = 1500.0, 4e-3  # the slow part of the reversal curve


def law(depth=9):
    return Masing(MasingParams(BAND, A, LAM, B, depth, slow_force=A2, slow_length=LAM2))


def curve(u):
    return A * (1 - np.exp(-u / LAM)) + A2 * (1 - np.exp(-u / LAM2)) + B * u


def test_a_branch_is_the_reversal_curve_from_its_turning_point():
    x = np.array([-0.02, -0.0195, -0.019])
    F = law().simulate(x)
    assert F[0] == pytest.approx(-20000.0)  # at rest on the loading envelope
    np.testing.assert_allclose(F[1:], -20000.0 + curve(x[1:] + 0.02), rtol=1e-12)


def test_a_minor_loop_closes_and_the_interrupted_branch_goes_on():
    """Unload 1 mm from the envelope, reload 0.5 mm, unload again past the first reversal: from
    there the force is the one the uninterrupted unloading branch gives."""
    m = law()
    uninterrupted = m.simulate(np.array([-0.02, -0.018]))[-1]
    F = m.simulate(np.array([-0.02, -0.019, -0.0195, -0.019, -0.018]))
    assert F[3] == pytest.approx(F[1], abs=1e-9)  # back at the turning point: its force
    assert F[4] == pytest.approx(uninterrupted, abs=1e-9)
    # without the memory the branch from the last turning point would have gone elsewhere
    assert abs(F[2] + curve(0.0015) - F[4]) > 50.0  # measured 123 N


def test_the_force_stays_in_the_band_and_the_envelope_wipes_the_memory_out():
    rng = np.random.default_rng(3)
    x = -0.03 + np.cumsum(rng.normal(0.0, 5e-4, 2000)).clip(-0.025, 0.025)
    m = law(depth=5)  # deep nesting overflows the stack
    F = m.simulate(x)
    lo, hi = (np.minimum(*EPLS(BAND).envelopes(x)), np.maximum(*EPLS(BAND).envelopes(x)))
    assert np.all(F >= lo - 1e-6) and np.all(F <= hi + 1e-6)
    s = m.initial_state(-0.02)
    for xi in (-0.019, -0.0195, -0.001):  # the last step reaches the unloading envelope
        _, s = m.force(xi, s)
    assert s[2] == 1.0 and s.size == m.state_size


def test_a_forgotten_loop_does_not_make_the_force_jump():
    """Nested loops deeper than the stack (depth 3: one loop remembered), then one monotone run
    back to the envelope, finely sampled: the force never changes faster than the reversal
    curve's initial slope allows."""
    turns = [-0.02, -0.019, -0.0197, -0.0192, -0.0196, -0.0193, -0.0199, -0.003]
    x = np.concatenate([np.linspace(a, b, 400)[:-1] for a, b in zip(turns[:-1], turns[1:])])
    for depth in (3, 9):
        F = law(depth).simulate(x)
        assert np.max(np.abs(np.diff(F)) / np.abs(np.diff(x))) <= (A / LAM + A2 / LAM2 + B) * (1 + 1e-9), depth


def test_the_first_loading_is_the_band_envelope_not_masings_doubled_curve():
    """An extended Masing law bounded by the band: from rest the force follows the EPLS loading
    envelope (k_L x), not the virgin curve R(2|x|)/2 that Masing's rule would take from the
    reversal curve; after the first reversal the branch is R itself."""
    x = np.linspace(0.0, -0.01, 201)
    F = law().simulate(x)
    np.testing.assert_allclose(F[1:], BAND.k_L * x[1:], rtol=1e-12)
    masing_virgin = -0.5 * curve(2 * 0.01)
    assert abs(F[-1] - masing_virgin) > 0.1 * abs(masing_virgin)
    back = law().simulate(np.r_[x, -0.0095])
    assert back[-1] == pytest.approx(F[-1] + curve(0.0005), rel=1e-12)


def test_the_docstring_example_holds():
    import doctest

    import exleaf.laws.masing

    result = doctest.testmod(exleaf.laws.masing)
    assert result.failed == 0 and result.attempted > 0


def test_force_steps_equal_the_compiled_history_and_the_law_is_rate_independent():
    x = np.array([-0.02, -0.017, -0.021, -0.019, -0.024, -0.012])
    m = law()
    s, stepped = m.initial_state(x[0]), []
    for xi in x:
        F, s = m.force(xi, s)
        stepped.append(F)
    np.testing.assert_allclose(stepped, m.simulate(x), rtol=0, atol=1e-9)
    fine = np.concatenate([np.linspace(a, b, 17)[:-1] for a, b in zip(x[:-1], x[1:])] + [x[-1:]])
    np.testing.assert_allclose(m.simulate(fine)[::16], m.simulate(x), rtol=0, atol=1e-6)


def test_bad_parameters_are_refused_in_one_line():
    for kw, match in (
        ({"reversal_force": -1.0}, "reversal curve"),
        ({"reversal_length": 0.0}, "reversal curve"),
        ({"depth": 4}, "odd integer"),
        ({"reversal_stiffness": float("nan")}, "finite"),
        ({"slow_force": -1.0}, "reversal curve"),
        ({"slow_length": 0.0}, "reversal curve"),
    ):
        args = dict(band=BAND, reversal_force=A, reversal_length=LAM, reversal_stiffness=B)
        args.update(kw)
        with pytest.raises(ExleafError, match=match):
            MasingParams(**args)
    with pytest.raises(ExleafError, match="lift-off"):
        MasingParams(EPLSParams("elastic-linear", k=3e6, k_L=1e6, k_UL=0.8e6, lift_off=True), A, LAM, B)
    with pytest.raises(ExleafError, match="not Masing"):
        MasingParams.from_dict({"model": "elastic-linear"})


def test_parameters_round_trip_through_a_model_file(tmp_path):
    p = MasingParams(BAND, A, LAM, B, 7, "test", slow_force=A2, slow_length=LAM2)
    assert MasingParams.from_dict(json.loads(p.to_json())) == p
    path = tmp_path / "masing.json"
    path.write_text(p.to_json())
    x = np.array([-0.02, -0.017, -0.021, -0.019])
    np.testing.assert_array_equal(load_law(path).simulate(x), make_law(p).simulate(x))
    with pytest.raises(ExleafError, match="cannot be moved"):
        load_law(path, layout=Layout(0.4, 0.4))


def test_identification_recovers_a_known_reversal_curve():
    """Records made by a Masing law (minor loops around -20 mm and an outer loop) give back its
    A, λ, the slow part's A_2, λ_2 and B."""
    t = np.linspace(0.0, 4.0, 801)
    loops = -0.02 + 0.002 * np.sin(2 * np.pi * t) * (1 + 0.5 * np.sin(2 * np.pi * 0.3 * t))
    outer = -0.025 + 0.01 * np.cos(np.pi * np.linspace(0.0, 4.0, 241))
    truth = law()
    records = [(x, truth.simulate(x)) for x in (outer, loops)]
    p, fits = identify_reversal(BAND, records)
    assert p.reversal_force == pytest.approx(A, rel=1e-3)
    assert p.reversal_length == pytest.approx(LAM, rel=1e-3)
    assert p.reversal_stiffness == pytest.approx(B, rel=1e-3)
    assert (p.slow_force, p.slow_length) == pytest.approx((A2, LAM2), rel=1e-3)
    assert max(fits) < 1e-4
    with pytest.raises(ExleafError, match="equal-length"):
        identify_reversal(BAND, [(outer, outer[:-1])])
