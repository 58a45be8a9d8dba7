"""``exleaf identify --report``, ``--envelope curve`` and ``--transition exponential`` on the command line."""

import json

import numpy as np
import pandas as pd
import pytest
from test_cli import exleaf  # the in-process command line runner

from exleaf.analysis.signals import random_signal
from exleaf.laws import EPLS
from exleaf.params import EPLSParams, load_params

TRUE = EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)


@pytest.fixture
def coarse_noisy_record(tmp_path):
    """A random record logged at about seven samples per reversal, with sensor noise."""
    sig = random_signal(-0.1, -0.02, duration=120, fs=5, seed=3)
    rng = np.random.default_rng(0)
    F = EPLS(TRUE).simulate(sig.displacement)
    df = pd.DataFrame({"time": sig.time, "displacement": sig.displacement + rng.normal(0, 1e-5, F.size), "force": F + rng.normal(0, 100.0, F.size)})
    path = tmp_path / "random.csv"
    df.to_csv(path, index=False)
    return path


def test_report_file_and_text_report(tmp_path, coarse_noisy_record):
    report, params = tmp_path / "report.json", tmp_path / "params.json"
    r = exleaf("identify", coarse_noisy_record, "--model", "elastic-nonlinear", "-o", params, "--report", report)
    assert r.returncode == 0, r.stderr
    d = json.loads(report.read_text())
    assert set(d["parameters"]) == {"k", "k_L", "k_UL", "yield_fraction"}
    assert d["parameters"]["yield_fraction"]["value"] == pytest.approx(0.88, abs=0.02)
    assert 0 < d["parameters"]["k"]["std_error"] < 0.05 * d["parameters"]["k"]["value"]
    assert d["noise"]["displacement"] == pytest.approx(1e-5, rel=0.5)
    assert d["noise"]["force"] == pytest.approx(100.0, rel=0.5)
    assert d["at_bound"] == [] and abs(d["energy_error"]) < 0.02
    assert "dissipated-energy error" in r.stderr and "NRMSE" in r.stderr
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".report")] == []  # atomic
    assert load_params(params).yield_fraction == pytest.approx(d["parameters"]["yield_fraction"]["value"])


@pytest.mark.slow
def test_curved_exponential_fit_writes_a_loadable_parameter_file(tmp_path, coarse_noisy_record):
    params, report = tmp_path / "params.json", tmp_path / "report.json"
    r = exleaf(
        "identify",
        coarse_noisy_record,
        "--model",
        "elastic-nonlinear",
        "--envelope",
        "curve",
        "--knots",
        "5",
        "--transition",
        "exponential",
        "-o",
        params,
        "--report",
        report,
    )
    assert r.returncode == 0, r.stderr
    p = load_params(params)
    assert p.transition == "exponential" and p.transition_length > 0
    assert len(p.envelope.loading.displacement) == 5
    d = json.loads(report.read_text())
    assert d["transition"] == "exponential" and d["envelope"] == "curve"
    assert {"envelope.loading.force[0]", "envelope.unloading.force[4]", "transition_length"} <= set(d["parameters"])
    assert d["nrmse"] < 0.01


def test_a_yield_fraction_the_record_has_no_sign_of_is_reported(tmp_path):
    """An elastic-linear spring identified as elastic-nonlinear: no frictional yield in the record,
    so the yield fraction is warned about or settled by a stated rule."""
    sig = random_signal(-0.1, -0.02, duration=200, fs=25, seed=3)
    F = EPLS(EPLSParams("elastic-linear", k=2.6e6, k_L=1e6, k_UL=0.8e6)).simulate(sig.displacement)
    path = tmp_path / "linear.csv"
    pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": F}).to_csv(path, index=False)
    r = exleaf("identify", path, "--model", "elastic-nonlinear", "-o", tmp_path / "p.json")
    assert r.returncode == 0, r.stderr
    assert any(line.strip().startswith(("warning: yield_fraction", "settled: yield_fraction")) for line in r.stderr.splitlines())


@pytest.mark.parametrize(
    "args, message",
    [
        (["--knots", "1", "--envelope", "curve"], "knots"),
        (["--transition", "exponential"], "exponential transition needs"),
    ],
)
def test_bad_options_one_line(tmp_path, coarse_noisy_record, args, message):
    out = tmp_path / "existing.out"
    out.write_text("precious\n")
    r = exleaf("identify", coarse_noisy_record, "--model", "elastic-linear", *args, "-o", out)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and message in lines[0]
    assert out.read_text() == "precious\n"


def test_report_into_a_missing_folder_is_one_line_and_writes_nothing(tmp_path, coarse_noisy_record):
    out = tmp_path / "params.json"
    r = exleaf("identify", coarse_noisy_record, "--model", "elastic-linear", "-o", out, "--report", tmp_path / "nowhere" / "report.json")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "output folder does not exist" in lines[0]
    assert not out.exists()


def test_identified_range_is_written_and_simulate_warns_beyond_it(tmp_path, coarse_noisy_record):
    params = tmp_path / "p.json"
    assert exleaf("identify", coarse_noisy_record, "--model", "elastic-linear", "-o", params, "-q").returncode == 0
    lo, hi = json.loads(params.read_text())["fit"]["identified_range"]["displacement"]
    record = pd.read_csv(coarse_noisy_record)
    assert (lo, hi) == (record.displacement.min(), record.displacement.max())
    inside, deep = tmp_path / "inside.csv", tmp_path / "deep.csv"
    record[["time", "displacement"]].to_csv(inside, index=False)
    pd.DataFrame({"time": [0.0, 1.0], "displacement": [lo, 2 * lo]}).to_csv(deep, index=False)
    assert "outside the range" not in exleaf("simulate", params, inside, "-o", tmp_path / "a.csv").stderr
    r = exleaf("simulate", params, deep, "-o", tmp_path / "b.csv")
    assert r.returncode == 0 and "outside the range the model was identified on" in r.stderr
