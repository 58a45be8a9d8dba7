"""The suspension rung (exleaf.experiments.suspension): the study's run.  The campaign stage (its leaf
stack run afresh) is checked against the study's path on the ladder's run (``test_experiments_stages.py``)."""

import dataclasses
import json

import numpy as np
import pytest

from exleaf.analysis.metrics import nrmse
from exleaf.errors import ExleafError
from exleaf.experiments.suspension import STAGE_CONFIG, Config, run
from exleaf.laws.friction import ExudynFriction, FrictionParams
from exleaf.paths import results_dir

CACHE = results_dir() / "simplified_suspension"


@pytest.fixture(scope="module")
def study_path():
    """The stage's case as the study runs it, with the native friction spring beside the linear
    baseline: the leaf stack read from the study's cache when there."""
    return run(dataclasses.replace(STAGE_CONFIG, connectors=("epls", "linear", "exudyn-friction"), reference_cache=str(CACHE)))


def test_hanger_vertical_forces_carry_the_seat_force(study_path):
    frames = study_path.curves["frames"]["outer"]
    for kind in ("epls", "linear", "exudyn-friction"):
        df = frames[kind]
        np.testing.assert_allclose(
            df["front_vertical"] + df["rear_vertical"], -df["seat_force"], rtol=1e-6, atol=1e-6 * np.ptp(df["seat_force"]), err_msg=kind
        )
    assert set(study_path.texts) == {"params_epls.json", "params_linear.json", "params_exudyn-friction.json"}
    # a reference run afresh comes back as a table for the caller to cache; a cached one does not
    assert ("reference_outer" in study_path.tables) != (CACHE / "reference_outer.csv").is_file()


def test_the_native_friction_baseline_runs_its_law_and_beats_the_linear_one_on_the_loop(study_path):
    """Exudyn's own friction connector in the suspension follows the core friction law on the seat
    deflection it ran (the native re-sticks a step late: module notes of
    exleaf.exudyn.friction_connector), and on the hysteretic outer loop it is closer to the leaf
    stack than the linear spring-damper, EPLS closer still."""
    df = study_path.curves["frames"]["outer"]["exudyn-friction"]
    law = ExudynFriction(FrictionParams.from_dict(json.loads(study_path.texts["params_exudyn-friction.json"])))
    assert nrmse(law.simulate(df["seat_deflection"].to_numpy()), df["seat_force"].to_numpy()) < 0.005
    seat = {k: v["seat_force"]["nrmse"] for k, v in study_path.metrics["records"]["outer"].items()}
    assert seat["epls"] < seat["exudyn-friction"] < seat["linear"], seat


def test_bad_cases_are_clear_errors():
    with pytest.raises(ExleafError, match="unknown connector"):
        Config(connectors=("epls", "magic"))
    with pytest.raises(ExleafError, match="need the random record"):
        Config(evaluated=("outer",), chassis_free=True)


@pytest.mark.slow
def test_the_masing_connector_closes_the_chassis_free_gap():
    """Chassis free on its own mass, random record: the Masing connector's seat force is within
    4 % NRMSE of the leaf stack (measured 3.70 %) where EPLS is not (7.32 %), and it keeps the
    fixed-chassis records (random: 0.49 %).  The leaf-stack references from the study's cache."""
    m = run(
        Config(evaluated=("outer", "random"), connectors=("epls", "epls_variable", "masing", "linear"), network_seeds=(), reference_cache=str(CACHE))
    ).metrics
    free = m["chassis_free"]
    assert free["masing"]["seat_force"]["nrmse"] <= 0.04 < free["epls"]["seat_force"]["nrmse"]
    assert m["targets"]["chassis_free_seat_within_4pct"] == {
        "epls": False,
        "epls_variable": False,
        "masing": True,
        "linear": False,
        "epls_variable+friction": False,
    }
    assert m["records"]["random"]["masing"]["seat_force"]["nrmse"] < 0.01
    assert abs(free["masing"]["static_seat_deflection_mm"] - free["reference"]["static_seat_deflection_mm"]) < 0.05
