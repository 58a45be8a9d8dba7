"""A sensitivity step that would push the yield fraction to 1 or beyond (issue 24 item 3: 1 of
21 runs of campaigns/spring_only_sensitivity.toml failed), and the table that divides by it."""

import math

import pytest

from exleaf.campaign.analysis import sensitivity_table
from exleaf.experiments.run_spec import physics_params, scaled


def test_a_yield_fraction_scaled_to_1_or_beyond_goes_half_way_to_1():
    assert scaled("yield_fraction", 0.9938, 1.01) == pytest.approx(0.9969)
    assert scaled("yield_fraction", 0.9, 1.01) == pytest.approx(0.909)  # inside: as asked
    assert scaled("k", 1.0e6, 1.01) == pytest.approx(1.01e6)
    spec = {
        "inputs": {"params": {"model": "elastic-nonlinear", "k": 1.36e6, "k_L": 6.85e5, "k_UL": 5.43e5, "yield_fraction": 0.9938}},
        "factors": {"yield_fraction": 1.01},
        "layout": {"a": 0.51, "b": 0.478},
    }
    assert 0.9938 < physics_params(spec).yield_fraction < 1.0  # a valid EPLS: the run no longer fails


class Store:
    """What sensitivity_table reads of a ResultStore."""

    def __init__(self, runs):
        self.runs = runs

    def manifest(self):
        return {
            "sensitivities": [
                {
                    "label": "s",
                    "stage": "spring-only",
                    "spring": "m",
                    "layout": "normal",
                    "signal": "random",
                    "model": "elastic-nonlinear",
                    "metric": "nrmse",
                    "step": 0.01,
                    "base": "b",
                    "parameters": {"yield_fraction": {"minus": "lo", "plus": "hi"}},
                }
            ]
        }

    def result(self, run_id):
        m, p = self.runs[run_id]
        return {"status": "ok", "metrics": {"nrmse": m}, "row": {"yield_fraction": p}}


def test_the_sensitivity_divides_by_the_steps_the_runs_took():
    f0 = 0.9938
    lo, hi = f0 * 0.99, scaled("yield_fraction", f0, 1.01)
    slope = 2.0  # metric = slope * ln p, so d m / d ln p = 2 (about: relative steps)
    runs = {"b": (slope * math.log(f0), f0), "lo": (slope * math.log(lo), lo), "hi": (slope * math.log(hi), hi)}
    row = sensitivity_table(Store(runs)).iloc[0]
    assert row["d_metric_d_ln_p"] == pytest.approx(slope, rel=0.01)
    assert row["forward"] == pytest.approx(row["backward"], rel=0.01)  # with 2h the forward one was half
