"""Comparing two results folders (exleaf studies --check): verdicts, moved numbers, timings."""

import json
import math

import pytest

from exleaf.errors import ExleafError
from exleaf.reproduce.compare import Tolerance, compare_results, is_timing, key_path, relative_change

PAGE = """# Study 01: spring only

- multileaf, signal 1: NRMSE 1.20 % — target < 5 % met.
- parabolic, random: NRMSE {nrmse} % — target < 5 % {verdict}.

| case | NRMSE | pass |
|---|---|---|
| multileaf | 1.2 % | yes |
| parabolic | 2.0 % | {row} |
"""

METRICS = {
    "multileaf": {"nrmse": 0.012, "energy_error": -0.031, "target_met": True},
    "parabolic": {"nrmse": 0.02, "damage": [1.5e-11, 3.0e-10], "exudyn_vs_core_max_diff": 1e-14},
    "runs": [{"seed": 0, "errors": [0.004, 0.005]}, {"seed": 1, "errors": [0.0041, 0.0052]}],
    "study_wall_time_s": 12.5,
    "runtime_multileaf_outer": {"wall_time_s": 41.0, "elements": 120},
    "lift_off_s": 0.25,
    "source": "data/rig/multileaf_normal_outer.csv",
}


def write_results(root, metrics=METRICS, nrmse="2.00", verdict="met", row="yes"):
    study = root / "spring_only"
    study.mkdir(parents=True)
    (study / "README.md").write_text(PAGE.format(nrmse=nrmse, verdict=verdict, row=row))
    (study / "metrics.json").write_text(json.dumps(metrics, indent=2))
    return root


def changed(**edits):
    """A deep copy of METRICS with ``edits`` ({"a/b/0": value}) applied."""
    m = json.loads(json.dumps(METRICS))
    for path, value in edits.items():
        keys = [int(k) if k.isdigit() else k for k in path.split("/")]
        target = m
        for k in keys[:-1]:
            target = target[k]
        target[keys[-1]] = value
    return m


def test_identical_folders_compare_clean(tmp_path):
    a, b = write_results(tmp_path / "a"), write_results(tmp_path / "b")
    c = compare_results(a, b)
    assert not c.verdicts and not c.moved and not c.timings and not c.others
    assert c.numbers == 14 and c.timing_numbers == 2 and c.studies == 1
    assert not c.failed(strict=True)
    assert c.lines()[-1] == "0 of 14 numbers beyond tolerance, 0 verdicts changed"


def test_a_moved_number_is_found_at_its_nested_key_path_and_fails_only_when_strict(tmp_path):
    a = write_results(tmp_path / "a")
    b = write_results(tmp_path / "b", changed(**{"runs/1/errors/0": 0.0042, "multileaf/nrmse": 0.0120001}))
    c = compare_results(a, b)
    assert [(m.file, key_path(m.path)) for m in c.moved] == [("spring_only/metrics.json", "runs[1]/errors[0]")]
    assert c.moved[0].relative == pytest.approx(0.0042 / 0.0041 - 1)
    assert not c.verdicts
    assert not c.failed() and c.failed(strict=True)
    text = "\n".join(c.lines())
    assert "runs[1]/errors[0]" in text and "+2.44e-02" in text
    assert text.endswith("1 of 14 numbers beyond tolerance, 0 verdicts changed")


def test_a_verdict_flip_on_the_page_fails(tmp_path):
    a = write_results(tmp_path / "a")
    b = write_results(tmp_path / "b", nrmse="5.30", verdict="**missed**", row="no")
    c = compare_results(a, b)
    assert [(v.committed, v.new) for v in c.verdicts] == [("met", "**missed**"), ("met", "**missed**")]
    assert c.verdicts[0].item.startswith("outcome 2: parabolic, random")
    assert c.verdicts[1].item == "table 1 row 2: parabolic"
    assert c.failed()
    assert c.lines()[-1] == "0 of 14 numbers beyond tolerance, 2 verdicts changed"


def test_a_flag_flip_in_the_metrics_is_a_verdict_change(tmp_path):
    a = write_results(tmp_path / "a")
    b = write_results(tmp_path / "b", changed(**{"multileaf/target_met": False}))
    c = compare_results(a, b)
    assert [(v.item, v.committed, v.new) for v in c.verdicts] == [("multileaf/target_met", "true", "false")]
    assert c.failed()


