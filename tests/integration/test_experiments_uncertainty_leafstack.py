"""The uncertainty bands against the leaf stack: the corner, its coverage arithmetic, a tiny campaign."""

import json

import numpy as np
import pandas as pd
import pytest

from exleaf.campaign import run_campaign
from exleaf.descriptions.suspension import GRAVITY, static_deflection
from exleaf.errors import ExleafError
from exleaf.experiments import uncertainty_leafstack as ul
from exleaf.paths import data_dir

ROAD = "ISO-B 20 m/s"

RUNS = """
[[runs]]
name = "leaf stack"
stage = "uncertainty-leafstack"
source = "leafstack"
road = "{road}"
duration = 0.35
springs = ["multileaf"]
signals = ["outer"]
models = ["{params}/{{spring}}_epls.json"]

[[runs]]
name = "parameter draws"
stage = "uncertainty-leafstack"
source = "parameters"
draw = [0, 1]
road = "{road}"
duration = 0.35
springs = ["multileaf"]
signals = ["outer"]
models = ["{params}/{{spring}}_epls.json"]

[[runs]]
name = "laws"
stage = "uncertainty-leafstack"
source = "law"
law = ["epls", "fancher"]
road = "{road}"
duration = 0.35
springs = ["multileaf"]
signals = ["outer"]
models = ["{params}/{{spring}}_epls.json"]
"""


def test_the_corner_carries_half_the_rear_axle_load_and_its_road_starts_at_rest():
    spec = ul.corner_spec()
    v = ul._vehicle()
    assert spec.chassis.mass * GRAVITY == pytest.approx(0.5 * v.axle_load("rear"))
    assert spec.spring is v.axles["rear"].spring
    t, x = ul.excitation(ROAD, 1.0)
    assert t.size == int(ul.SAMPLE_RATE) + 1 and x[0] == 0.0 and np.ptp(x) > 1e-3
    with pytest.raises(ExleafError, match="duration"):
        ul.excitation(ROAD, 25.0)
    with pytest.raises(ExleafError, match="unknown road"):
        ul.one_run("law", "epls", -1, "bump 10 m/s", 1.0, 0, 0.05)


def constructed_runs():
    """Two roads, one metric: draws 0..4 around the nominal 10, laws at 10 and 12; the leaf stack
    at 11 on the first road (inside) and at 20 on the second (outside)."""
    rows = []
    for road, truth in (("r1", 11.0), ("r2", 20.0)):
        rows += [{"source": "parameters", "law": "epls", "road": road, "admitted": True, "a_w": 10.0 + d - 2.0} for d in range(5)]
        rows += [{"source": "law", "law": law, "road": road, "admitted": True, "a_w": v} for law, v in (("epls", 10.0), ("masing", 12.0))]
        rows += [{"source": "law", "law": "fancher", "road": road, "admitted": False, "a_w": 50.0}]
        rows += [{"source": ul.LEAFSTACK, "law": "epls", "road": road, "admitted": False, "a_w": truth}]
    return pd.DataFrame(rows)


def test_the_coverage_counts_the_leaf_stack_inside_the_band_of_draws_and_admitted_laws():
    table, cover = ul.summary(constructed_runs(), metrics=("a_w",))
    assert cover["reference"] == ul.LEAFSTACK and cover["cases"] == 2 and cover["total"] == 0.5
    assert cover["laws"] == ["epls", "masing"]  # fancher is not admitted, the leaf stack is the reference
    first = table.set_index("road").loc["r1"]
    # total band: the quantiles of {10, 12} + {-2, ..., 2}; the parameter band: of 8..12
    assert first["total_p5"] == pytest.approx(np.percentile([v + d for v in (10, 12) for d in range(-2, 3)], 5))
    assert bool(first["inside"]) and first["inside_parameters"] and first["reference_value"] == 11.0
    assert not table.set_index("road").loc["r2", "inside"]


@pytest.mark.slow
def test_a_tiny_campaign_writes_the_bands_and_the_leaf_stack_sits_where_the_laws_put_the_static_load(tmp_path):
    path = tmp_path / "tiny.toml"
    head = f'[campaign]\nname = "tiny"\nrecords = "{data_dir() / "rig"}"\ntrace_points = 0\n'
    path.write_text(head + RUNS.format(road=ROAD, params=data_dir() / "params"))
    out = run_campaign(path, tmp_path / "out", workers=1, progress=False)
    assert out["runs"] == 5 and out["failed"] == 0
    table = pd.read_csv(tmp_path / "out" / "runs.csv")
    stack = table[table["source"] == "leafstack"].iloc[0]
    # the leaf stack settled under the corner's weight against the laws' loading curves at that
    # load: the tabulated law follows the stack's record within 0.2 % NRMSE, so within 0.5 mm;
    # straight-envelope EPLS within 10 % of the sag (its loading line is the record's secant)
    weight = -ul.corner_spec().chassis.mass * GRAVITY
    fancher, _ = ul.nominal_law("fancher")
    epls, _ = ul.nominal_law("epls")
    assert stack["sag"] == pytest.approx(stack["static_deflection"])
    assert abs(stack["sag"] - static_deflection(fancher, weight)) < 5e-4
    assert abs(stack["sag"] - static_deflection(epls, weight)) < 0.1 * abs(stack["sag"])
    summary = pd.read_csv(tmp_path / "out" / "uncertainty_leafstack.csv")
    assert list(summary["metric"]) == list(ul.METRICS) and summary["reference"].eq(ul.LEAFSTACK).all()
    assert summary["laws_in_band"].eq("epls+fancher").all() and summary["n_draws"].eq(2).all()
    cover = json.loads((tmp_path / "out" / "uncertainty_leafstack_coverage.json").read_text())
    assert cover["cases"] == len(ul.METRICS) and cover["total"] == pytest.approx(summary["inside"].mean())
    assert cover["leaf_inertia"][ROAD]["rms"] == pytest.approx(stack["leaf_inertia_rms"]) and stack["leaf_inertia_rms"] > 0
    assert (summary["nominal"] > 0).all()  # the road has begun after its flat lead-in (0.25 s)
    assert (tmp_path / "out" / "figures" / "uncertainty_leafstack.png").is_file()
    assert "## Uncertainty on the leaf stack" in (tmp_path / "out" / "summary.md").read_text()
