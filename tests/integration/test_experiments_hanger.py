"""The hanger rung: the campaign stage is the study's calculation; the rig's own spans."""

import numpy as np
import pandas as pd
import pytest

from exleaf.errors import ExleafError
from exleaf.experiments import hanger

pytestmark = pytest.mark.exudyn


@pytest.fixture(scope="module")
def small_run():
    config = hanger.Config(
        springs=("multileaf",), models=("elastic-linear",), hanger_files=((0, "knife_normal"), (100, "arc_R100_normal")), allow_rig_run=False
    )
    return hanger.run(config)


def test_hanger_stage_gives_the_study_metrics(small_run):
    spec = {"spring": "multileaf", "model": {"name": "elastic-linear", "kind": "physics"}, "options": {"radius_mm": "100"}}
    out = hanger.stage(spec)
    study = small_run.metrics["multileaf"]
    for name in hanger.LENGTH_MODELS:
        assert out["metrics"][f"nrmse_{name}"] == pytest.approx(study[f"elastic-linear/{name}"]["R=100"]["nrmse"], rel=1e-9)
    assert out["metrics"]["error_reduction"] == pytest.approx(study["elastic-linear/continuous"]["R=100"]["error_reduction"], rel=1e-9)
    assert out["row"]["radius_mm"] == 100


def test_hanger_run_continuous_length_beats_the_fixed_one_where_the_length_changes(small_run):
    m = small_run.metrics["multileaf"]
    cont, fixed = m["elastic-linear/continuous"]["R=100"], m["elastic-linear/fixed"]["R=100"]
    assert cont["loaded_length_change"] > 0.02 and cont["target_applies"]
    assert cont["nrmse"] < fixed["nrmse"]
    assert cont["error_reduction"] == pytest.approx(1 - cont["nrmse"] / fixed["nrmse"])
    table = small_run.curves[("multileaf", 100)]["table"]
    assert pd.DataFrame(table).notna().all().all()
    # the rig's loaded length falls as the spring flattens on curved hangers
    x, L = table["displacement"], table["loaded_length_rig"]
    assert L[np.argmin(x)] < L[np.argmax(x)]
    assert not any(k.startswith("rig_") for k in small_run.tables)  # nothing was run now


def test_hanger_stage_needs_an_epls_model():
    with pytest.raises(ExleafError, match="needs an EPLS formulation, not 'linear'"):
        hanger.stage({"spring": "multileaf", "model": {"name": "linear"}, "options": {"radius_mm": "50"}})


def test_missing_rig_record_is_an_error_when_the_rig_may_not_run(tmp_path):
    config = hanger.Config(rig_folder=str(tmp_path), allow_rig_run=False)
    with pytest.raises(ExleafError, match="no rig record .*rig_multileaf_R50.csv"):
        hanger.get_record("multileaf", 50, None, config)
    with pytest.raises(ExleafError, match="has no multileaf_normal_outer_R50.csv"):
        hanger.get_record("multileaf", 50, tmp_path, config)


def test_rig_spans_recover_spans_that_move_linearly_with_deflection():
    x = np.concatenate([np.linspace(-0.01, -0.08, 50), np.linspace(-0.08, -0.01, 50)])
    a, b = 0.51 + 0.2 * x, 0.478 + 0.1 * x
    df = pd.DataFrame({"displacement": x, "front_contact_x": a, "rear_contact_x": -b})
    spans = hanger.rig_spans(df, n_bins=10)
    a_q, b_q = spans(np.array([-0.07, -0.03]))
    assert np.allclose(a_q, 0.51 + 0.2 * np.array([-0.07, -0.03]), atol=2e-4)
    assert np.allclose(b_q, 0.478 + 0.1 * np.array([-0.07, -0.03]), atol=1e-4)
