"""The tabulated exponential law (Fancher et al., SAE 800905) in the Exudyn leaf-spring connector:
compiled (:mod:`exleaf.exudyn.fancher_connector`) equal to the core law on the rig, across table
knots and reversals inside one step, under forced step rejections and repeated Newton
iterations; and the command line that makes, identifies and simulates such a spring."""

import json

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.signals import Signal, random_signal
from exleaf.laws.fancher import Fancher, FancherParams, Table

exu = pytest.importorskip("exudyn")
from rejection import law_state_after, settings, solve_disturbed  # noqa: E402

pytestmark = pytest.mark.exudyn

LOADING = Table((-0.12, -0.09, -0.06, -0.04, -0.02, 0.0), (-1.45e5, -9.4e4, -5.6e4, -3.5e4, -1.6e4, -1.5e3), "loading")
UNLOADING = Table((-0.12, -0.10, -0.07, -0.05, -0.02, 0.0), (-1.30e5, -1.0e5, -6.0e4, -3.9e4, -1.3e4, 1.0e3), "unloading")
APPROACHES = ("closed-form", "integrated")


def law(approach):
    return Fancher(FancherParams(LOADING, UNLOADING, 0.004, approach))


def rig_force(law, sig, compiled=True):
    from exleaf.exudyn.rig import build_rig

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    spring, force_sensor, tau = build_rig(mbs, law, sig.time, sig.displacement, compiled=compiled)
    x_sensor = mbs.AddSensor(
        exu.itemInterface.SensorObject(objectNumber=spring.object, storeInternal=True, outputVariableType=exu.OutputVariableType.Displacement)
    )
    mbs.Assemble()
    mbs.SolveDynamic(settings(len(sig) - 1, tau[-1]), solverType=exu.DynamicSolverType.GeneralizedAlpha)
    return mbs.GetSensorStoredData(x_sensor)[:, 1], mbs.GetSensorStoredData(force_sensor)[:, 1], spring.state(mbs)


def jumps():
    """Steps of up to 14 cm: many knots and reversals inside one step, beyond the tables too."""
    x = np.random.default_rng(1).uniform(-0.13, 0.01, 300)
    return Signal(np.arange(300) * 0.1, x, "jumps")


