"""A newcomer's path with their own data (issue 17): each trap of the issue, as a test.

The commands run as the user runs them (``python -m exleaf.cli`` in a subprocess) where the
exit status, stderr and timing matter, else in this process.
"""

import argparse
import contextlib
import io
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_experiments_identification import assert_closest_law_checks_every_law_kind_on_every_rig_record
from test_study_timings import assert_no_timing_where_git_tracks_it

from exleaf.cli import main
from exleaf.commands.studies import output_folder, records_read
from exleaf.errors import ExleafError
from exleaf.experiments.networks.records import measured_records
from exleaf.paths import repo_root, shown_path

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "data" / "rig"
PARAMS = ROOT / "data" / "params" / "multileaf_epls.json"


def exleaf(*args, cwd=None, timeout=120):
    return subprocess.run([sys.executable, "-m", "exleaf.cli", *map(str, args)], capture_output=True, text=True, cwd=cwd or ROOT, timeout=timeout)


def inproc(*args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as e:
            rc = e.code
    return subprocess.CompletedProcess(args, rc, out.getvalue(), err.getvalue())


def one_error_line(r) -> str:
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and lines[0].startswith("exleaf: error: "), r.stderr
    return lines[0]


def snapshot(folder: Path) -> dict:
    return {p: (p.stat().st_mtime_ns, p.stat().st_size) for p in folder.rglob("*") if p.is_file()}


# -- item 1: studies --data checks the folder first, writes elsewhere ----------------------------------


@pytest.mark.slow
def test_studies_refuse_a_folder_that_serves_no_study_fast_and_leave_results_alone(tmp_path):
    data = tmp_path / "my_records"
    data.mkdir()
    shutil.copy(RIG / "multileaf_normal_outer.csv", data)  # 00 needs its random record beside it
    before = snapshot(ROOT / "results")
    t0 = time.perf_counter()
    r = exleaf("studies", "--data", data, cwd=tmp_path, timeout=60)
    elapsed = time.perf_counter() - t0
    line = one_error_line(r)
    assert elapsed < 10 and "serves none of the studies" in line
    needed = {n for s in ("01_spring_only", "02_loaded_length", "03_hanger", "04_neural_network") for n in records_read(s)}
    missing = sorted(needed - {"multileaf_normal_outer"})
    assert missing and all(f"{n}.csv" in line for n in missing)
    assert snapshot(ROOT / "results") == before
    assert not (tmp_path / "results-my_records").exists()


def test_studies_data_nonexistent_folder_is_one_line():
    assert "no such folder" in one_error_line(exleaf("studies", "--data", "/nonexistent", timeout=60))


def test_user_results_go_to_their_own_folder_never_to_results(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = argparse.Namespace(data=str(tmp_path / "rigdata"), out=None)
    assert output_folder(args) == (tmp_path / "results-rigdata").resolve()
    args.out = str(repo_root() / "results")
    with pytest.raises(ExleafError, match="committed results"):
        output_folder(args)


def test_study_04_refuses_a_user_folder_without_its_records_instead_of_the_stand_in(tmp_path):
    with pytest.raises(ExleafError, match="multileaf_normal_signal1.csv"):
        shutil.copy(RIG / "multileaf_normal_outer.csv", tmp_path)
        shutil.copy(RIG / "multileaf_normal_random.csv", tmp_path)
        measured_records("multileaf_normal", tmp_path)


# -- items 3, 4, 5, 9: simulate, sanity checks, output paths, messages --------------------------------


def test_simulate_keeps_the_measured_columns_and_adds_force_predicted(tmp_path):
    out = tmp_path / "p.csv"
    r = inproc("simulate", PARAMS, RIG / "multileaf_normal_outer.csv", "-o", out)
    assert r.returncode == 0, r.stderr
    measured = pd.read_csv(RIG / "multileaf_normal_outer.csv")
    predicted = pd.read_csv(out)
    assert list(predicted.columns) == [*measured.columns, "force_predicted"]
    np.testing.assert_allclose(predicted["force"], measured["force"], rtol=1e-9)
    np.testing.assert_allclose(predicted["front_force_y"], measured["front_force_y"], rtol=1e-9)
    assert not np.allclose(predicted["force_predicted"], predicted["force"])


@pytest.mark.slow
@pytest.mark.parametrize("layout, message", [("0.001,0.001", "below|shorter than|outside"), ("-0.5,0.4", "must be positive")])
def test_absurd_layouts_are_refused_in_one_line(layout, message):
    import re

    r = exleaf("simulate", PARAMS, RIG / "multileaf_normal_outer.csv", "--layout", layout)
    assert re.search(message, one_error_line(r))
    t0 = time.perf_counter()
    r = exleaf("rig", "multileaf", "--layout", layout)
    assert re.search(message, one_error_line(r)) and time.perf_counter() - t0 < 20  # refused before the run


def test_outputs_that_are_folders_or_in_missing_folders_are_one_line(tmp_path):
    rec = RIG / "multileaf_normal_outer.csv"
    for argv in (
        ["simulate", PARAMS, rec],
        ["identify", rec, "--model", "elastic-linear", "--accept-poor-fit"],
        ["rig", "multileaf"],
        ["train", rec],
    ):
        assert "is a folder" in one_error_line(inproc(*argv, "-o", tmp_path))
        assert "does not exist" in one_error_line(inproc(*argv, "-o", tmp_path / "nope" / "x.json"))


def test_campaign_run_refuses_a_missing_parent_folder_like_every_command(tmp_path):
    r = inproc("campaign", "run", ROOT / "campaigns" / "spring_only.toml", "-o", tmp_path / "nope" / "out")
    assert "does not exist" in one_error_line(r)
    assert not (tmp_path / "nope").exists()


def test_campaign_layouts_are_the_rigs(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(
        f'[campaign]\nname = "pos1"\nrecords = "{RIG}"\n[[runs]]\nstage = "spring-only"\n'
        'springs = ["multileaf"]\nlayouts = ["pos1", "pos4"]\nsignals = ["outer"]\nmodels = ["linear"]\n'
    )
    r = inproc("campaign", "run", f, "--check")
    assert r.returncode == 0, r.stderr


@pytest.mark.slow
def test_campaign_run_shows_its_progress_bar_on_stderr(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(
        f'[campaign]\nname = "bar"\nrecords = "{RIG}"\n[[runs]]\nstage = "spring-only"\n'
        'springs = ["multileaf"]\nlayouts = ["pos1"]\nsignals = ["outer"]\nmodels = ["linear"]\n'
    )
    r = exleaf("campaign", "run", f, "-o", tmp_path / "out", "--workers", "1", timeout=300)
    assert r.returncode == 0, r.stderr
    assert "bar:" in r.stderr and "2/2" in r.stderr  # the tqdm bar, though stderr is not a terminal
    assert "runs in" in r.stdout and "2/2" not in r.stdout
    r = exleaf("campaign", "run", f, "-o", tmp_path / "out", "--workers", "1", "-q", timeout=300)
    assert r.returncode == 0 and r.stderr == ""


def test_a_record_with_compression_positive_is_refused_naming_the_convention(tmp_path):
    df = pd.read_csv(RIG / "multileaf_normal_outer.csv")[["time", "displacement", "force"]]
    df[["displacement", "force"]] *= -1
    rec = tmp_path / "tension.csv"
    df.to_csv(rec, index=False)
    line = one_error_line(inproc("identify", rec, "--model", "elastic-linear", "-q", "-o", tmp_path / "p.json"))
    assert "compression as negative" in line and "--accept-unusual" in line


def test_input_outside_the_identified_range_gets_a_warning(tmp_path):
    d = json.loads(PARAMS.read_text())
    d["fit"] = {"identified_range": {"displacement": [-0.05, -0.02], "force": [-30e3, -10e3]}}
    params = tmp_path / "p.json"
    params.write_text(json.dumps(d))
    r = inproc("simulate", params, RIG / "multileaf_normal_outer.csv", "-o", tmp_path / "o.csv")
    assert r.returncode == 0
    warnings = [line for line in r.stderr.splitlines() if line.startswith("exleaf: warning:")]
    assert len(warnings) == 2 and "displacement" in warnings[0] and "force" in warnings[1]
    inside = pd.DataFrame({"time": [0.0, 1.0, 2.0], "displacement": [-0.03, -0.04, -0.03]})
    inside.to_csv(tmp_path / "in.csv", index=False)
    r = inproc("simulate", params, tmp_path / "in.csv", "-o", tmp_path / "o2.csv")
    assert r.returncode == 0 and r.stderr == ""


@pytest.mark.parametrize(
    "argv, words",
    [
        (["rig", "multileaf", "--signal", "outer_f0"], "outer_f must be positive"),
        (["train", RIG / "multileaf_normal_outer.csv", "-o", "n.json", "--max-samples", "5"], "--max-samples"),
    ],
)
def test_messages_use_the_options_words(argv, words):
    line = one_error_line(inproc(*argv))
    assert words in line and "fs " not in line and "None" not in line


def test_train_on_a_too_short_record_says_why(tmp_path):
    rec = tmp_path / "single.csv"
    rec.write_text("".join(open(RIG / "multileaf_normal_outer.csv").readlines()[:4]))
    line = one_error_line(inproc("train", rec, "-o", tmp_path / "n.json", "-q"))
    assert "3 sample(s)" in line and "same length" not in line


def test_version():
    r = exleaf("--version")
    assert r.returncode == 0 and r.stdout.strip().startswith("exleaf 0.")


# -- item 6: progress on stderr, quiet with -q, results on stdout -------------------------------------


@pytest.mark.slow
def test_train_progress_on_stderr_and_quiet(tmp_path):
    rec = RIG / "multileaf_normal_outer.csv"
    r = exleaf("train", rec, "-o", tmp_path / "n.json", "--restarts", "1", "--max-epochs", "5")
    assert r.returncode == 0 and "started" in r.stderr and "done in" in r.stderr and r.stdout == ""
    r = exleaf("train", rec, "-o", tmp_path / "n.json", "--restarts", "1", "--max-epochs", "5", "-q")
    assert r.returncode == 0 and r.stderr == ""


def test_bench_progress_on_stderr_json_alone_on_stdout():
    r = exleaf("bench", "--json", "--steps", "200", "--repeats", "1", "--variant", "native-linear")
    assert r.returncode == 0, r.stderr
    assert "native-linear" in json.loads(r.stdout)["results"]
    assert "bench" in r.stderr and "done in" in r.stderr


# -- item 7: no machine paths in what the studies and campaigns write ---------------------------------


def test_written_sources_hold_no_machine_path():
    _, source = measured_records("multileaf_normal")
    assert str(repo_root()) not in source and "data/rig" in source
    assert shown_path(repo_root() / "campaigns" / "spring_only.toml") == "campaigns/spring_only.toml"


def test_committed_results_hold_no_machine_path():
    """No absolute path (of this checkout or any other machine's) in the text files of results/."""
    import re

    absolute = re.compile(r"(^|[\"' (=])/[\w.-]+/[\w.-]+")
    offenders = [
        p.relative_to(ROOT).as_posix()
        for p in (ROOT / "results").rglob("*")
        if p.suffix in (".md", ".json", ".csv", ".html", ".toml", ".jsonl")
        and (str(repo_root()) in (text := p.read_text(errors="ignore")) or absolute.search(text))
    ]
    assert offenders == []


def _hashes(folder: Path) -> dict:
    import hashlib

    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_rerunning_the_finished_ladder_campaign_changes_no_file(tmp_path):
    from exleaf.campaign.runner import run_campaign
    from exleaf.commands.studies import LADDER_CAMPAIGN

    folder = tmp_path / "campaign_spring_only"
    shutil.copytree(ROOT / "results" / "campaign_spring_only", folder)
    run_campaign(ROOT / LADDER_CAMPAIGN, folder=folder, progress=False, scaling=[])  # as exleaf studies runs it
    before = _hashes(folder)
    run_campaign(ROOT / LADDER_CAMPAIGN, folder=folder, progress=False, scaling=[])
    assert _hashes(folder) == before


@pytest.mark.slow
def test_a_study_run_reproduces_the_committed_results_within_tolerance_without_machine_paths(tmp_path):
    """Study 00 run here gives the committed results (another run, maybe another machine): the
    same verdicts, every number of its metrics and fitted parameter files within the tolerance
    of ``exleaf studies --check``, the same closest-law table, and no path of either machine."""
    from exleaf.reproduce.compare import Comparison, Tolerance, compare_results, compare_trees

    out = tmp_path / "results-subset"
    r = exleaf("studies", "--only", "00_identification", "--out", out, "-q", timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stderr == "" and r.stdout.startswith("results page: ")  # -q: only the result on stdout
    committed, new = ROOT / "results" / "identification", out / "identification"
    check = compare_results(ROOT / "results", out, only={"identification"})
    assert (check.studies, check.moved, check.verdicts, check.others) == (1, [], [], []) and check.numbers > 100
    files = [sorted(p.name for p in folder.iterdir() if p.name != "timings.json") for folder in (committed, new)]  # timings: git-ignored
    assert files[0] == files[1]
    params = Comparison(Tolerance())
    for path in sorted(committed.glob("params_*.json")):
        compare_trees(json.loads(path.read_text()), json.loads((new / path.name).read_text()), path.name, params.tolerance, params)
    assert (params.moved, params.others) == ([], []) and params.numbers > 100
    a, b = (pd.read_csv(folder / "closest_law.csv") for folder in (committed, new))
    pd.testing.assert_frame_equal(a, b, rtol=Tolerance().relative)
    assert_closest_law_checks_every_law_kind_on_every_rig_record(b, (new / "README.md").read_text())
    texts = [p.read_text() for p in out.rglob("*") if p.suffix in (".md", ".json")]
    assert not any(str(ROOT) in t or str(tmp_path) in t for t in texts)
    assert_no_timing_where_git_tracks_it(new)
