"""The README's main use (issue 24 item 3): a leaf spring in one's own Exudyn model, as the
README shows it and as examples/own_model.py runs it; and campaigns that end cleanly."""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
OWN = README[README.index("## Your own Exudyn model") : README.index("\n## ", README.index("## Your own Exudyn model") + 1)]


@pytest.mark.slow  # a subprocess with Exudyn: about 5 s
def test_the_readme_own_model_snippet_runs_as_pasted(tmp_path):
    (tmp_path / "data").symlink_to(ROOT / "data")
    (snippet,) = re.findall(r"```python\n(.*?)```", OWN, flags=re.S)
    assert "add_leaf_spring(mbs, law, markers=" in snippet and "compiled=True" in snippet
    r = subprocess.run([sys.executable, "-c", snippet], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    force = float(re.search(r"after 1 s: (-?[0-9.]+) kN", r.stdout).group(1))
    assert -45 < force < -20  # the chassis' weight, 29 kN, with the tyre's bounce
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data"]  # nothing left in the folder


@pytest.mark.slow
def test_examples_own_model_plots_epls_and_a_network_with_hanger_forces(tmp_path):
    out = tmp_path / "figures"
    r = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "own_model.py"), "--out", out, "--end-time", "0.6"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert (out / "own_model.png").stat().st_size > 10_000
    df = pd.read_csv(out / "own_model.csv")
    assert df["model"].nunique() == 2 and (df["force"] < 0).all()
    # the hangers share the seat force: their vertical forces on the chassis add up to it
    for _, m in df.groupby("model"):
        total = m["front_vertical"] + m["rear_vertical"]
        assert ((total + m["force"]).abs() <= 0.02 * m["force"].abs()).all()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]


@pytest.mark.slow
def test_ctrl_c_on_a_campaign_is_one_line_and_exit_130(tmp_path):
    campaign = tmp_path / "c.toml"
    campaign.write_text(
        f'[campaign]\nname = "stop"\nrecords = "{ROOT / "data" / "rig"}"\n[[runs]]\n'
        'stage = "spring-only"\nsprings = ["multileaf", "parabolic"]\n'
        'layouts = ["normal", "pos1", "pos2", "pos3", "pos4", "pos5", "min"]\nsignals = ["outer"]\n'
        'models = ["elastic-linear", "elastic-nonlinear"]\nengine = "exudyn"\n'
    )
    p = subprocess.Popen(
        [sys.executable, "-m", "exleaf.cli", "campaign", "run", campaign, "-o", tmp_path / "out", "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        cwd=tmp_path,
    )
    runs = tmp_path / "out" / "runs"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (runs.is_dir() and any(runs.iterdir())):
        time.sleep(0.2)  # interrupt within the runs: once the first has finished, dozens are left
    os.killpg(p.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert out == "" and "SOLVER" not in out + err and "Traceback" not in err
    assert err.rstrip().splitlines()[-1] == "exleaf: interrupted"
