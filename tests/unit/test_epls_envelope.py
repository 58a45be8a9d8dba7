"""EPLS with curved envelopes, the exponential transition and lift-off (issue 12)."""

import json

import numpy as np
import pytest
from scipy.integrate import quad

from exleaf.analysis.metrics import dissipated_energy_per_cycle
from exleaf.analysis.signals import piecewise_linear
from exleaf.cli import main
from exleaf.envelope import Curve, Envelope
from exleaf.errors import ExleafError
from exleaf.experiments.aside import ASIDE_SPRINGS, aside_record
from exleaf.laws import EPLS
from exleaf.params import TABLE_3_4, EPLSParams, load_params, params_from_dict, params_to_json

X = [-0.10, -0.06, -0.03]
LOADING = {"displacement": X, "force": [-1.20e5, -6.6e4, -3.0e4]}
UNLOADING = {"displacement": X, "force": [-1.00e5, -5.4e4, -2.4e4]}


def curved(model="elastic-linear", **kw):
    env = Envelope.from_dict({"loading": LOADING, "unloading": UNLOADING})
    if model == "elastic-nonlinear":
        kw.setdefault("yield_fraction", 0.85)
    kw.setdefault("k", 3.0e6)
    return EPLSParams(model, envelope=env, **kw)


# -- validation where the numbers enter ------------------------------------------------------


@pytest.mark.parametrize(
    "loading, message",
    [
        ({"displacement": [-0.1], "force": [-1e5]}, "at least 2 points"),
        ({"displacement": [-0.1, -0.05], "force": [-1e5]}, "lengths differ"),
        ({"displacement": [-0.1, 0.05], "force": [-1e5, -5e4]}, "must be negative"),
        ({"displacement": [-0.1, -0.05], "force": [-1e5, 5e4]}, "forces must be negative"),
        ({"displacement": [-0.05, -0.1], "force": [-1e5, -5e4]}, "not monotone: displacement"),
        ({"displacement": [-0.1, -0.05], "force": [-5e4, -6e4]}, "not monotone: force"),
        ({"displacement": [-0.1, -0.05], "force": [-1e5, "a"]}, "must be a number"),
        ({"displacement": [-0.1, -0.05], "force": [-0.9e5, -5e4]}, "not beyond unloading"),
        ({"displacement": [-0.1, -0.05]}, "must be an object"),
    ],
)
def test_bad_curves_refused_with_one_line(loading, message):
    d = {
        "model": "elastic-linear",
        "k": 3e6,
        "envelope": {"loading": loading, "unloading": {"displacement": [-0.1, -0.05], "force": [-0.95e5, -4.5e4]}},
    }
    with pytest.raises(ExleafError, match=message) as e:
        params_from_dict(d)
    assert "\n" not in str(e.value)


def test_extrapolations_must_not_cross_and_k_must_be_steepest():
    flat_outer = {"displacement": [-0.1, -0.05], "force": [-0.99e5, -6e4]}  # outer slope 7.8e5
    steep_outer = {"displacement": [-0.1, -0.05], "force": [-0.98e5, -4e4]}  # outer slope 1.16e6
    with pytest.raises(ExleafError, match="beyond the tables"):
        Envelope.from_dict({"loading": flat_outer, "unloading": steep_outer})
    with pytest.raises(ExleafError, match="steeper than every envelope segment"):
        curved(k=1.3e6)  # k_L = 1.2e6 < k, but the outer loading segment is 1.35e6 N/m


def test_transition_and_lift_off_fields_refused_where_wrong():
    with pytest.raises(ExleafError, match="unknown transition"):
        curved("elastic-nonlinear", transition="cubic")
    with pytest.raises(ExleafError, match="needs transition_length"):
        curved("elastic-nonlinear", transition="exponential")
    with pytest.raises(ExleafError, match="transition_length must be positive"):
        curved("elastic-nonlinear", transition="exponential", transition_length=-1e-3)
    with pytest.raises(ExleafError, match="needs the elastic-nonlinear"):
        curved("elastic-linear", transition="exponential", transition_length=1e-3)
    with pytest.raises(ExleafError, match='needs transition "exponential"'):
        curved("elastic-nonlinear", transition_length=1e-3)
    with pytest.raises(ExleafError, match="lift_off must be true or false"):
        params_from_dict({"model": "elastic-linear", "k": 3e6, "k_L": 1e6, "k_UL": 8e5, "lift_off": 1})
    with pytest.raises(ExleafError, match="contradicts the envelope"):
        curved(k_L=1.0e6)


