"""The networks rung (exleaf.experiments.networks): the study's run and the campaign stage."""

import dataclasses

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.experiments.networks import STAGE_CONFIG, Config, run, stage
from exleaf.experiments.networks.cases import frequency
from exleaf.experiments.networks.records import identify_epls, measured_records
from exleaf.laws import EPLS

SPEC = {"spring": "multileaf", "layout": {"name": "normal"}, "trace_points": 20}


@pytest.fixture(scope="module")
def staged():
    return stage(SPEC)


def test_stage_is_the_study_run_of_its_small_case(staged):
    result = run(dataclasses.replace(STAGE_CONFIG, spring="multileaf_normal"))
    oa = result.metrics["outer_vs_all"]
    assert staged["metrics"]["nrmse_all_loops_signal1"] == pytest.approx(oa["2-15-1 all loops"]["signal1"], rel=1e-6)
    assert staged["metrics"]["nrmse_outer_only_signal1"] == pytest.approx(oa["2-15-1 outer loop only"]["signal1"], rel=1e-6)
    assert set(result.tables["nrmse"]["experiment"]) == {"outer_vs_all"}


def test_stage_network_trained_on_all_loops_does_better_on_the_inner_loops(staged):
    m = staged["metrics"]
    assert m["nrmse"] == m["nrmse_all_loops_signal1"] < 0.05
    assert m["nrmse_outer_only_signal1"] > 1.5 * m["nrmse_all_loops_signal1"]
    assert staged["cost_s"] > 0 and len(staged["trace"]["predicted"]) == 20


def test_epls_error_does_not_depend_on_the_frequency_ratio():
    recs, _ = measured_records("multileaf_normal")
    assert sum(n.startswith("outer_f") for n in recs) >= 2
    params, _ = identify_epls(recs["outer"])
    rows = []
    res, curves, table = frequency(recs, rows, {"EPLS": EPLS(params)})
    errors = list(res["EPLS"].values())
    assert max(errors) - min(errors) < 0.01
    assert len(rows) == len(table) == len(errors)
    assert all(abs(c["tau"][np.argmin(c["displacement"][: len(c["tau"]) // 2 + 1])]) < 1e-12 for c in curves.values())


def test_stand_in_records_when_data_rig_has_none_but_never_for_a_user_folder(tmp_path, monkeypatch):
    (tmp_path / "data" / "rig").mkdir(parents=True)
    monkeypatch.setenv("EXLEAF_ROOT", str(tmp_path))  # a checkout whose data/rig is empty
    recs, source = measured_records("multileaf_normal")
    assert source.startswith("STAND-IN")
    assert {"outer", "signal1", "random", "outer_f2", "outer_f4", "outer_f8"} <= set(recs)
    with pytest.raises(ExleafError, match="misses multileaf_normal_outer.csv"):
        measured_records("multileaf_normal", tmp_path / "data" / "rig")  # --data: no silent stand-in


def test_unknown_experiment_is_a_clear_error():
    with pytest.raises(ExleafError, match="unknown network experiment"):
        Config(experiments=("outer_vs_all", "dreams"))
