"""Study 00's experiment: every fit variant identified from an outer loop, checked on a random
record, with the fit reports' warnings."""

import re

import numpy as np
import pandas as pd
import pytest

from exleaf.errors import ExleafError
from exleaf.experiments import identification, load_record
from exleaf.fit.auto import CANDIDATES


@pytest.fixture(scope="module")
def rig_run():
    config = identification.Config(models=("elastic-linear", "elastic-linear-curve"), rig_springs=("parabolic",), closest=False)
    return identification.run(config)


def test_curved_envelopes_give_the_parabolic_outer_loop_its_dissipated_energy(rig_run):
    lines, curves = (rig_run.metrics["parabolic"][v]["outer_fit"] for v in ("elastic-linear", "elastic-linear-curve"))
    # lines through the origin read the stiffening as hysteresis (issue 12): far too much energy
    assert lines["energy_error"] > 0.3
    assert abs(curves["energy_error"]) < 0.1 and curves["nrmse"] <= 0.015
    assert rig_run.metrics["parabolic"]["elastic-linear-curve"]["random"]["nrmse"] < lines["nrmse"] + 0.01


def test_run_covers_the_aside_springs_and_lists_each_fits_warnings(rig_run):
    assert set(rig_run.metrics) == {"multileaf-like", "parabolic-like", "progressive", "parabolic"}
    assert "params_progressive_elastic-linear-curve.json" in rig_run.texts
    warnings = rig_run.tables["warnings"]
    assert list(warnings.columns) == ["spring", "variant", "warning"]
    assert set(warnings["variant"]) <= {"elastic-linear", "elastic-linear-curve"}
    assert all("bound" in w or "not determined" in w for w in warnings["warning"])


def test_identify_variant_takes_the_variants_options_and_refuses_an_unknown_one():
    df = load_record("multileaf_normal_outer")
    t, x, F = (df[c].to_numpy() for c in ("time", "displacement", "force"))
    params, report = identification.identify_variant(t, x, F, "elastic-nonlinear-exp")
    assert params.model == "elastic-nonlinear" and report.transition == "exponential"
    assert np.isfinite(report.energy_error)
    with pytest.raises(ExleafError, match="unknown fit variant 'elastic-cubic'; known: elastic-linear"):
        identification.identify_variant(t, x, F, "elastic-cubic")


#: A spring's line of study 00's page on what the data chain and ``--model auto`` pick.
PICK_LINE = re.compile(r"^- (\S+): the data chain picked \*\*(\S+)\*\* \(([^:]+): .*would pick (\S+) \(", re.M)


def assert_closest_law_checks_every_law_kind_on_every_rig_record(table: pd.DataFrame, page: str):
    """Study 00's closest-law table (``closest_law.csv``) and its page's picks, as its run writes
    them (study 00 is run in ``test_newcomer.py``, which calls this)."""
    springs = list(dict.fromkeys(table["spring"]))
    assert springs == list(identification.Config().rig_springs)
    assert set(table["record"]) == set(identification.CLOSEST_RECORDS)
    assert list(dict.fromkeys(table["law"])) == ["EPLS, vehicle file", "EPLS, from the outer loop", "Masing", "Fancher", "native friction spring"]
    assert len(table) == 15 * len(springs) and np.all(np.isfinite(table["nrmse"]))
    # the vehicle file is the data chain's pick, the variant best_epls takes on the outer loop: the same law as
    # that row, and it beats the native friction spring on NRMSE and energy on every rig record
    for _, g in table.groupby(["spring", "record"]):
        by = g.set_index("law")
        file, best, friction = (by.loc[k] for k in ("EPLS, vehicle file", "EPLS, from the outer loop", "native friction spring"))
        assert file.nrmse == pytest.approx(best.nrmse, rel=1e-6) and file.energy_error == pytest.approx(best.energy_error, rel=1e-6, abs=1e-9)
        assert file.nrmse < friction.nrmse and abs(file.energy_error) < abs(friction.energy_error)
    picks = PICK_LINE.findall(page)
    assert [p[0] for p in picks] == springs
    for spring, vehicle_file, by, winner in picks:
        outer = table[(table.spring == spring) & (table.record == "outer")].set_index("law")
        assert winner in CANDIDATES and vehicle_file == outer.detail["EPLS, from the outer loop"] and "best_epls" in by