def test_secants_json_round_trip_and_default_file_unchanged():
    p = curved("elastic-nonlinear", transition="exponential", transition_length=0.004, lift_off=True)
    assert p.k_L == pytest.approx(1.2e6) and p.k_UL == pytest.approx(1.0e6)
    d = json.loads(params_to_json(p))
    assert "k_L" not in d and d["envelope"]["loading"] == LOADING and d["lift_off"] is True
    assert params_from_dict(d) == p
    plain = EPLSParams("elastic-linear", k=3e6, k_L=1e6, k_UL=8e5)
    assert set(json.loads(params_to_json(plain))) == {"model", "k", "k_L", "k_UL", "layout", "source"}


def test_layout_scales_the_curve_forces():
    p = curved()
    q = p.with_layout(TABLE_3_4["min"])
    ratio = q.k / p.k
    assert ratio > 1.2
    assert q.envelope.loading.displacement == p.envelope.loading.displacement
    np.testing.assert_allclose(q.envelope.loading.force, np.array(LOADING["force"]) * ratio, rtol=1e-14)
    np.testing.assert_allclose(q.envelope.unloading.force, np.array(UNLOADING["force"]) * ratio, rtol=1e-14)
    assert q.k_L == pytest.approx(p.k_L * ratio, rel=1e-12)


def test_curve_is_piecewise_linear_mirrored_and_extrapolated():
    c = Curve(tuple(LOADING["displacement"]), tuple(LOADING["force"]))
    assert c(-0.03) == pytest.approx(-3.0e4)
    assert c(-0.015) == pytest.approx(-1.5e4)  # segment to the origin
    assert c(-0.08) == pytest.approx(-9.3e4)  # between knots
    assert c(-0.14) == pytest.approx(-1.2e5 - 0.04 * 1.35e6)  # outer segment extended
    assert c(0.08) == -c(-0.08)  # tension mirrors compression


# -- the law ---------------------------------------------------------------------------------

KINDS = [("elastic-linear", {}), ("elastic-nonlinear", {}), ("elastic-nonlinear", {"transition": "exponential", "transition_length": 0.003})]
IDS = ["linear", "nonlinear-ramp", "nonlinear-exponential"]
PATH = [0.0, -0.12, -0.05, -0.09, -0.02, -0.11, 0.03, -0.07, -0.04, -0.13]


def band(law, x):
    a, b = law.envelopes(x)
    return np.minimum(a, b), np.maximum(a, b)


@pytest.mark.parametrize("model, kw", KINDS, ids=IDS)
def test_curved_law_is_rate_independent_and_stays_in_the_band(model, kw):
    law = EPLS(curved(model, **kw))
    coarse = piecewise_linear(PATH, fs=20.0).displacement
    n = len(coarse)
    fine = np.interp(np.arange(4 * (n - 1) + 1) / 4.0, np.arange(n), coarse)  # 4x finer, same turns
    F_coarse, F_fine = law.simulate(coarse), law.simulate(fine)
    np.testing.assert_allclose(F_fine[::4], F_coarse, rtol=0, atol=1e-9 * np.abs(F_coarse).max())
    lo, hi = band(law, fine)
    assert np.all(F_fine >= lo - 1e-9) and np.all(F_fine <= hi + 1e-9)
    # and it does leave the envelopes: hysteresis, not a curve
    assert np.mean((F_fine > lo + 1.0) & (F_fine < hi - 1.0)) > 0.05


@pytest.mark.parametrize("model, kw", KINDS, ids=IDS)
def test_first_loading_follows_the_loading_curve_and_tension_mirrors_compression(model, kw):
    law = EPLS(curved(model, **kw))
    x = piecewise_linear(PATH, fs=20.0).displacement
    F = law.simulate(x)
    n = int(np.argmax(np.diff(x) > 0))  # the first turning point, at -0.12
    np.testing.assert_allclose(F[: n + 1], law.envelopes(x[: n + 1])[0], rtol=1e-12)
    np.testing.assert_array_equal(law.simulate(-x), -F)


