"""The command line contract: identify and simulate, and every bad input gets one line."""

import contextlib
import io
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.signals import outer_loop, random_signal
from exleaf.cli import main
from exleaf.laws import EPLS
from exleaf.params import TABLE_3_4, EPLSParams, load_params

TRUE = EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)


def exleaf(*args):
    """Run the command line in this process (fast); see the subprocess test for the real thing."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as e:  # argparse usage errors
            rc = e.code
    return subprocess.CompletedProcess(args, rc, out.getvalue(), err.getvalue())


def test_console_script_in_a_subprocess_gives_one_line_and_no_traceback(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "exleaf.cli", "identify", str(tmp_path / "missing.csv"), "--model", "elastic-linear"], capture_output=True, text=True
    )
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [f"exleaf: error: record not found: {tmp_path / 'missing.csv'}"]


@pytest.fixture
def record(tmp_path):
    sig = outer_loop(-0.1, -0.02, cycles=2, fs=25)
    df = pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": EPLS(TRUE).simulate(sig.displacement)})
    path = tmp_path / "outer.csv"
    df.to_csv(path, index=False)
    return path


def test_identify_then_simulate_round_trip(tmp_path, record):
    params_file = tmp_path / "params.json"
    r = exleaf("identify", record, "--model", "elastic-nonlinear", "-o", params_file)
    assert r.returncode == 0, r.stderr
    d = json.loads(params_file.read_text())
    assert {"model", "k", "k_L", "k_UL", "yield_fraction", "layout"} <= set(d)
    assert d["layout"] == {"a": 0.51, "b": 0.478}
    p = load_params(params_file)
    assert p.k_L == pytest.approx(TRUE.k_L, rel=1e-3)
    assert "NRMSE" in r.stderr  # the fit report

    rnd = random_signal(-0.1, -0.02, duration=60, seed=2)
    inp = tmp_path / "input.csv"
    pd.DataFrame({"time": rnd.time, "displacement": rnd.displacement}).to_csv(inp, index=False)
    out = tmp_path / "out.csv"
    r = exleaf("simulate", params_file, inp, "-o", out)
    assert r.returncode == 0, r.stderr
    df = pd.read_csv(out)
    assert list(df.columns) == ["time", "displacement", "force_predicted"]
    np.testing.assert_allclose(df["force_predicted"], EPLS(TRUE).simulate(rnd.displacement), rtol=0, atol=2e-3 * 8e4)

    # at another layout the force scales by Eq. 3.8 (first loading is on k_L x)
    r = exleaf("simulate", params_file, inp, "--layout", "0.43,0.398")
    assert r.returncode == 0, r.stderr
    F_min = pd.read_csv(io.StringIO(r.stdout))["force_predicted"].to_numpy()
    expected = EPLS(p.with_layout(TABLE_3_4["min"])).simulate(rnd.displacement)
    np.testing.assert_allclose(F_min, expected, rtol=1e-8, atol=1e-3)


def test_identify_writes_stdout_without_o(record):
    r = exleaf("identify", record, "--model", "elastic-linear", "-q")
    assert r.returncode == 0 and json.loads(r.stdout)["model"] == "elastic-linear"


def _params(tmp_path, **d):
    p = tmp_path / "p.json"
    p.write_text(json.dumps(d) if not isinstance(d.get("raw"), str) else d["raw"])
    return p


def bad_cases(tmp_path, record):
    df = pd.read_csv(record)
    cases = {}
    nocol = tmp_path / "nocol.csv"
    df.drop(columns="force").to_csv(nocol, index=False)
    cases["missing column"] = (["identify", nocol, "--model", "elastic-linear"], "misses column")
    nan = tmp_path / "nan.csv"
    d2 = df.copy()
    d2.loc[7, "force"] = np.nan
    d2.to_csv(nan, index=False)
    cases["NaN"] = (["identify", nan, "--model", "elastic-linear"], "NaN")
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    cases["empty file"] = (["identify", empty, "--model", "elastic-linear"], "empty")
    cases["missing file"] = (["identify", tmp_path / "nope.csv", "--model", "elastic-linear"], "not found")
    ramp = tmp_path / "ramp.csv"
    x = np.linspace(0, -0.1, 100)
    pd.DataFrame({"time": np.arange(100.0), "displacement": x, "force": 1e6 * x}).to_csv(ramp, index=False)
    cases["no loop"] = (["identify", ramp, "--model", "elastic-linear"], "no loop")
    base = dict(model="elastic-nonlinear", k=2.6e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.88)
    for name, change, msg in [
        ("k <= k_L", {"k": 1e6}, "k > k_L"),
        ("k_UL > k_L", {"k_UL": 1.2e6}, "k_L >= k_UL"),
        ("negative stiffness", {"k_L": -1e6}, "positive"),
        ("yield fraction 1.2", {"yield_fraction": 1.2}, "yield_fraction"),
        ("unknown model", {"model": "bouc-wen"}, "unknown model"),
    ]:
        f = tmp_path / f"params_{len(cases)}.json"
        f.write_text(json.dumps({**base, **change}))
        cases[name] = (["simulate", f, record], msg)
    broken = tmp_path / "broken.json"
    broken.write_text('{"model": "elastic-linear", "k": 2e6,,}')
    cases["broken JSON"] = (["simulate", broken, record], "broken JSON")
    return cases


@pytest.mark.parametrize(
    "case",
    [
        "missing column",
        "NaN",
        "empty file",
        "missing file",
        "no loop",
        "k <= k_L",
        "k_UL > k_L",
        "negative stiffness",
        "yield fraction 1.2",
        "unknown model",
        "broken JSON",
    ],
)
def test_bad_input_one_line_error_and_output_untouched(tmp_path, record, case):
    args, message = bad_cases(tmp_path, record)[case]
    out = tmp_path / "existing.out"
    out.write_text("precious\n")
    r = exleaf(*args, "-o", out)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("exleaf: error:") and message in lines[0], lines[0]
    assert "Traceback" not in r.stderr
    assert out.read_text() == "precious\n"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".existing")] == []


def test_train_parser_kinds_match_the_training_code():
    from exleaf.commands.train import KIND_CHOICES
    from exleaf.fit.training import KINDS

    assert KIND_CHOICES == tuple(KINDS)


def test_binary_file_as_json_model_is_one_line_error(tmp_path, record):
    f = tmp_path / "weights.json"
    f.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    r = exleaf("simulate", f, record)
    assert r.returncode == 2 and "not a text (JSON) file" in r.stderr
