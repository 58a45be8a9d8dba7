"""The tabulated exponential law (Fancher et al., SAE 800905): parameters refused with one line,
the closed form and the integrated form against their analytical solutions, loop area, rate
independence, the parameter file through the registry, and its identification."""

import json
import math

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.laws.fancher import Fancher, FancherParams, Table
from exleaf.laws.registry import law_from_dict, load_law, make_law

X = (-0.12, -0.08, -0.04, 0.0)
LOADING = Table(X, (-1.32e5, -8.6e4, -4.2e4, -2.0e3), "loading")
UNLOADING = Table(X, (-1.22e5, -7.8e4, -3.7e4, 1.0e3), "unloading")


def straight(slope_L=1.0e6, slope_U=0.9e6, gap0=3.0e3, beta=0.004, approach="closed-form"):
    """Straight tables over -150..-5 mm: ``E_L = slope_L·x − gap0/2``, ``E_U = slope_U·x + gap0/2``."""
    x = (-0.15, -0.005)
    return FancherParams(
        Table(x, tuple(slope_L * v - gap0 / 2 for v in x), "loading"), Table(x, tuple(slope_U * v + gap0 / 2 for v in x), "unloading"), beta, approach
    )


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Table((-0.1, -0.05, -0.06), (-3.0, -2.0, -1.0), "loading"), "loading table is not monotone: displacement"),
        (lambda: Table((-0.1, -0.05), (-1.0, -2.0), "unloading"), "unloading table is not monotone: force"),
        (lambda: Table((-0.1,), (-1.0,), "loading"), "at least 2 points"),
        (lambda: Table((-0.1, float("nan")), (-2.0, -1.0), "loading"), "non-finite"),
        (lambda: Table((-0.1, 0.0, 0.1), (-2.0, -1.0), "loading"), "lengths differ"),
        (lambda: FancherParams(UNLOADING, LOADING, 0.004), "loading table above the unloading table"),
        (lambda: FancherParams(LOADING, UNLOADING, 0.0), "beta must be positive"),
        (lambda: FancherParams(LOADING, UNLOADING, float("inf")), "beta must be a finite number"),
        (lambda: FancherParams(LOADING, UNLOADING, 0.004, "exact"), "unknown approach"),
        (lambda: FancherParams(LOADING, LOADING, 0.004), "coincide"),
    ],
)
def test_bad_parameters_are_refused_with_one_line_naming_the_problem(make, message):
    with pytest.raises(ExleafError, match=message) as e:
        make()
    assert "\n" not in str(e.value)


def test_parameter_file_refuses_unknown_and_missing_keys():
    d = FancherParams(LOADING, UNLOADING, 0.004).to_dict()
    with pytest.raises(ExleafError, match="unknown parameter key"):
        law_from_dict(dict(d, k=1e6))
    with pytest.raises(ExleafError, match="lack beta"):
        law_from_dict({k: v for k, v in d.items() if k != "beta"})
    with pytest.raises(ExleafError, match="loading table must be an object"):
        law_from_dict(dict(d, tables={"loading": [1, 2], "unloading": d["tables"]["unloading"]}))


@pytest.mark.parametrize("approach", ["closed-form", "integrated"])
def test_parameter_file_round_trips_through_the_registry(tmp_path, approach):
    p = FancherParams(LOADING, UNLOADING, 0.003, approach, source="test")
    path = tmp_path / "fancher.json"
    path.write_text(p.to_json(extra={"fit": {"nrmse": 0.01}}))
    assert json.loads(path.read_text())["model"] == "fancher"
    law = load_law(path)
    assert isinstance(law, Fancher) and law.params == p
    x = -0.06 + 0.05 * np.sin(np.linspace(0.0, 12.0, 500))
    np.testing.assert_array_equal(law.simulate(x), make_law(p).simulate(x))
    from exleaf.params import Layout

    with pytest.raises(ExleafError, match="cannot be moved"):
        load_law(path, layout=Layout(0.43, 0.398))


