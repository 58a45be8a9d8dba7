"""``exleaf train`` in a subprocess: train then simulate, the rate-independent kind, bad input."""

import json
import subprocess
import sys

import numpy as np
import pandas as pd

from exleaf.analysis.metrics import nrmse
from exleaf.analysis.signals import outer_loop, signal1
from exleaf.laws import EPLS
from exleaf.laws.network import TurningPointNetwork
from exleaf.laws.network_files import load_network
from exleaf.params import EPLSParams

SPRING = EPLS(EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88))


def write_record(path, sig):
    """Write the spring's force on ``sig`` as a record CSV; returns the force [N]."""
    force = SPRING.simulate(sig.displacement)
    pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": force}).to_csv(path, index=False)
    return force


def exleaf(*args):
    return subprocess.run([sys.executable, "-m", "exleaf.cli", *map(str, args)], capture_output=True, text=True)


def test_cli_train_then_simulate(tmp_path):
    sig = outer_loop(-0.1, -0.02, period=20.0, cycles=1, fs=10)
    csv = tmp_path / "outer.csv"
    force = write_record(csv, sig)
    net = tmp_path / "net.json"
    r = exleaf("train", csv, "--arch", "2-5-1", "--seed", 4, "--restarts", 1, "-o", net)
    assert r.returncode == 0, r.stderr
    d = json.loads(net.read_text())
    assert d["model"] == "nn-velocity" and d["training"]["chosen_seed"] == 4
    out = tmp_path / "sim.csv"
    r = exleaf("simulate", net, csv, "-o", out)
    assert r.returncode == 0, r.stderr
    F = pd.read_csv(out)["force_predicted"].to_numpy()
    np.testing.assert_allclose(F, load_network(net).simulate(sig.displacement, sig.time), rtol=1e-9)
    assert nrmse(force, F) < 0.05


def test_cli_bad_input_one_line_and_no_file(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,displacement\n0,0\n1,-0.01\n")
    net = tmp_path / "net.json"
    r = exleaf("train", bad, "-o", net)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "force" in r.stderr
    assert not net.exists()
    r = exleaf("train", bad, "-o", tmp_path / "net.pkl")
    assert r.returncode == 2 and ".json or .npz" in r.stderr


def test_cli_trains_the_rate_independent_kind_to_npz(tmp_path):
    sig = signal1([-0.07, -0.05], [0.005, 0.015], period=10.0, cycles=1, fs=10.0)
    csv = tmp_path / "s1.csv"
    force = write_record(csv, sig)
    out = tmp_path / "ri.npz"
    r = exleaf("train", csv, "--kind", "rate-independent", "--arch", "3-6-1", "-o", out)
    assert r.returncode == 0, r.stderr
    law = load_network(out)
    assert isinstance(law, TurningPointNetwork) and law.reversal_tolerance >= 0.0
    assert nrmse(force, law.simulate(sig.displacement)) < 0.05
