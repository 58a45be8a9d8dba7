"""Every rung a campaign stage: the list, the ladder campaign, locally and on a Dask cluster."""

import dataclasses
import importlib.util
from pathlib import Path

import pandas as pd
import pytest
import tomllib

from exleaf.campaign import VOLATILE_COLUMNS, ResultStore, expand, load_campaign, run_campaign
from exleaf.campaign.stages import STAGES, ImportedStage
from exleaf.cli import main
from exleaf.errors import ExleafError
from exleaf.paths import data_dir, repo_root, results_dir

LADDER = ("spring-only", "layouts", "hanger", "suspension", "vehicle", "networks", "uncertainty", "uncertainty-leafstack")


def test_campaign_stages_lists_the_ladder_one_name_a_line(capsys):
    assert main(["campaign", "stages"]) == 0
    assert capsys.readouterr().out.splitlines() == list(LADDER)
    assert main(["campaign", "stages", "--verbose"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].startswith("layouts: ") and "layout_law = eq3.8|effective-length|clamped-stack (default eq3.8)" in lines[1]


def test_every_rung_is_an_experiment_stage_imported_only_when_it_runs():
    for name in LADDER:
        run = STAGES[name].run
        assert isinstance(run, ImportedStage)
        assert run.path == f"exleaf.experiments.{name.replace('-', '_')}:stage"


def test_a_stage_without_its_module_fails_with_one_line():
    with pytest.raises(ExleafError, match="stage function exleaf.experiments.nowhere:stage is not available"):
        ImportedStage("exleaf.experiments.nowhere:stage")({})


def test_the_ladder_campaign_has_a_run_of_every_rung():
    plan = expand(load_campaign(repo_root() / "campaigns" / "ladder.toml"))
    assert {r.spec["stage"] for r in plan.runs if r.task == "evaluate"} == set(LADDER)


def available_ladder(folder: Path, leave_out=()) -> Path:
    """campaigns/ladder.toml without the rungs whose experiment module is not there (yet), nor the
    stages of ``leave_out``."""
    text = (repo_root() / "campaigns" / "ladder.toml").read_text()
    head, *groups = text.split("[[runs]]")
    stages = [tomllib.loads(g)["stage"] for g in groups]
    keep = [g for g, s in zip(groups, stages) if s not in leave_out and importlib.util.find_spec(STAGES[s].run.path.partition(":")[0])]
    assert len(keep) >= 3
    path = folder / "ladder.toml"
    path.write_text(head.replace('records = "../data/rig"', f'records = "{data_dir() / "rig"}"') + "".join("[[runs]]" + g for g in keep))
    return path


def deterministic(table: pd.DataFrame) -> pd.DataFrame:
    """A result table without its volatile columns, nor the columns no row fills, in run order."""
    table = table.drop(columns=list(VOLATILE_COLUMNS), errors="ignore").dropna(axis=1, how="all")
    return table.sort_values("run_id").reset_index(drop=True)


#: The two rungs that run a leaf stack or the truck (most of the ladder's cost); the Dask run leaves
#: them out, and their rows are compared with their study paths here instead.
HEAVY = ("suspension", "vehicle")


@pytest.mark.exudyn
@pytest.mark.slow
def test_the_ladder_runs_locally_and_on_a_dask_cluster_with_one_table(tmp_path):
    """Every rung runs as a campaign stage locally; on a Dask cluster the rungs but the two heavy
    ones give the same rows (Dask equality of whole campaigns: ``test_campaign_exec.py`` and
    ``test_experiments_uncertainty.py``); the two heavy rungs' rows (the leaf stack run afresh,
    the truck on its bump) are their studies' paths."""
    pytest.importorskip("distributed")
    local = run_campaign(available_ladder(tmp_path), tmp_path / "local", workers=2, progress=False)
    assert local["failed"] == 0
    (tmp_path / "subset").mkdir()
    subset = available_ladder(tmp_path / "subset", leave_out=HEAVY)
    dask = run_campaign(subset, tmp_path / "dask", workers=2, scheduler="local", progress=False, report=False)
    assert dask["failed"] == 0 and dask["session"]["executor"].startswith("dask local cluster")
    store = ResultStore(tmp_path / "local")
    a, b = deterministic(store.table()), deterministic(ResultStore(tmp_path / "dask").table())
    assert set(b["stage"]) == set(a["stage"]) - set(HEAVY) and len(b) >= 10
    pd.testing.assert_frame_equal(deterministic(a[a["run_id"].isin(b["run_id"])]), b)
    runs = a[a["task"] == "evaluate"]
    assert set(runs["stage"]) == set(LADDER)
    assert (runs[runs["stage"] != "vehicle"]["nrmse"] > 0).all()  # the vehicle rung has no reference force
    heavy = {s: store.result(runs[runs["stage"] == s]["run_id"].item()) for s in HEAVY}
    suspension_rung_is_its_study_path(heavy["suspension"])
    vehicle_rung_is_its_study_path(heavy["vehicle"])


def suspension_rung_is_its_study_path(result: dict):
    """The suspension rung (its leaf stack run afresh) against the study's path on the leaf stack of
    the study's cache."""
    from exleaf.experiments import suspension

    cache = results_dir() / "simplified_suspension"
    study = suspension.run(dataclasses.replace(suspension.STAGE_CONFIG, reference_cache=str(cache)))
    outer, metrics = study.metrics["records"]["outer"], result["metrics"]
    for kind in ("epls", "linear"):
        for signal in ("seat_force", "front_vertical", "rear_vertical", "front_longitudinal"):
            # the fresh and the cached leaf stack agree within 1e-5 of the force range, so an
            # NRMSE (a fraction of that range) can move by that much, however small it is
            assert metrics[f"{kind}_{signal}_nrmse"] == pytest.approx(outer[kind][signal]["nrmse"], rel=1e-5, abs=1e-5)
    # EPLS is the better connector on the loop it was fitted to
    assert metrics["nrmse"] < metrics["linear_seat_force_nrmse"] < 0.1
    # the trace: every sample of the loop, fewer than the campaign's trace_points
    assert len(result["trace"]["time"]) == result["row"]["n_samples"] == len(study.curves["frames"]["outer"]["reference"])


def vehicle_rung_is_its_study_path(result: dict):
    """The vehicle rung against the study's path with the compiled EPLS on the same bump."""
    from exleaf.experiments import vehicle

    study = vehicle.run(dataclasses.replace(vehicle.STAGE_CONFIG, connectors=("epls/compiled",)))
    metrics = result["metrics"]
    assert metrics["epls_compiled_a_w"] == pytest.approx(study.metrics["runs"]["bump 10 m/s"]["epls/compiled"]["a_w"], rel=1e-9)
    assert 0.5 < metrics["a_w_linear_over_epls"] < 2.0
    assert metrics["epls_compiled_del_rear"] > 0 and len(result["trace"]["time"]) == 200  # the campaign's trace_points


def test_report_best_model_skips_a_stage_without_nrmse():
    from exleaf.campaign.report import _best

    ev = pd.DataFrame(
        {
            "stage": ["spring-only", "spring-only", "vehicle"],
            "spring": ["multileaf"] * 3,
            "layout": ["normal"] * 3,
            "signal": ["outer"] * 3,
            "model": ["linear", "elastic-linear", "x"],
            "nrmse": [0.05, 0.03, float("nan")],
            "peak_error": [0.1, 0.2, float("nan")],
        }
    )
    best = _best(ev)
    assert best.to_dict("records") == [
        {
            "stage": "spring-only",
            "spring": "multileaf",
            "layout": "normal",
            "signal": "outer",
            "model": "elastic-linear",
            "nrmse": 0.03,
            "peak_error": 0.2,
        }
    ]


def test_the_uncertainty_stages_offer_the_laws_and_covariances_their_experiments_know():
    # the stage table keeps its own lists (reading the campaign file imports no experiment);
    # they must be the experiments' own
    from exleaf.experiments.uncertainty import LAWS
    from exleaf.fit.covariance import COVARIANCE_KINDS

    for name in ("uncertainty", "uncertainty-leafstack"):
        options = STAGES[name].options
        assert tuple(options["law"][0]) == tuple(LAWS)
        assert tuple(options["covariance"][0]) == COVARIANCE_KINDS
