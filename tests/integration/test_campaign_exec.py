"""Campaigns executed for real: local process pool, Dask local cluster, kill -9 and restart.

Each run is tiny (EPLS records of 200-600 samples), so a campaign of 50-100 runs takes
seconds; what dominates is starting processes and clusters.
"""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
from test_campaign import SPRING_ONLY_RUN, write_records

from exleaf.campaign import VOLATILE_COLUMNS, ResultStore, run_campaign
from exleaf.cli import main

EQUAL = (
    """\
[campaign]
name = "equal"
description = "same table on every executor"
records = "rec"
scaling = [1, 2]
scaling_sample = 16
trace_points = 50

"""
    + SPRING_ONLY_RUN
    + """
[[runs]]
name = "sweep"
stage = "spring-only"
springs = ["multileaf"]
layouts = ["normal", "min"]
signals = ["outer", "random"]
models = ["elastic-nonlinear"]
parameters.yield_fraction = [0.85, 0.9]
factors.k = [0.9, 1.0, 1.1]

[[runs]]
name = "impossible"
stage = "spring-only"
springs = ["multileaf"]
layouts = ["normal", "min"]
signals = ["outer", "random"]
models = ["elastic-linear"]
factors.k_L = [3.0]

[[runs]]
name = "bad record"
stage = "spring-only"
springs = ["broken"]
signals = ["random"]
models = ["elastic-linear"]

[[sensitivity]]
stage = "spring-only"
spring = "multileaf"
signal = "random"
model = "elastic-nonlinear"

[[optimise]]
stage = "spring-only"
spring = "multileaf"
layouts = ["normal", "min"]
signals = ["outer"]
model = "elastic-linear"
max_evaluations = 60
"""
)


def deterministic(folder):
    """The table at full precision (from the result files) without the timing columns."""
    table = ResultStore(folder).table()
    assert len(pd.read_csv(folder / "runs.csv")) == len(table)
    return table.drop(columns=list(VOLATILE_COLUMNS))


@pytest.mark.slow
def test_dask_local_cluster_gives_the_local_table_and_throughput_is_reported(tmp_path):
    pytest.importorskip("distributed")
    write_records(tmp_path / "rec")
    for sig in ("outer", "random"):  # a spring whose records have a hole (NaN force)
        rows = (tmp_path / "rec" / f"multileaf_normal_{sig}.csv").read_text().splitlines()
        rows[5] = rows[5].rsplit(",", 1)[0] + ",nan"
        (tmp_path / "rec" / f"broken_normal_{sig}.csv").write_text("\n".join(rows) + "\n")
    path = tmp_path / "equal.toml"
    path.write_text(EQUAL)

    local = run_campaign(path, tmp_path / "local", workers=2, progress=False)
    assert local["failed"] == 6 and local["session"]["runs"] == local["runs"]
    dask = run_campaign(path, tmp_path / "dask", workers=2, scheduler="local", progress=False, scaling=[], report=False)
    assert dask["session"]["executor"].startswith("dask local cluster")
    a, b = deterministic(tmp_path / "local"), deterministic(tmp_path / "dask")
    assert len(a) >= 50
    pd.testing.assert_frame_equal(a, b)

    # failures are rows with their error; they stopped nothing
    failed = a[a["status"] == "failed"].set_index("spring")["error"]
    assert len(failed) == 6 and failed.loc["multileaf"].str.contains("need k > k_L").all()
    broken = failed.loc["broken"].tolist()  # the identification, then the run that needed it
    assert "broken_normal_outer.csv: column 'force' has a missing, NaN or non-numeric value at line 6" in broken[0]
    assert broken[1].startswith("not run: its identification") and "line 6" in broken[1]
    assert (a["status"] == "ok").sum() == len(a) - 6
    opt = a[a["task"] == "optimise"].iloc[0]
    assert opt["objective_final"] <= opt["objective_initial"]

    # throughput at 1 and 2 workers in the summary; the report is one self-contained file
    summary = (tmp_path / "local" / "summary.md").read_text()
    assert "## Throughput" in summary and "on 1 worker(s)" in summary and "on 2:" in summary
    rows = ResultStore(tmp_path / "local").read_json("throughput.json")["rows"]
    assert [r["workers"] for r in rows] == [1, 2] and all(r["runs_per_minute"] > 0 for r in rows)
    page = (tmp_path / "local" / "report.html").read_text()
    assert page.count("data:image/png;base64,") >= 4 and "table.sortable" in page and 'src="http' not in page
    sens = pd.read_csv(tmp_path / "local" / "sensitivity.csv")
    assert sorted(sens["parameter"]) == ["k", "k_L", "k_UL", "yield_fraction"]

    # the report can be rebuilt from the folder alone (here: the Dask one, which had none)
    assert main(["campaign", "report", str(tmp_path / "dask")]) == 0
    assert "## Failures" in (tmp_path / "dask" / "summary.md").read_text()
    assert (tmp_path / "dask" / "figures" / "accuracy.png").is_file()