@pytest.mark.parametrize("approach", APPROACHES)
@pytest.mark.parametrize("signal", ["random", "jumps"])
def test_compiled_fancher_equals_the_core_law_on_the_rig(approach, signal):
    f = law(approach)
    sig = jumps() if signal == "jumps" else random_signal(-0.11, -0.01, duration=60.0, fs=20.0, cutoff=0.5, seed=3)
    x, F, state = rig_force(f, sig)
    F_core = f.simulate(x)
    if signal == "jumps":
        steps = np.abs(np.diff(x))
        assert steps.max() > 0.1  # several knots inside one step
    assert np.max(np.abs(F - F_core)) <= 1e-9 * np.max(np.abs(F_core))
    np.testing.assert_allclose(state, law_state_after(f, x), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("approach", APPROACHES)
@pytest.mark.parametrize("compiled", [True, False])
def test_rejections_and_repeated_iterations_do_not_change_the_fancher_history(approach, compiled):
    f = law(approach)
    sig = random_signal(-0.07, -0.03, duration=30.0, fs=5.0, cutoff=0.4, seed=7)
    run = solve_disturbed(f, sig, compiled=compiled)
    assert run.count["repeats"] > 20 and run.count["rejections"] > 5
    F_core = f.simulate(run.x)
    assert np.sum(np.diff(np.sign(np.diff(run.x))) != 0) > 10  # reversals happened
    assert np.max(np.abs(run.F - F_core)) <= 1e-9 * np.max(np.abs(F_core))
    np.testing.assert_allclose(run.spring.state(run.mbs), law_state_after(f, run.x), rtol=1e-9, atol=1e-9)


def test_bench_has_the_fancher_rows():
    from exleaf.experiments.bench import run_bench

    report = run_bench(steps=300, variants=["fancher-closed-form", "fancher-integrated"], repeats=1)
    assert {"fancher-closed-form", "fancher-integrated"} <= set(report["results"])
    assert all(r["ratio_to_native"] > 0 for r in report["results"].values())


@pytest.mark.slow
def test_envelope_identify_and_simulate_on_the_command_line(tmp_path):
    from test_cli import exleaf

    from exleaf.experiments.trailer import trailer_record, trailer_spring

    truth = trailer_spring()
    x = np.asarray(truth.loading.displacement)
    pd.DataFrame({"displacement": x, "loading_force": truth.loading.force, "unloading_force": truth.unloading.force}).to_csv(
        tmp_path / "curves.csv", index=False
    )
    r = exleaf("envelope", tmp_path / "curves.csv", "--model", "fancher", "--beta", truth.beta, "-o", tmp_path / "tables.json")
    assert r.returncode == 0, r.stderr
    made = json.loads((tmp_path / "tables.json").read_text())
    assert made["model"] == "fancher" and made["approach"] == "closed-form"
    assert FancherParams.from_dict(made).loading == truth.loading

    sig, F, _ = trailer_record("outer")
    pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": F}).to_csv(tmp_path / "outer.csv", index=False)
    r = exleaf("identify", tmp_path / "outer.csv", "--model", "fancher", "--report", tmp_path / "report.json", "-o", tmp_path / "fitted.json")
    assert r.returncode == 0, r.stderr
    assert "fancher, table envelopes: NRMSE" in r.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["model"] == "fancher" and report["nrmse"] < 0.01 and abs(report["energy_error"]) < 0.05
    assert set(report["noise"]) == {"displacement", "force"} and "beta" in report["parameters"]

    rand, _, F_true = trailer_record("random", seed=1, noise=False)
    pd.DataFrame({"time": rand.time[:600], "displacement": rand.displacement[:600]}).to_csv(tmp_path / "input.csv", index=False)
    predicted = {}
    for engine in ("core", "exudyn"):
        r = exleaf("simulate", tmp_path / "tables.json", tmp_path / "input.csv", "--engine", engine, "-o", tmp_path / f"predicted_{engine}.csv")
        assert r.returncode == 0, r.stderr
        predicted[engine] = pd.read_csv(tmp_path / f"predicted_{engine}.csv")["force_predicted"].to_numpy()
    np.testing.assert_allclose(predicted["core"], F_true[:600], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(predicted["exudyn"], predicted["core"], rtol=0, atol=1e-6 * np.ptp(F_true))


@pytest.mark.parametrize(
    "args, message",
    [
        (["--model", "fancher"], "needs the decay length --beta"),
        (["--model", "fancher", "--beta", "0.004", "-k", "2e6"], "do(es) not apply to --model fancher"),
        (["--beta", "0.004", "-k", "2e6"], "--beta goes with --model fancher"),
        (["--model", "fancher", "--beta", "-1"], "beta must be positive"),
    ],
)
def test_envelope_refuses_bad_fancher_options_with_one_line(tmp_path, args, message):
    from test_cli import exleaf

    pd.DataFrame({"displacement": [-0.1, -0.05, 0.0], "loading_force": [-1.1e5, -5.2e4, -1e3], "unloading_force": [-1.0e5, -4.8e4, 1e3]}).to_csv(
        tmp_path / "curves.csv", index=False
    )
    r = exleaf("envelope", tmp_path / "curves.csv", *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]


@pytest.mark.slow
def test_a_campaign_runs_a_fancher_model_file(tmp_path):
    """A campaign names the Fancher parameter file like any model file (``{spring}`` replaced);
    core and Exudyn engines give the same prediction of the random record."""
    from exleaf.campaign import run_campaign
    from exleaf.experiments.trailer import trailer_record
    from exleaf.fit.fancher import identify_fancher

    (tmp_path / "rec").mkdir()
    for signal in ("outer", "random"):
        sig, F, _ = trailer_record(signal, seed=1)
        pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": F}).to_csv(
            tmp_path / "rec" / f"trailer_normal_{signal}.csv", index=False
        )
    sig, F, _ = trailer_record("outer")
    params, _ = identify_fancher(sig.time, sig.displacement, F)
    (tmp_path / "trailer_fancher.json").write_text(params.to_json())
    (tmp_path / "c.toml").write_text(
        '[campaign]\nname = "fancher"\nrecords = "rec"\n\n[[runs]]\n'
        'stage = "spring-only"\nengine = ["core", "exudyn"]\nsolver = "static"\n'
        'springs = ["trailer"]\nlayouts = ["normal"]\nsignals = ["random"]\n'
        'models = ["{spring}_fancher.json"]\n'
    )
    run_campaign(tmp_path / "c.toml", tmp_path / "out", workers=1, progress=False, report=False)
    runs = pd.read_csv(tmp_path / "out" / "runs.csv")
    runs = runs[runs["task"] != "identify"] if "task" in runs else runs
    assert set(runs["model"]) == {"trailer_fancher"} and set(runs["status"]) == {"ok"}
    assert len(runs) == 2 and runs["nrmse"].max() < 0.01
    assert abs(runs["nrmse"].iloc[0] - runs["nrmse"].iloc[1]) < 1e-9