def from_turning_point(law, x_tp, F_tp, path):
    """The law from a turning point reached while loading (``d = −1``), along ``path``."""
    return law.simulate(np.concatenate(([x_tp], path)), state=[x_tp, F_tp, x_tp, F_tp, -1.0])[1:]


def test_closed_form_is_fanchers_formula_and_the_integrated_form_lags_by_s_beta():
    """From a turning point on straight tables: the closed form's gap decays as exp(−u/β); the
    integrated form's lag solves dF/du = (E − F)/β, which differs from it by
    d·s·β·(1 − exp(−u/β)) (s the slope of the table ahead, d = +1 here)."""
    beta, s = 0.004, 0.9e6
    closed, integrated = Fancher(straight(beta=beta)), Fancher(straight(beta=beta, approach="integrated"))
    x_tp, F_tp = -0.09, -0.09 * 1.0e6 - 1.5e3 + 200.0  # a little inside the band
    path = x_tp + np.linspace(0.0, 0.05, 201)[1:]
    u = path - x_tp
    E_U = s * path + 1.5e3
    gap = F_tp - (s * x_tp + 1.5e3)
    F_closed = from_turning_point(closed, x_tp, F_tp, path)
    F_integrated = from_turning_point(integrated, x_tp, F_tp, path)
    np.testing.assert_allclose(F_closed, E_U + gap * np.exp(-u / beta), rtol=0, atol=1e-9 * 1e5)
    np.testing.assert_allclose(F_closed - F_integrated, s * beta * (1.0 - np.exp(-u / beta)), rtol=0, atol=1e-9 * 1e5)
    # far from the turning point the integrated force runs s·β inside the table
    assert abs((E_U[-1] - F_integrated[-1]) - s * beta) < 1e-4 * s * beta  # e^(-12.5) of the gap left


@pytest.mark.parametrize("approach", ["closed-form", "integrated"])
def test_force_does_not_depend_on_how_finely_the_path_is_sampled(approach):
    """Rate independence: samples inserted between the samples of a path (which keep its
    reversals) leave the force at the original samples as it was, across the tables' knots."""
    law = Fancher(FancherParams(LOADING, UNLOADING, 0.004, approach))
    rng = np.random.default_rng(3)
    x = rng.uniform(-0.13, 0.01, 200)
    fine = np.concatenate([np.linspace(a, b, 7)[:-1] for a, b in zip(x[:-1], x[1:])] + [x[-1:]])
    F, F_fine = law.simulate(x), law.simulate(fine)
    np.testing.assert_allclose(F_fine[::6], F, rtol=0, atol=1e-9 * np.max(np.abs(F)))
    # and sample by sample with explicit state, as a connector runs it
    s, G = law.initial_state(x[0]), []
    for xi in x:
        Fi, s = law.force(xi, s)
        G.append(Fi)
    np.testing.assert_allclose(G, F, rtol=0, atol=1e-9 * np.max(np.abs(F)))


def test_loop_area_of_a_large_cycle_on_parallel_tables():
    """Closed form on parallel tables ``g`` apart, a cycle of stroke ``L >> β``: each branch
    starts on the other table and approaches its own, so the loop's area is ``g·(L − 2β)``."""
    g, beta, L = 3.0e3, 0.004, 0.08
    law = Fancher(straight(slope_L=1.0e6, slope_U=1.0e6, gap0=g, beta=beta))
    down = np.linspace(-0.02, -0.02 - L, 40001)
    x = np.concatenate((down, down[::-1][1:], down[1:]))  # load, unload, load again
    F = law.simulate(x)
    cycle = slice(down.size - 1, 3 * down.size - 2)  # from the bottom round to the bottom
    area = abs(np.trapezoid(F[cycle], x[cycle]))
    assert area == pytest.approx(g * (L - 2.0 * beta * (1.0 - math.exp(-L / beta))), rel=1e-6)


