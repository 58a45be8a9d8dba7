"""The uncertainty reports' band widths and the draws' covariance source (additive columns and keys)."""

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.spread import spread_table
from exleaf.campaign.uncertainty_report import band_widths, draw_covariance


def _runs(covariance=None):
    rows = []
    for road in ("r1", "r2"):
        for i, v in enumerate((9.0, 10.0, 11.0)):
            rows.append({"source": "parameters", "law": "epls", "road": road, "admitted": True, "m": v, "draw": i, "covariance": covariance})
        for law, v in (("epls", 10.0), ("other", 12.0), ("ref", 10.5 if road == "r1" else 20.0)):
            rows.append({"source": "law", "law": law, "road": road, "admitted": True, "m": v, "draw": -1, "covariance": None})
    return pd.DataFrame(rows)


def test_band_widths_are_relative_to_the_band_median_and_the_miss_offset_is_the_reference_outside():
    summary, cover = spread_table(_runs(), "epls", "ref", ["m"])
    table, widths = band_widths(summary)
    assert list(table.columns[: len(summary.columns)]) == list(summary.columns)  # only added columns
    expected = (table["total_p95"] - table["total_p5"]) / table["total_median"]
    np.testing.assert_allclose(table["total_width_rel"], expected)
    assert widths["total"] == pytest.approx(float(np.median(expected)))
    assert list(table["inside"]) == [True, False]
    assert widths["miss_offset"] == pytest.approx(20.0 / table["total_median"].iloc[1] - 1.0)


def test_the_draws_covariance_source_defaults_to_the_white_one():
    assert draw_covariance(_runs()) == ["fit"]
    assert draw_covariance(_runs("records")) == ["records"]
    assert draw_covariance(_runs().drop(columns="covariance")) == ["fit"]
