"""Every rung a campaign stage: the list, the ladder campaign, locally and on a Dask cluster."""

import importlib.util
from pathlib import Path

import pandas as pd
import pytest
import tomllib

from exleaf.campaign import VOLATILE_COLUMNS, ResultStore, expand, load_campaign, run_campaign
from exleaf.campaign.stages import STAGES, ImportedStage
from exleaf.cli import main
from exleaf.errors import ExleafError
from exleaf.paths import data_dir, repo_root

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


def available_ladder(folder: Path) -> Path:
    """campaigns/ladder.toml without the rungs whose experiment module is not there (yet)."""
    text = (repo_root() / "campaigns" / "ladder.toml").read_text()
    head, *groups = text.split("[[runs]]")
    keep = [g for g in groups if importlib.util.find_spec(STAGES[tomllib.loads(g)["stage"]].run.path.partition(":")[0])]
    assert len(keep) >= 3
    path = folder / "ladder.toml"
    path.write_text(head.replace('records = "../data/rig"', f'records = "{data_dir() / "rig"}"') + "".join("[[runs]]" + g for g in keep))
    return path


@pytest.mark.exudyn
@pytest.mark.slow
def test_the_ladder_runs_locally_and_on_a_dask_cluster_with_one_table(tmp_path):
    pytest.importorskip("distributed")
    path = available_ladder(tmp_path)
    local = run_campaign(path, tmp_path / "local", workers=2, progress=False)
    assert local["failed"] == 0
    dask = run_campaign(path, tmp_path / "dask", workers=2, scheduler="local", progress=False, report=False)
    assert dask["failed"] == 0 and dask["session"]["executor"].startswith("dask local cluster")
    a, b = (ResultStore(tmp_path / f).table().drop(columns=list(VOLATILE_COLUMNS)) for f in ("local", "dask"))
    pd.testing.assert_frame_equal(a, b)
    runs = a[a["task"] == "evaluate"]
    assert set(runs["stage"]) == set(LADDER)
    assert (runs[runs["stage"] != "vehicle"]["nrmse"] > 0).all()  # the vehicle rung has no reference force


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
