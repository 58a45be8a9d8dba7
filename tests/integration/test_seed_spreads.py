"""The five-seed spreads of studies 04 and 05 (issue 16): the study path against the library's
``seed_spread`` and the connectors the tables report, the figure, the compiled connectors' cost."""

import dataclasses

import numpy as np
import pytest

from exleaf.analysis.metrics import nrmse
from exleaf.errors import ExleafError
from exleaf.experiments import suspension
from exleaf.experiments.networks import RATE_INDEPENDENT, VELOCITY, Config, all_loops_model, run
from exleaf.experiments.networks.records import measured_records
from exleaf.experiments.networks.spread import ASIDE_CASES, aside_records
from exleaf.experiments.seeds import TARGET_NRMSE, spread_table
from exleaf.fit.training import FIVE_SEEDS, TrainingOptions, auto_reversal_tolerance, seed_spread
from exleaf.paths import results_dir
from exleaf.studykit.figures import seed_spread_figure
from exleaf.studykit.pages import StudyOutput

FAST = TrainingOptions(restarts=1, max_epochs=40)
SMALL = Config(experiments=("seed_spread",), spread_networks=(RATE_INDEPENDENT,), spread_seeds=(0, 3), restarts=1, max_epochs=40)


@pytest.fixture(scope="module")
def networks_spread():
    return run(SMALL).metrics["seed_spread"]


def test_seed_spread_on_an_aside_spring_gives_five_finite_errors():
    recs = aside_records(ASIDE_CASES[0])
    # 1 Hz: a reversal has a handful of samples
    assert 5 <= recs["outer"].time.size / 4 <= 14
    spread = seed_spread(
        [recs["outer"], recs["signal1"]], recs["random"], options=FAST, kind="rate-independent", architecture="3-5-1", reversal_tolerance="auto"
    )
    assert list(spread) == list(FIVE_SEEDS)
    assert all(np.isfinite(e) and 0 < e < 1 for e in spread.values())


def test_study_path_spread_is_the_library_spread_of_the_studys_network(networks_spread):
    recs, _ = measured_records("multileaf_normal")
    case = networks_spread["cases"][f"multileaf_normal: {RATE_INDEPENDENT}"]
    tol = auto_reversal_tolerance([recs["outer"], recs["signal1"]])
    direct = seed_spread(
        [recs["outer"], recs["signal1"]],
        recs["random"],
        seeds=(0, 3),
        options=SMALL.options,
        kind="rate-independent",
        architecture="3-15-1",
        reversal_tolerance=tol,
    )
    assert case["nrmse_by_seed"] == {str(s): pytest.approx(e, rel=1e-12) for s, e in direct.items()}
    # seed 0 is the network the study's other tables judge
    law = all_loops_model(RATE_INDEPENDENT, recs, SMALL.options, tol, None)
    assert case["nrmse_by_seed"]["0"] == pytest.approx(
        nrmse(recs["random"].force, law.simulate(recs["random"].displacement, recs["random"].time)), rel=1e-12
    )
    assert case["worst"] == max(case["nrmse_by_seed"].values())
    assert case["target"] and case["every_seed_within_target"] == (case["worst"] <= TARGET_NRMSE)


def test_aside_springs_and_epls_reference_are_in_the_spread(networks_spread, tmp_path):
    cases = networks_spread["cases"]
    assert len(cases) == 1 + len(ASIDE_CASES) and all(c["target"] for c in cases.values())
    assert all(0 < r < 1 for c in cases.values() for r in c["references"].values())
    table = spread_table(networks_spread)
    assert len(table.splitlines()) == 2 + len(cases) and "seed 3" in table
    png = seed_spread_figure(StudyOutput("seeds", tmp_path), networks_spread, "test")
    assert png.stat().st_size > 10_000


def test_the_seed_spread_needs_the_rate_independent_network():
    with pytest.raises(ExleafError, match="seed spread needs"):
        Config(spread_networks=(VELOCITY,))


@pytest.fixture(scope="module")
def suspension_run():
    config = suspension.Config(
        evaluated=("outer", "random"),
        connectors=("epls", "epls_variable", "network2"),
        network_seeds=(0, 3),
        chassis_free=False,
        reference_cache=str(results_dir() / "simplified_suspension"),
    )
    return run_suspension(config)


def run_suspension(config):
    return suspension.run(config).metrics


@pytest.mark.slow
def test_suspension_spread_seed_0_is_the_connector_in_the_suspension(suspension_run):
    m = suspension_run
    case = m["seed_spread"]["cases"]["network2"]
    assert list(case["nrmse_by_seed"]) == ["0", "3"] and case["trained_on"] == ["outer", "signal1"]
    # the law on the reference's deflection against the compiled connector in the fixed-chassis run
    assert case["nrmse_by_seed"]["0"] == pytest.approx(m["records"]["random"]["network2"]["seat_force"]["nrmse"], rel=1e-3)
    assert set(case["references"]) == {"EPLS, fixed length", "EPLS, continuous length"} and case["target"]


def test_compiled_connectors_in_the_suspension_equal_the_python_ones(suspension_run):
    cc = suspension_run["compiled_cost"]
    assert set(cc) == {"epls", "network2", "network_over_epls_compiled", "solver_step_s"}
    assert cc["solver_step_s"] == {str(n): pytest.approx(0.05 / n) for n in suspension.COST_STEPS_PER_SAMPLE}
    for kind in ("epls", "network2"):
        assert cc[kind]["max_force_difference"] < 1e-9
        assert all(c > 0 for by_engine in cc[kind]["cost_s_per_s"].values() for c in by_engine.values())


def test_suspension_stage_runs_no_spread_and_no_compiled_cost():
    config = dataclasses.replace(suspension.STAGE_CONFIG, reference_cache=str(results_dir() / "simplified_suspension"))
    m = run_suspension(config)
    assert "seed_spread" not in m and "compiled_cost" not in m
