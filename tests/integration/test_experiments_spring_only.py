"""The spring-only and layouts rungs: the study path (``run``) and the campaign path (``stage``)
are one calculation, run on the rig's records with the real solvers."""

import numpy as np
import pytest
from stage_specs import stage_spec

from exleaf.errors import ExleafError
from exleaf.experiments import layouts, load_record, spring_only
from exleaf.fit.identify import identify
from exleaf.geometry.layout_law import LayoutLaw
from exleaf.geometry.stack import load_spring
from exleaf.laws import EPLS
from exleaf.params import TABLE_3_4, Layout

pytestmark = pytest.mark.exudyn


def identified(spring, model, layout="normal"):
    ref = load_record(f"{spring}_{layout}_outer")
    return identify(ref["time"], ref["displacement"], ref["force"], model, layout=TABLE_3_4[layout])[0]


@pytest.fixture(scope="module")
def small_run():
    config = spring_only.Config(cases=(("multileaf", ("elastic-nonlinear",)),), signals=("outer", "signal1"), baselines=("linear", "exudyn-friction"))
    return spring_only.run(config)


def test_the_baselines_run_beside_epls_and_the_native_friction_spring_follows_its_law(small_run):
    """The linear spring and Exudyn's native friction spring, fitted to the same outer loop, run on
    the rig: the native connector (dynamic solver) within 1 % of the core friction law's largest
    force, the friction spring closer to the hysteretic loop than the linear one, EPLS closer still."""
    m = small_run.metrics["multileaf"]
    for sig in ("outer", "signal1"):
        assert m["exudyn-friction"][sig]["exudyn_vs_core_max_diff"] < 0.01
        assert m["linear"][sig]["exudyn_vs_core_max_diff"] < 1e-6
    assert m["elastic-nonlinear"]["outer"]["nrmse"] < m["exudyn-friction"]["outer"]["nrmse"] < m["linear"]["outer"]["nrmse"]
    assert {"params_multileaf_linear.json", "params_multileaf_exudyn-friction.json"} <= set(small_run.texts)
    with pytest.raises(ExleafError, match="unknown baseline"):
        spring_only.Config(baselines=("linear", "magic"))
    lines = spring_only.baseline_verdicts(small_run.metrics, spring_only.Config(cases=(("multileaf", ("elastic-nonlinear",)),)))
    # the seed's lines are shown for comparison, not judged
    assert len(lines) == 2 and all("of 2 records" in line and line.endswith("(for comparison)") for line in lines)


def test_spring_only_stage_gives_the_study_metrics(small_run):
    params = identified("multileaf", "elastic-nonlinear")
    for engine in ("exudyn", "core"):
        out = spring_only.stage(stage_spec("spring-only", {"engine": engine, "solver": "static"}, "multileaf", "normal", "signal1", params))
        study = small_run.metrics["multileaf"]["elastic-nonlinear"]["signal1"]
        assert out["metrics"]["nrmse"] == pytest.approx(study["nrmse"], rel=1e-9, abs=1e-12)
        assert out["metrics"]["energy_error"] == pytest.approx(study["energy_error"], rel=1e-9, abs=1e-12)
        assert out["cost_s"] > 0 and out["row"]["n_samples"] == len(load_record("multileaf_normal_signal1"))


def test_spring_only_run_connector_agrees_with_core_law_and_fits_the_outer_loop(small_run):
    m = small_run.metrics["multileaf"]["elastic-nonlinear"]
    assert set(m) == {"outer", "signal1"}
    assert all(v["exudyn_vs_core_max_diff"] < 1e-8 for v in m.values())
    assert 0 < m["outer"]["nrmse"] < 0.05  # the record it was identified from
    assert "params_multileaf_elastic-nonlinear.json" in small_run.texts
    curves = small_run.tables["curves"]
    assert set(curves["signal"]) == {"outer", "signal1"} and np.isfinite(curves["force_pred"]).all()
    fit = small_run.tables["identification"].iloc[0]
    assert 0 < fit["yield_fraction"] <= 1 and 0 < fit["yield_fraction_initial"] < 1


@pytest.fixture(scope="module")
def transition_run():
    config = spring_only.Config(cases=(("multileaf", ("elastic-linear", "elastic-nonlinear-exp")),), signals=("outer",))
    return spring_only.run(config)