def test_unloading_through_zero_heads_for_the_loading_line_in_both_formulations():
    """Issue 12 item 5: load to -20 mm, go to +10 mm: k_L·x = 10 000 N, not k_UL·x."""
    x = piecewise_linear([0.0, -0.020, 0.010], fs=200.0).displacement
    for model in ("elastic-linear", "elastic-nonlinear"):
        p = EPLSParams(model, k=3e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.88 if model == "elastic-nonlinear" else None)
        F = EPLS(p).simulate(x)
        assert F[-1] == pytest.approx(1e6 * 0.010, rel=1e-12), model
    # the exponential transition too, once the gap has decayed
    p = EPLSParams("elastic-nonlinear", k=3e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.88, transition="exponential", transition_length=0.001)
    assert EPLS(p).simulate(x)[-1] == pytest.approx(1e4, rel=1e-6)


def test_straight_curve_gives_the_seed_lines():
    lines = EPLSParams("elastic-nonlinear", k=3e6, k_L=1.2e6, k_UL=1.0e6, yield_fraction=0.85)
    env = Envelope(Curve((-0.2, -0.1, -0.05), (-2.4e5, -1.2e5, -6e4)), Curve((-0.2, -0.1), (-2e5, -1e5)))
    tab = EPLSParams("elastic-nonlinear", k=3e6, yield_fraction=0.85, envelope=env)
    x = piecewise_linear(PATH, fs=20.0).displacement
    F1, F2 = EPLS(lines).simulate(x), EPLS(tab).simulate(x)
    np.testing.assert_allclose(F2, F1, rtol=0, atol=1e-9 * np.abs(F1).max())


def test_linear_ramp_on_a_curve_is_c1_and_ends_on_the_envelope():
    law = EPLS(curved("elastic-nonlinear"))
    x_tp = -0.12
    F_tp = law.envelopes(x_tp)[0][0]
    c = law.branch_coefficients(x_tp, F_tp, 1.0)
    h = 1e-7
    slope = lambda x: (law.branch(x + h, x_tp, F_tp, 1.0) - law.branch(x - h, x_tp, F_tp, 1.0))[0] / (2 * h)  # noqa: E731
    assert slope(c.x_y + 2 * h) == pytest.approx(law.params.k, rel=1e-4)
    end = c.x_y + c.w
    s_env = (law.envelopes(end + 3 * h)[1] - law.envelopes(end + h)[1])[0] / (2 * h)
    assert slope(end - 2 * h) == pytest.approx(s_env, rel=1e-3)
    assert law.branch(end + 1e-4, x_tp, F_tp, 1.0)[0] == pytest.approx(law.envelopes(end + 1e-4)[1][0], rel=1e-12)


def test_exponential_transition_meets_the_envelope_asymptotically_and_continuously():
    lam = 0.004
    law = EPLS(curved("elastic-nonlinear", transition="exponential", transition_length=lam))
    x_tp = -0.12
    F_tp = law.envelopes(x_tp)[0][0]
    c = law.branch_coefficients(x_tp, F_tp, 1.0)
    assert c.g > 0
    # continuous at yield
    assert law.branch(c.x_y + 1e-9, x_tp, F_tp, 1.0)[0] == pytest.approx(c.F_y, abs=1e-2)
    u = np.array([0.5, 1.5, 2.5, 3.5]) * lam
    gap = law.envelopes(c.x_y + u)[1] - law.branch(c.x_y + u, x_tp, F_tp, 1.0)
    assert np.all(gap > 0)  # never crosses the envelope
    np.testing.assert_allclose(gap[1:] / gap[:-1], np.exp(-1.0), rtol=1e-9)  # decays by e per λ
    far = c.x_y + 15 * lam
    assert law.envelopes(far)[1][0] - law.branch(far, x_tp, F_tp, 1.0)[0] < 1e-6 * c.g


@pytest.mark.parametrize("model, kw", KINDS, ids=IDS)
def test_energy_per_cycle_equals_the_loop_area(model, kw):
    law = EPLS(curved(model, **kw))
    turns = [0.0, -0.11] + [-0.03, -0.11] * 3
    x = piecewise_linear(turns, fs=400.0, rate=0.005).displacement
    E_metric = dissipated_energy_per_cycle(x, law.simulate(x))
    # independent: integrate each branch of the law (x -> F along it) with adaptive quadrature
    s = law.initial_state(0.0)
    areas = []
    for a, b in zip(turns[1:], turns[2:]):
        _, s = law.force(a, s)
        _, s = law.force(a + 1e-12 * np.sign(b - a), s)  # reverse: the branch leaves (a, F(a))
        x_tp, F_tp, d = s[2], s[3], s[4]
        areas.append(quad(lambda v: law.branch(v, x_tp, F_tp, d)[0], a, b, limit=200, epsabs=1e-9)[0])
        _, s = law.force(b, s)
    cycles = [areas[i] + areas[i + 1] for i in range(0, len(areas) - 1, 2)]
    assert E_metric > 0
    assert E_metric == pytest.approx(np.mean(cycles), rel=1e-4)