def test_tables_are_extended_parallel_beyond_their_range():
    """Beyond the common range both tables run on with one slope (the mean of their end slopes),
    so a band that closes at the end of the tables stays closed instead of crossing."""
    x = (-0.1, -0.05, -0.01)
    L = Table(x, (-1.0e5, -4.6e4, -9.0e3), "loading")
    U = Table(x, (-0.96e5, -4.3e4, -9.0e3), "unloading")  # closed at -10 mm, steeper loading segment
    law = Fancher(FancherParams(L, U, 0.003))
    lo, hi = law.envelopes(np.array([0.02, 0.05, -0.2]))
    assert np.all(hi - lo >= 0.0)
    assert hi[0] - lo[0] == pytest.approx(0.0, abs=1e-6)
    assert (hi[2] - lo[2]) == pytest.approx(4.0e3, rel=1e-9)  # the gap at the deep end, kept


def test_identification_from_the_outer_loop_predicts_the_random_records():
    """The trailer spring (a family the identification was not developed on), noisy outer loop,
    25 s at 100 Hz: the random record within 1 % NRMSE and the outer cycle's energy within 5 %."""
    from exleaf.analysis.metrics import energy_error, nrmse
    from exleaf.experiments.trailer import trailer_record
    from exleaf.fit.fancher import identify_fancher

    sig, F_measured, _ = trailer_record("outer", seed=0)
    params, report = identify_fancher(sig.time, sig.displacement, F_measured)
    law = Fancher(params)
    assert report.model == "fancher" and report.refined and not report.at_bound
    assert report.nrmse < 0.008 and abs(report.energy_error) < 0.05
    assert params.beta == pytest.approx(0.0025, rel=0.15)
    clean, _, F_outer = trailer_record("outer", noise=False)
    assert abs(energy_error(F_outer, law.simulate(clean.displacement), clean.displacement)) < 0.05
    random_input, F_random_measured, F_random = trailer_record("random", seed=1)
    assert nrmse(F_random_measured, law.simulate(random_input.displacement)) < 0.01


def test_identification_refuses_bad_options_and_records_without_a_loop():
    from exleaf.fit.fancher import identify_fancher

    t = np.arange(100.0)
    with pytest.raises(ExleafError, match="unknown approach"):
        identify_fancher(t, np.sin(t), np.sin(t), approach="exact")
    with pytest.raises(ExleafError, match="knots"):
        identify_fancher(t, np.sin(t), np.sin(t), knots=2)
    with pytest.raises(ExleafError, match="no loop"):
        identify_fancher(t, -t, -t * 1e5)


def test_a_suspension_description_names_a_fancher_parameter_file(tmp_path):
    """``spring.params_fancher`` of a suspension (or vehicle) file gives the connector kind
    ``fancher``; a file of another model there is refused."""
    from exleaf.descriptions.suspension import connector_law, spring_mount_from_dict
    from exleaf.paths import data_dir
    from exleaf.validate import read_json_object

    folder = data_dir() / "suspension"
    block = read_json_object(folder / "multileaf_rig.json")["spring"]
    p = FancherParams(LOADING, UNLOADING, 0.004)
    (tmp_path / "tables.json").write_text(p.to_json())
    mount = spring_mount_from_dict(dict(block, params_fancher=str(tmp_path / "tables.json")), folder)
    law = connector_law(mount, "fancher")
    assert isinstance(law, Fancher) and law.params == p
    with pytest.raises(ExleafError, match="connector 'fancher' needs Fancher parameters"):
        connector_law(spring_mount_from_dict(block, folder), "fancher")
    (tmp_path / "epls.json").write_text(json.dumps({"model": "linear", "k": 1e6}))
    with pytest.raises(ExleafError, match="must be a Fancher parameter file"):
        spring_mount_from_dict(dict(block, params_fancher=str(tmp_path / "epls.json")), folder)
