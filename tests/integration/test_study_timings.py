"""Issue 17, item 7: measured times go to the git-ignored ``timings.json``, never to the
committed ``metrics.json``, CSV files or pages, so a rerun on the same data leaves them unchanged."""

import json
import subprocess

import pandas as pd

from exleaf.paths import repo_root
from exleaf.studykit.pages import TIMING_KEYS, StudyOutput

ROOT = repo_root()


def _keys(obj) -> set:
    if isinstance(obj, dict):
        return set(obj) | set().union(*(_keys(v) for v in obj.values()))
    if isinstance(obj, list):
        return set().union(*(_keys(v) for v in obj))
    return set()


def test_study_output_moves_timings_out_of_metrics_and_csv(tmp_path):
    out = StudyOutput("any", tmp_path)
    out.write_metrics({"nrmse": 0.02, "study_wall_time_s": 12.5, "runs": {"road": {"a_w": 0.3, "wall_time_s": 1.5, "real_time_factor": 40.0}}})
    out.write_csv(pd.DataFrame({"connector": ["a", "b"], "a_w": [0.3, 0.4], "wall_time_s": [1.0, 2.0]}), "runs.csv")
    assert json.loads((tmp_path / "metrics.json").read_text()) == {"nrmse": 0.02, "runs": {"road": {"a_w": 0.3}}}
    assert list(pd.read_csv(tmp_path / "runs.csv").columns) == ["connector", "a_w"]
    assert json.loads((tmp_path / "timings.json").read_text()) == {
        "metrics.json": {"study_wall_time_s": 12.5, "runs": {"road": {"wall_time_s": 1.5, "real_time_factor": 40.0}}},
        "runs.csv": {"wall_time_s": [1.0, 2.0]},
    }


def assert_no_timing_where_git_tracks_it(folder):
    """A study's output folder holds no timing in ``metrics.json``, its CSV files or its page
    (study 00's run in ``test_newcomer.py`` is checked with this)."""
    assert not _keys(json.loads((folder / "metrics.json").read_text())) & TIMING_KEYS
    for csv in folder.glob("*.csv"):
        assert not set(pd.read_csv(csv, nrows=1).columns) & TIMING_KEYS, csv.name
    page = (folder / "README.md").read_text()
    assert not any(k in page for k in TIMING_KEYS) and "wall time" not in page.lower()


def test_timings_json_is_ignored_by_git_and_metrics_json_is_not():
    def ignored(path):
        return subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT).returncode == 0

    assert ignored("results/vehicle/timings.json") and ignored("results/neural_network/timings.json")
    assert not ignored("results/vehicle/metrics.json") and not ignored("results/vehicle/runs.csv")