def test_lift_off_carries_no_tension_and_keeps_the_history():
    path = [0.0, -0.06, 0.02, -0.08, 0.01, -0.05]
    x = piecewise_linear(path, fs=50.0).displacement
    for model in ("elastic-linear", "elastic-nonlinear"):
        free = EPLS(curved(model)).simulate(x)
        lifted = EPLS(curved(model, lift_off=True)).simulate(x)
        assert np.all(lifted[x > 0] == 0.0) and np.any(free[x > 0] > 1e3)
        np.testing.assert_array_equal(lifted[x <= 0], free[x <= 0])
        law = EPLS(curved(model, lift_off=True))
        s = law.initial_state(x[0])
        pointwise = []
        for v in x:
            F, s = law.force(v, s)
            pointwise.append(F)
        np.testing.assert_array_equal(pointwise, lifted)


# -- exleaf envelope: tabulated curves to a parameter file -----------------------------------


def test_envelope_command_turns_tabulated_curves_into_a_parameter_file(tmp_path, capsys):
    csv = tmp_path / "curves.csv"
    rows = ["displacement,loading_force,unloading_force", "0,0,0"] + [
        f"{x},{fl},{fu}" for x, fl, fu in zip(X[::-1], LOADING["force"][::-1], UNLOADING["force"][::-1])
    ]
    csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "p.json"
    assert main(["envelope", str(csv), "-k", "3e6", "--yield-fraction", "0.85", "--transition-length", "0.004", "--lift-off", "-o", str(out)]) == 0
    p = load_params(out)
    assert p == curved("elastic-nonlinear", transition="exponential", transition_length=0.004, lift_off=True, source=f"tabulated curves from {csv}")
    # a non-monotone table gets one clear line and exit status 2
    csv.write_text("displacement,loading_force,unloading_force\n-0.1,-1e5,-8e4\n-0.05,-1.1e5,-4e4\n")
    assert main(["envelope", str(csv), "-k", "3e6"]) == 2
    err = capsys.readouterr().err.strip()
    assert "not monotone" in err and "\n" not in err


def test_progressive_aside_spring_stiffens_and_logs_at_any_rate():
    clean, F = aside_record("progressive", "outer", noise=False, fs=2.0)
    assert len(F) == 81 and np.all(np.diff(clean.time) == 0.5)
    params, (x_min, x_max), _ = ASIDE_SPRINGS["progressive"]
    for k, c in ((params.k_L, params.c_L), (params.k_UL, params.c_UL)):  # E = k·x + c·x·|x|
        assert 1.3 < (k + 2 * c * abs(x_min)) / (k + 2 * c * abs(x_max)) < 1.5
    # the record shows it: secant stiffness on the outer loop's far loading half vs near half
    dense, F_dense = aside_record("progressive", "outer", noise=False)
    far, near = dense.displacement < -0.095, np.abs(dense.displacement + 0.06) < 0.005
    assert np.mean(F_dense[far] / dense.displacement[far]) > 1.1 * np.mean(F_dense[near] / dense.displacement[near])
    noisy, F_noisy = aside_record("progressive", "random", fs=2.0)
    quiet, F_quiet = aside_record("progressive", "random", noise=False, fs=2.0)
    assert 30.0 < np.std(F_noisy - F_quiet) < 70.0 and np.ptp(noisy.displacement - quiet.displacement) > 0


def test_secants_are_taken_at_one_depth():
    """A deeper unloading table of a progressive spring must not look stiffer than loading."""
    env = Envelope(
        Curve((-0.06, -0.02), (-7.0e4, -2.0e4)),  # secant 1.167e6 at -60 mm
        Curve((-0.12, -0.05, -0.02), (-1.41e5, -5.5e4, -1.8e4)),
    )  # 1.175e6 at -120 mm
    p = EPLSParams("elastic-linear", k=3e6, envelope=env)
    assert p.k_L == pytest.approx(env.loading(-0.12) / -0.12) and p.k_L > p.k_UL