def test_timings_are_listed_apart_and_never_fail(tmp_path):
    a = write_results(tmp_path / "a")
    b = write_results(tmp_path / "b", changed(**{"study_wall_time_s": 99.0, "runtime_multileaf_outer/wall_time_s": 3.0}))
    c = compare_results(a, b)
    assert not c.moved and not c.verdicts and not c.failed(strict=True)
    assert sorted(key_path(t.path) for t in c.timings) == ["runtime_multileaf_outer/wall_time_s", "study_wall_time_s"]
    assert "Timings (measured on the machine, not checked): 2 of 2 differ" in c.lines()


def test_simulated_times_are_numbers_not_timings():
    assert is_timing(("study_wall_time_s",)) and is_timing(("runtime_multileaf_outer", "wall_time_s"))
    assert is_timing(("multileaf_outer_under_120s",)) and is_timing(("real_time_factor",))
    assert not is_timing(("lift_off_s",)) and not is_timing(("step_size_s",))
    assert not is_timing(("runtime_multileaf_outer", "elements"))


def test_the_absolute_floor_keeps_round_off_sized_numbers_quiet(tmp_path):
    a = write_results(tmp_path / "a")
    b = write_results(tmp_path / "b", changed(**{"parabolic/exudyn_vs_core_max_diff": 7e-14, "parabolic/damage/0": 1.7e-11}))
    c = compare_results(a, b)
    assert [key_path(m.path) for m in c.moved] == ["parabolic/damage[0]"]  # 2e-12 > the 1e-12 floor
    assert not compare_results(a, b, Tolerance(absolute=1e-11)).moved


def test_keys_files_list_lengths_and_texts_are_other_differences(tmp_path):
    a = write_results(tmp_path / "a")
    m = changed(**{"source": "another record"})
    m["parabolic"]["damage"].append(1e-9)
    del m["lift_off_s"]
    m["new_metric"] = 1.0
    b = write_results(tmp_path / "b", m)
    (b / "vehicle").mkdir()
    (b / "vehicle" / "metrics.json").write_text("{}")
    c = compare_results(a, b)
    items = {(d.where, d.item, d.committed, d.new) for d in c.others}
    assert items == {
        ("spring_only/metrics.json", "parabolic/damage", "2 items", "3 items"),
        ("spring_only/metrics.json", "lift_off_s", "present", "absent"),
        ("spring_only/metrics.json", "new_metric", "absent", "present"),
        ("spring_only/metrics.json", "source", "data/rig/multileaf_normal_outer.csv", "another record"),
        ("vehicle/metrics.json", "file", "absent", "present"),
    }
    assert not c.failed() and c.failed(strict=True)


def test_a_study_page_on_one_side_only_is_not_a_verdict_change(tmp_path):
    """A study not run on one side (the rig data without --all): listed, fails only when strict."""
    a = write_results(tmp_path / "a")
    b = tmp_path / "b"
    b.mkdir()
    c = compare_results(a, b)
    assert not c.verdicts and c.studies == 0
    assert {(d.where, d.item, d.committed, d.new) for d in c.others} == {
        ("spring_only/README.md", "study page", "present", "absent"),
        ("spring_only/metrics.json", "file", "present", "absent"),
    }
    assert not c.failed() and c.failed(strict=True)
    assert not compare_results(a, b, only=set()).failed(strict=True)


def test_nan_equals_nan_and_zero_to_nonzero_is_infinite():
    t = Tolerance()
    assert not t.moved(math.nan, math.nan) and t.moved(1.0, math.nan)
    assert not t.moved(0.0, 1e-13) and t.moved(0.0, 1e-6)
    assert relative_change(0.0, 1e-6) == math.inf and relative_change(2.0, 1.0) == -0.5


def test_bad_input_is_one_line_error(tmp_path):
    a = write_results(tmp_path / "a")
    with pytest.raises(ExleafError, match="not found"):
        compare_results(a, tmp_path / "missing")
    b = write_results(tmp_path / "b")
    (b / "spring_only" / "metrics.json").write_text("{broken")
    with pytest.raises(ExleafError, match="not valid JSON"):
        compare_results(a, b)
    with pytest.raises(ExleafError, match="relative tolerance"):
        Tolerance(relative=-1.0)