def test_spring_only_run_exponential_transition_beats_the_lines_in_the_transitions(transition_run):
    m = transition_run.metrics["multileaf"]
    assert m["elastic-nonlinear-exp"]["outer"]["exudyn_vs_core_max_diff"] < 1e-8
    assert m["elastic-nonlinear-exp"]["outer"]["transition_error"] < m["elastic-linear"]["outer"]["transition_error"]
    fits = transition_run.tables["identification"].set_index("model")
    assert np.isnan(fits.loc["elastic-linear", "yield_fraction"])
    assert 0.5 < fits.loc["elastic-nonlinear-exp", "yield_fraction"] < 0.99
    assert "yield_fraction" not in fits.loc["elastic-nonlinear-exp", "at_bound"]
    # the energy per cycle of the identification record, measured and predicted, and their ratio is the metric
    e = fits.loc["elastic-nonlinear-exp"]
    assert e["energy_record"] > 0
    assert (e["energy_predicted"] - e["energy_record"]) / e["energy_record"] == pytest.approx(
        m["elastic-nonlinear-exp"]["outer"]["energy_error"], rel=1e-9
    )


def test_simulate_refuses_an_unknown_engine():
    law = EPLS(identified("multileaf", "elastic-linear"))
    with pytest.raises(ExleafError, match="engine must be one of core, exudyn"):
        spring_only.simulate(law, np.arange(3.0), np.zeros(3), engine="fmu")


@pytest.fixture(scope="module")
def layouts_run():
    return layouts.run(layouts.Config(cases=(("multileaf", ("elastic-linear",)),), layouts=("min", "normal", "pos5"), hanger_radius=None))


@pytest.mark.parametrize("law", ["eq3.8", "effective-length", "clamped-stack"])
def test_layouts_stage_gives_the_study_metrics(layouts_run, law):
    params = identified("multileaf", "elastic-linear")
    for name in ("min", "pos5"):
        out = layouts.stage(stage_spec("layouts", {"layout_law": law}, "multileaf", name, "outer", params))
        study = layouts_run.metrics["multileaf"][layouts.key("elastic-linear", law)][name]
        assert out["metrics"]["nrmse"] == pytest.approx(study["nrmse"], rel=1e-9)


def test_layouts_run_eq_3_8_is_exact_at_the_reference_and_misses_at_the_short_layout(layouts_run):
    st = layouts_run.tables["stiffness"].set_index("layout")
    assert st.loc["normal", "k_L_eq3.8"] == pytest.approx(st.loc["normal", "k_L_measured"], rel=1e-12)
    assert st.loc["min", "k_L_eq3.8"] > st.loc["normal", "k_L_eq3.8"] > st.loc["pos5", "k_L_eq3.8"]
    # the clamped stack is stiffer than Eq. 3.8 at the short layout (DESIGN.md, "Layout law")
    assert st.loc["min", "k_L_clamped-stack"] > st.loc["min", "k_L_eq3.8"]
    m = layouts_run.metrics["multileaf"]
    eq38, clamped = m["elastic-linear, eq3.8"], m["elastic-linear, clamped-stack"]
    assert clamped["min"]["nrmse"] < eq38["min"]["nrmse"]
    assert eq38["normal"]["nrmse"] == pytest.approx(clamped["normal"]["nrmse"], rel=1e-9)
    # calibrated from normal and min: those two records are fitted, pos5 is predicted
    assert m["elastic-linear, calibrated"]["pos5"]["nrmse"] < eq38["pos5"]["nrmse"]
    # more leaves reach the hangers at min: the graduated law is stiffer there than the clamp alone
    assert st.loc["min", "k_L_effective-length"] > st.loc["min", f"k_L_effective-length {layouts.CLAMP_ONLY}"]
    assert m["elastic-linear, effective-length"]["min"]["nrmse"] < m[f"elastic-linear {layouts.CLAMP_ONLY}, effective-length"]["min"]["nrmse"]


def test_layouts_stage_laws_need_the_springs_description():
    with pytest.raises(ExleafError, match="needs a stack description of spring 'nosuch'"):
        layouts.spring_law("clamped-stack", "nosuch")
    assert layouts.spring_law("effective-length", "multileaf").clamp_length == pytest.approx(0.1)
    # a graduated stack brings its leaf lengths; the tapered, tip-contact parabolic spring its
    # leaves' drawing with them
    assert layouts.spring_law("effective-length", "multileaf").leaf_half_lengths == tuple(lf.half_length for lf in load_spring("multileaf").leaves)
    assert layouts.spring_law("effective-length", "multileaf").taper is None
    tapered = layouts.spring_law("effective-length", "parabolic")
    assert tapered.leaf_half_lengths == (0.6, 0.55, 0.5, 0.45) and tapered.taper.centre_thickness == 0.0125
    # its master leaf alone stiffens faster than Eq. 3.8 towards the short layout, the shorter
    # leaves (loaded at their own tips) slower, and together they stay below it
    normal, short = Layout(0.51, 0.478), Layout(0.43, 0.398)
    shares, eq38 = layouts.master_leaf_shares("parabolic", normal, short), LayoutLaw().scale(normal, short)
    assert shares["master"] > eq38 > tapered.scale(normal, short) > shares["others"] and 0 < shares["share"] < 100
    with pytest.raises(ExleafError, match="no tapered leaves"):
        layouts.master_leaf_shares("multileaf", normal, short)
