"""The rig-data experiment's helpers on small cases (the full run takes minutes)."""

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.signals import outer_loop
from exleaf.experiments import rig_data
from exleaf.geometry.stack import load_spring
from exleaf.laws import EPLS
from exleaf.params import TABLE_3_4


def epls_record(params, period=10.0):
    sig = outer_loop(-0.08, -0.01, period=period, cycles=2, fs=20 / period * 10)
    return pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": EPLS(params).simulate(sig.displacement)})


def test_loop_measures_of_an_epls_loop(multileaf_linear):
    m = rig_data.loop_measures(epls_record(multileaf_linear))
    # after the unloading reversal the loop is solid (k) and ends on the unloading envelope (k_UL)
    assert m["solid_to_layered_unload"] == pytest.approx(multileaf_linear.k / multileaf_linear.k_UL, rel=0.05)
    assert 0 < m["width_relative"] < 1 and m["loop_area_J"] != 0


def test_rate_difference_is_zero_for_the_same_loop_at_another_rate(multileaf_linear):
    slow, fast = epls_record(multileaf_linear, 10.0), epls_record(multileaf_linear, 1.0)
    assert rig_data.rate_difference(slow, slow, 1.0) == 0.0
    assert rig_data.rate_difference(slow, fast, 10.0) < 1e-9
    assert rig_data.rate_difference(slow, slow.assign(force=slow["force"] * 1.1), 1.0) > 0.05


def test_clamped_stack_rows_only_for_full_contact_stacks():
    knife = {"normal": 2.0e5, "min": 3.2e5}
    lay = {"normal": TABLE_3_4["normal"], "min": TABLE_3_4["min"]}
    assert rig_data.clamped_stack_rows(load_spring("parabolic"), knife, lay, "min") == {}
    rows = rig_data.clamped_stack_rows(load_spring("multileaf"), knife, lay, "min")
    # the solid stack is stiffer than the layered one, so it predicts more stiffening
    assert rows["clamped_stack_solid_from_normal"] > rows["clamped_stack_layered_from_normal"] > knife["normal"]


def test_layout_rows_eq_3_8_from_the_reference_layout(multileaf_linear):
    lay = {"normal": TABLE_3_4["normal"], "min": TABLE_3_4["min"]}
    recs = {
        n: epls_record(multileaf_linear.with_layout(layout)).assign(front_contact_x=layout.a, rear_contact_x=-layout.b) for n, layout in lay.items()
    }
    rows = rig_data.layout_rows(load_spring("parabolic"), lay, recs, recs)
    assert rows["normal"]["error_knife_edge"] == pytest.approx(0.0, abs=1e-12)
    assert rows["min"]["error_knife_edge"] == pytest.approx(0.0, abs=0.02)  # records follow Eq. 3.8
    assert rows["min"]["front_contact_x_range_m"] == [TABLE_3_4["min"].a, TABLE_3_4["min"].a]


@pytest.mark.exudyn
def test_one_leaf_follows_eq_3_6_and_a_short_check_run():
    out = rig_data.one_leaf_check({"normal": TABLE_3_4["normal"]})
    assert abs(out["normal"]["relative_error"]) < 0.02
    df = rig_data.check_run(load_spring("multileaf"), TABLE_3_4["normal"], cycles=0.25)
    assert len(df) == 11 and np.all(df["displacement"] <= 0) and df["force"].iloc[-1] < 0
    assert {"front_contact_x", "rear_contact_x", "loaded_length"} <= set(df.columns)
