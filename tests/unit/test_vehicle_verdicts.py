"""Study 06's target lines: each flips to missed when its figure crosses its limit."""

from __future__ import annotations

import copy

import pytest

from exleaf.experiments.vehicle_verdicts import COMPILED_TOLERANCE, vehicle_verdicts
from exleaf.geometry.leaf_stress import PEAK_LIMIT, STATIC_LIMIT
from exleaf.studykit.report import count_outcomes


def metrics():
    run = {
        "a_w": 0.5,
        "del_rear_axle_vertical_max": 8000.0,
        "del_front_axle_vertical_max": 5000.0,
        "stress": {axle: {"max": 8e8, "damage": 1e-3} for axle in ("front", "rear")},
    }
    return {
        "stress": {
            "front": {"static": 0.7 * STATIC_LIMIT, "peak": 0.8 * PEAK_LIMIT},
            "rear": {"static": 0.6 * STATIC_LIMIT, "peak": 0.9 * PEAK_LIMIT},
        },
        "parameter_files": {"a": {"equals_identification": True}, "b": {"equals_identification": True}},
        "static": {
            "front": {"inside_working_range": True, "static_deflection": -0.04},
            "rear": {"inside_working_range": True, "static_deflection": -0.038},
        },
        "step_check": {"h_s": [0.005, 0.0025], "a_w": [1.0, 1.001], "del_rear_axle_vertical_max": [1.0e4, 1.002e4]},
        "runs": {"road": {f"{law}/{kind}": copy.deepcopy(run) for law in ("epls", "epls_variable", "masing") for kind in ("compiled", "python")}},
    }


def test_every_target_met_on_a_good_run():
    lines = vehicle_verdicts(metrics())
    assert len(lines) == 8
    assert all(count_outcomes(line) == (1, 0) for line in lines)


@pytest.mark.parametrize(
    "spoil,index",
    [
        (lambda m: m["stress"]["rear"].update(static=1.01 * STATIC_LIMIT), 0),
        (lambda m: m["stress"]["front"].update(peak=1.01 * PEAK_LIMIT), 1),
        (lambda m: m["parameter_files"]["b"].update(equals_identification=False), 2),
        (lambda m: m["static"]["rear"].update(inside_working_range=False), 3),
        (lambda m: m["step_check"].update(a_w=[1.0, 1.01]), 4),
        (lambda m: m["runs"]["road"]["masing/compiled"].update(a_w=0.5 * (1 + 2 * COMPILED_TOLERANCE)), 7),
    ],
)
def test_a_target_beyond_its_limit_is_missed(spoil, index):
    m = copy.deepcopy(metrics())
    spoil(m)
    lines = vehicle_verdicts(m)
    assert count_outcomes(lines[index]) == (0, 1), lines[index]
    assert sum(count_outcomes(line)[1] for line in lines) == 1