KILL = """\
[campaign]
name = "kill"
records = "rec"
trace_points = 0

[[runs]]
stage = "spring-only"
engine = ["core", "exudyn"]
solver = ["static", "dynamic"]
springs = ["multileaf"]
layouts = ["normal", "min"]
signals = ["outer", "random"]
models = ["elastic-linear", "elastic-nonlinear", "linear"]
factors.k = [0.95, 1.05]
"""


def _group_alive(pgid) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.exudyn
@pytest.mark.slow
def test_kill_9_then_restart_gives_the_uninterrupted_table_and_runs_nothing_twice(tmp_path):
    write_records(tmp_path / "rec", n_random=401)
    path = tmp_path / "kill.toml"
    path.write_text(KILL)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "exleaf.cli", "campaign", "run", str(path), "-o", str(out), "--workers", "2", "--no-progress"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / "runs").is_dir() and len(list((out / "runs").glob("*.json"))) >= 20:
                break
            time.sleep(0.005)
        assert proc.poll() is None, "the campaign finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)  # kill -9 the runner only
        proc.wait()
        # its workers and the fork server notice and exit by themselves
        t_end = time.monotonic() + 10
        while _group_alive(proc.pid) and time.monotonic() < t_end:
            time.sleep(0.1)
        orphans = _group_alive(proc.pid)
    finally:
        if _group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
    assert not orphans, "worker processes outlived the killed runner"
    store = ResultStore(out)
    total = len(store.manifest()["runs"])
    done_at_kill = {p.stem for p in (out / "runs").glob("*.json")}
    assert 20 <= len(done_at_kill) < total

    rc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert rc.returncode == 0, rc.stderr
    assert not list((out / "runs").glob(".*.tmp"))

    journal = store.journal()
    first = {e: {r for s, ev, r in journal if s == 1 and ev == e} for e in ("submit", "done", "failed")}
    second = {e: {r for s, ev, r in journal if s == 2 and ev == e} for e in ("submit", "done", "skip")}
    assert second["skip"] == done_at_kill  # every result found is skipped ...
    assert not second["submit"] & done_at_kill  # ... and never submitted again
    assert second["submit"] | done_at_kill == {e["id"] for e in store.manifest()["runs"]}
    assert first["done"] <= done_at_kill
    finished = [r for s, ev, r in journal if ev in ("done", "failed")]
    assert len(finished) == len(set(finished))  # no run finished twice
    rerun = second["submit"] & first["submit"]  # in flight at the kill: no result
    assert rerun <= first["submit"] - done_at_kill and len(rerun) <= 3 * 2

    reference = tmp_path / "reference"
    run_campaign(path, reference, workers=2, progress=False, report=False)
    killed, clean = deterministic(out), deterministic(reference)
    pd.testing.assert_frame_equal(killed, clean)
    assert (clean["status"] == "ok").all()

    # the Exudyn rig (static and dynamic) reproduces the core law run for run
    ev = clean[clean["task"] == "evaluate"]
    keys = ["layout", "signal", "model", "factors"]
    core = ev[ev["engine"] == "core"].set_index(keys)["nrmse"]
    for solver in ("static", "dynamic"):
        exu = ev[(ev["engine"] == "exudyn") & (ev["solver"] == solver)].set_index(keys)["nrmse"]
        assert len(exu) == len(core) == 24
        assert (exu - core.loc[exu.index]).abs().max() < 1e-6
