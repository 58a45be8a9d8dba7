"""The uncertainty stage: a tiny campaign on the local pool and on a Dask cluster."""

import json

import pandas as pd
import pytest

from exleaf.campaign import VOLATILE_COLUMNS, ResultStore, run_campaign
from exleaf.experiments import uncertainty
from exleaf.paths import data_dir

RUNS = """
[[runs]]
name = "parameter draws"
stage = "uncertainty"
source = "parameters"
draw = [0, 1, 2]
road = ["ISO-B 20 m/s"]
duration = 2.0
springs = ["multileaf"]
signals = ["outer"]
models = ["{params}/{{spring}}_epls.json"]

[[runs]]
name = "laws"
stage = "uncertainty"
source = "law"
law = ["epls", "epls_variable", "masing"]
road = ["ISO-B 20 m/s"]
duration = 2.0
springs = ["multileaf"]
signals = ["outer"]
models = ["{params}/{{spring}}_epls.json"]
"""


def campaign_file(tmp_path, name="tiny"):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[campaign]\nname = "{name}"\nrecords = "{data_dir() / "rig"}"\ntrace_points = 0\n' + RUNS.format(params=data_dir() / "params"))
    return path


def deterministic(folder):
    return ResultStore(folder).table().drop(columns=list(VOLATILE_COLUMNS))


@pytest.mark.slow
def test_the_stage_on_a_tiny_case_writes_bands_shares_and_coverage(tmp_path):
    out = run_campaign(campaign_file(tmp_path), tmp_path / "local", workers=1, progress=False)
    assert out["runs"] == 6 and out["failed"] == 0
    table = deterministic(tmp_path / "local")
    draws = table[table["source"] == "parameters"]
    assert draws["law"].eq("epls").all() and draws["a_w"].nunique() == 3  # three different springs
    laws = table[table["source"] == "law"].set_index("law")
    assert laws["draw"].eq(-1).all() and laws["admitted"].all() and (laws["nrmse"] < 0.05).all()
    summary = pd.read_csv(tmp_path / "local" / "uncertainty.csv")
    assert len(summary) == len(uncertainty.METRICS) and set(summary["metric"]) == set(uncertainty.METRICS)
    assert summary["laws_in_band"].eq("epls+masing").all() and summary["reference"].eq("epls_variable").all()
    shares = summary["share_parameters"] + summary["share_laws"]
    assert ((shares - 1).abs() < 1e-9).all()
    assert (summary["total_p5"] <= summary["total_p95"]).all()
    cover = json.loads((tmp_path / "local" / "uncertainty_coverage.json").read_text())
    assert cover["cases"] == len(uncertainty.METRICS) and 0 <= cover["total"] <= 1
    assert (tmp_path / "local" / "figures" / "uncertainty.png").is_file()
    # a second run finds every result and runs nothing
    again = run_campaign(campaign_file(tmp_path), tmp_path / "local", workers=1, progress=False, report=False)
    assert again["session"]["runs"] == 0


@pytest.mark.slow
def test_a_dask_cluster_with_two_workers_gives_the_local_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    path = campaign_file(tmp_path)
    run_campaign(path, tmp_path / "local", workers=2, progress=False)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        dask = run_campaign(path, tmp_path / "dask", scheduler=cluster.scheduler_address, progress=False)
    assert dask["session"]["executor"].startswith("dask") and dask["failed"] == 0
    pd.testing.assert_frame_equal(deterministic(tmp_path / "local"), deterministic(tmp_path / "dask"))
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "local" / "uncertainty.csv"), pd.read_csv(tmp_path / "dask" / "uncertainty.csv"))
