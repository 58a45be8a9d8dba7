"""Campaign files: parsing, line-located errors before any run, expansion, the stage tasks.

These tests execute no campaign through an executor (see ``test_campaign_exec.py``); the task
functions are called directly, in this process.
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tomllib

from exleaf.analysis.metrics import nrmse
from exleaf.analysis.signals import outer_loop, random_signal
from exleaf.campaign import CampaignError, expand, load_campaign, run_campaign
from exleaf.campaign.lines import KeyLines
from exleaf.campaign.runner import payload
from exleaf.campaign.stages import STAGES, Stage, register_stage
from exleaf.campaign.tasks import execute
from exleaf.cli import main
from exleaf.laws import EPLS
from exleaf.params import TABLE_3_4, EPLSParams, params_to_json
from exleaf.paths import data_dir

TRUE = EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)


def write_records(folder, layouts=("normal", "min"), n_random=301):
    """EPLS records of a 'multileaf' spring at the given layouts (Eq. 3.8), 30 N force noise."""
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(3)
    for lay in layouts:
        law = EPLS(TRUE.with_layout(TABLE_3_4[lay]))
        for name, sig in (
            ("outer", outer_loop(-0.08, -0.01, period=10, cycles=2, fs=10)),
            ("random", random_signal(-0.08, -0.01, duration=(n_random - 1) / 10, fs=10, seed=1)),
        ):
            F = law.simulate(sig.displacement) + rng.normal(0, 30.0, len(sig.time))
            pd.DataFrame({"time": sig.time, "displacement": sig.displacement, "force": F}).to_csv(folder / f"multileaf_{lay}_{name}.csv", index=False)
    return folder


SPRING_ONLY_RUN = """\
[[runs]]
stage = "spring-only"
springs = ["multileaf"]
layouts = ["normal", "min"]
signals = ["outer", "random"]
models = ["elastic-linear", "elastic-nonlinear", "linear"]
"""

GOOD = (
    """\
[campaign]
name = "check"
records = "rec"

"""
    + SPRING_ONLY_RUN
)


@pytest.fixture
def folder(tmp_path):
    write_records(tmp_path / "rec")
    return tmp_path


def campaign_file(folder, text, name="c.toml"):
    path = folder / name
    path.write_text(text)
    return path


def line_of(text, needle):
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


# -- line numbers ------------------------------------------------------------------------------


def test_key_lines_follow_tables_arrays_and_multiline_values():
    text = """\
# comment
[campaign]
name = "x"   # trailing
description = '''
key = "not a key"
'''
[[runs]]
stage = "a"
signals = [
  "outer",
  "random",
]
parameters.yield_fraction = [0.8]
[[runs]]
stage = "b"
[runs.factors]
"k" = 2
inline = { a = 1, b = 2 }
"""
    data = tomllib.loads(text)  # the scanner runs on valid TOML only
    assert data["runs"][1]["factors"]["k"] == 2
    lines = KeyLines(text)
    assert lines.line(("campaign", "name")) == 3
    assert lines.line(("campaign", "key")) == 2  # inside a string: not a key, falls back
    assert lines.line(("runs", 0, "stage")) == 8
    assert lines.line(("runs", 0, "signals")) == 9
    assert lines.line(("runs", 0, "parameters", "yield_fraction")) == 13
    assert lines.line(("runs", 1, "stage")) == 15
    assert lines.line(("runs", 1, "factors", "k")) == 17
    assert lines.line(("runs", 1, "factors", "inline", "a")) == 18
    assert lines.line(("runs", 1)) == 14


# -- errors before any run ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "bad, needle, expect",
    [
        ('enginee = "core"', "enginee", "unknown key 'enginee'"),
        ("parameters.yield_fraction = [0.9, 1.5]", "yield_fraction", "yield_fraction must lie in (0, 1], got 1.5"),
        ("factors.k_L = [0.0]", "k_L", "factor for k_L must be positive"),
        ("parameters = { k = 1e6, k_L = 2e6 }", "parameters", "need k > k_L"),
        ('engine = "abaqus"', "engine", "unknown value 'abaqus'"),
    ],
)
def test_bad_group_key_names_its_line(folder, bad, needle, expect):
    text = GOOD.replace('models = ["elastic-linear", "elastic-nonlinear", "linear"]', 'models = ["elastic-nonlinear"]\n' + bad)
    path = campaign_file(folder, text)
    with pytest.raises(CampaignError) as e:
        expand(load_campaign(path))
    assert f"{path}:{line_of(text, needle)}:" in str(e.value)
    assert expect in str(e.value)


def test_missing_record_names_the_signals_line_and_nothing_runs(folder):
    text = GOOD.replace('signals = ["outer", "random"]', 'signals = ["outer", "signal1"]')
    path = campaign_file(folder, text)
    out = folder / "results"
    with pytest.raises(CampaignError) as e:
        run_campaign(path, out, workers=1, progress=False)
    msg = str(e.value)
    assert f"{path}:{line_of(text, 'signals =')}: runs[0].signals: record not found" in msg
    assert "multileaf_normal_signal1.csv" in msg
    assert not out.exists()  # failed before any run (and before any results folder)


def test_missing_identification_record_names_the_identification_line(folder):
    text = GOOD + '\n[identification]\nsignal = "signal1"\n'
    path = campaign_file(folder, text)
    with pytest.raises(CampaignError) as e:
        expand(load_campaign(path))
    assert f":{line_of(text, 'signal = ')}: identification.signal: record not found" in str(e.value)


def test_impossible_parameter_for_a_parameter_file_is_found_at_expansion(folder):
    (folder / "p.json").write_text(params_to_json(TRUE))
    text = (
        GOOD.replace('models = ["elastic-linear", "elastic-nonlinear", "linear"]', 'models = ["elastic-nonlinear"]\nfactors.k_L = [1.0, 3.0]')
        + '\n[springs.multileaf]\nparams = { elastic-nonlinear = "p.json" }\n'
    )
    path = campaign_file(folder, text)
    with pytest.raises(CampaignError) as e:
        expand(load_campaign(path))
    assert f":{line_of(text, 'factors.k_L')}: runs[0].factors: impossible for multileaf/elastic-nonlinear" in str(e.value)
    assert "k > k_L" in str(e.value)


def test_unknown_stage_and_top_level_key(folder):
    text = GOOD.replace('stage = "spring-only"', 'stage = "wind-tunnel"')
    with pytest.raises(
        CampaignError,
        match=rf"c.toml:{line_of(text, 'stage =')}: runs\[0\].stage: "
        r"unknown stage 'wind-tunnel'; known: spring-only, layouts",
    ):
        load_campaign(campaign_file(folder, text))
    text = GOOD + "\n[sweeps]\nx = 1\n"
    with pytest.raises(CampaignError, match=rf":{line_of(text, '[sweeps]')}: sweeps: unknown key 'sweeps'"):
        load_campaign(campaign_file(folder, text))


def test_broken_toml_and_cli_one_line_exit_2(folder, capsys):
    path = campaign_file(folder, GOOD.replace('name = "check"', 'name = "check'))
    assert main(["campaign", "run", str(path), "-o", str(folder / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("exleaf: error: ") and "invalid TOML" in err and "line 2" in err
    assert len(err.splitlines()) == 1


# -- expansion ---------------------------------------------------------------------------------


def test_expansion_counts_ids_and_dedup(folder):
    text = (
        GOOD
        + """
[[runs]]
name = "again"
stage = "spring-only"
engine = ["core", "exudyn"]
springs = ["multileaf"]
signals = ["random"]
models = ["elastic-nonlinear"]
solver = ["static", "dynamic"]
"""
    )
    plan = expand(load_campaign(campaign_file(folder, text)))
    tasks = [r.task for r in plan.runs]
    # 3 identifications; 2*2*3 = 12 runs; the second group: core (solver irrelevant: one run, the
    # same as the first group's normal/random/elastic-nonlinear one) + exudyn static + dynamic
    assert tasks.count("identify") == 3
    assert tasks.count("evaluate") == 12 + 2
    assert len({r.id for r in plan.runs}) == len(plan.runs)
    shared = [r for r in plan.runs if r.labels == ["runs[0]", "again"]]
    assert len(shared) == 1 and shared[0].spec["options"] == {"engine": "core", "solver": None}
    # the id is a content address: the same campaign expands to the same ids; a changed record
    # changes the ids of the runs that read it
    again = expand(load_campaign(folder / "c.toml"))
    assert [r.id for r in again.runs] == [r.id for r in plan.runs]
    rec = folder / "rec" / "multileaf_min_outer.csv"
    rec.write_text(rec.read_text() + "\n")
    changed = {r.id for r in expand(load_campaign(folder / "c.toml")).runs}
    moved = [r for r in plan.runs if r.id not in changed]
    assert moved and all(r.spec["record"]["name"] == "multileaf_min_outer.csv" for r in moved)


# -- tasks, in this process --------------------------------------------------------------------


def _results_of(plan):
    results = {}
    for run in plan.runs:
        res = execute(payload(run, results))
        results[run.id] = res
    return results


def test_tasks_identify_then_evaluate_with_layout_transfer(folder):
    text = (
        GOOD
        + """
[[runs]]
name = "perturbed"
stage = "spring-only"
springs = ["multileaf"]
layouts = ["min"]
signals = ["random"]
models = ["elastic-nonlinear"]
factors.k_L = [1.02]
"""
    )
    plan = expand(load_campaign(campaign_file(folder, text)))
    results = _results_of(plan)
    assert all(r["status"] == "ok" for r in results.values()), [r["error"] for r in results.values()]
    ident = next(results[r.id] for r in plan.runs if r.task == "identify" and r.spec["model"]["name"] == "elastic-nonlinear")
    assert ident["params"]["k_L"] == pytest.approx(TRUE.k_L, rel=0.01)
    # identified at the normal layout, carried to 'min' by Eq. 3.8: fits the min record to the noise
    ev = {
        (r.spec["layout"]["name"], r.spec["signal"], r.spec["model"]["name"], json.dumps(r.spec["factors"])): results[r.id]
        for r in plan.runs
        if r.task == "evaluate"
    }
    assert ev[("min", "random", "elastic-nonlinear", "{}")]["metrics"]["nrmse"] < 0.002
    assert ev[("min", "random", "linear", "{}")]["metrics"]["nrmse"] > 0.01
    # the factor is applied to the identified k_L: an independent computation of the same run
    df = pd.read_csv(folder / "rec" / "multileaf_min_random.csv")
    from exleaf.params import params_from_dict

    p = params_from_dict(ident["params"])
    from dataclasses import replace

    law = EPLS(replace(p, k_L=1.02 * p.k_L).with_layout(TABLE_3_4["min"]))
    expected = nrmse(df["force"].to_numpy(), law.simulate(df["displacement"].to_numpy()))
    got = ev[("min", "random", "elastic-nonlinear", '{"k_L": 1.02}')]
    assert got["metrics"]["nrmse"] == pytest.approx(expected, rel=1e-9)
    assert got["row"]["k_L"] == pytest.approx(law.params.k_L, rel=1e-12)


def test_a_failing_run_is_a_result_with_its_error(folder):
    text = GOOD.replace('models = ["elastic-linear", "elastic-nonlinear", "linear"]', 'models = ["elastic-nonlinear"]\nfactors.k_L = [3.0]')
    plan = expand(load_campaign(campaign_file(folder, text)))
    results = _results_of(plan)
    bad = [results[r.id] for r in plan.runs if r.task == "evaluate"]
    assert bad and all(r["status"] == "failed" and "need k > k_L" in r["error"] for r in bad)


def test_registered_stage_is_accepted_and_called(folder):
    calls = []

    def probe(spec):
        calls.append(spec["options"]["gain"])
        return {"metrics": {"nrmse": 0.5 * float(spec["options"]["gain"])}, "cost_s": 0.0, "row": {}}

    register_stage(Stage("probe-stage", probe, options={"gain": (("1", "2"), "1")}))
    try:
        text = GOOD.replace('stage = "spring-only"', 'stage = "probe-stage"\ngain = ["1", "2"]')
        plan = expand(load_campaign(campaign_file(folder, text)))
        results = _results_of(plan)
        ev = [results[r.id] for r in plan.runs if r.task == "evaluate"]
        assert len(ev) == 2 * 2 * 2 * 3 and sorted({r["metrics"]["nrmse"] for r in ev}) == [0.5, 1.0]
        assert calls.count("2") == 12
    finally:
        STAGES.pop("probe-stage")


# -- the shipped campaigns -----------------------------------------------------------------------

SHIPPED = sorted((Path(__file__).resolve().parents[2] / "campaigns").glob("*.toml"))


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_campaigns_are_valid(path, tmp_path):
    campaign = load_campaign(path)
    assert campaign.groups or campaign.sensitivities or campaign.optimisations
    # with records present (stand-ins here, named as in data/rig), every run expands
    springs = (
        {s for g in campaign.groups for s in g.springs} | {s.spring for s in campaign.sensitivities} | {o.spring for o in campaign.optimisations}
    )
    signals = (
        {s for g in campaign.groups for s in g.signals}
        | {campaign.identify_signal}
        | {s.signal for s in campaign.sensitivities}
        | {s for o in campaign.optimisations for s in o.signals}
    )
    layouts = {lay for g in campaign.groups for lay in g.layouts} | {campaign.identify_layout}
    write_records(tmp_path, layouts=sorted(layouts))
    for spring in springs:
        for lay in layouts:
            for sig in signals:
                target = tmp_path / f"{spring}_{lay}_{sig}.csv"
                if not target.exists():
                    target.write_text((tmp_path / f"multileaf_{lay}_random.csv").read_text())
    text = path.read_text().replace('records = "../data/rig"', f'records = "{tmp_path}"')
    text = text.replace('"../data/', f'"{path.parents[1] / "data"}/')  # the shipped model files, from the copy
    copy = tmp_path / path.name
    copy.write_text(text)
    plan = expand(load_campaign(copy))
    assert plan.runs and all(r.paths.get("record") is None or r.paths["record"].is_file() for r in plan.runs)


def test_network_model_file_runs_as_is_and_refuses_parameters(folder):
    from exleaf.laws.network import TurningPointNetwork
    from exleaf.laws.network_files import save_network
    from exleaf.laws.network_mlp import MLP
    from exleaf.laws.registry import load_law

    net = MLP((3, 2, 1), np.linspace(-1, 1, 11), [-0.08, -0.07, -8e4], [-0.01, 0.07, -1e4], -8e4, -1e4)
    (folder / "nets").mkdir()
    save_network(TurningPointNetwork(net), folder / "nets" / "multileaf_tp.json")
    text = GOOD.replace('models = ["elastic-linear", "elastic-nonlinear", "linear"]', 'models = ["nets/{spring}_tp.json"]')
    plan = expand(load_campaign(campaign_file(folder, text)))
    assert [r.task for r in plan.runs] == ["evaluate"] * 4  # nothing to identify
    results = _results_of(plan)
    law = load_law(folder / "nets" / "multileaf_tp.json")
    for run in plan.runs:
        df = pd.read_csv(folder / "rec" / run.spec["record"]["name"])
        expected = nrmse(df["force"].to_numpy(), law.simulate(df["displacement"].to_numpy(), df["time"].to_numpy()))
        assert results[run.id]["metrics"]["nrmse"] == pytest.approx(expected, rel=1e-12)
    bad = text.replace('models = ["nets/{spring}_tp.json"]', 'models = ["nets/{spring}_tp.json"]\nfactors.k = [1.1]')
    with pytest.raises(CampaignError, match=rf":{line_of(bad, 'factors.k')}: runs\[0\].factors.k: k needs a physics"):
        load_campaign(campaign_file(folder, bad))
    missing = text.replace("_tp.json", "_other.json")
    with pytest.raises(CampaignError, match=rf":{line_of(missing, 'models =')}: runs\[0\].models: model file not found"):
        load_campaign(campaign_file(folder, missing))


def test_hanger_layout_runs_epls_with_continuous_loaded_length(folder):
    from exleaf.geometry.hanger_files import load_geometry
    from exleaf.laws.epls_variable import EPLSVariable
    from exleaf.params import params_from_dict

    hangers = data_dir() / "hangers" / "arc_R100_normal.json"
    rec = folder / "rec"
    (rec / "multileaf_curved_random.csv").write_text((rec / "multileaf_normal_random.csv").read_text())
    text = (
        GOOD.replace('layouts = ["normal", "min"]', 'layouts = ["curved"]')
        .replace('signals = ["outer", "random"]', 'signals = ["random"]')
        .replace('"elastic-linear", "elastic-nonlinear", "linear"', '"elastic-nonlinear"')
        + f"""
[layouts.curved]
hangers = "{hangers}"

[springs.multileaf]
camber_radius = 1.5
"""
    )
    plan = expand(load_campaign(campaign_file(folder, text)))
    results = _results_of(plan)
    ident, run = plan.runs
    res = results[run.id]
    assert res["status"] == "ok", res["error"]
    assert run.spec["hangers"]["name"] == "arc_R100_normal.json"
    p = params_from_dict(results[ident.id]["params"])
    geo = load_geometry(hangers, camber_radius=1.5)
    df = pd.read_csv(rec / "multileaf_curved_random.csv")
    law = EPLSVariable(p.with_layout(geo.hangers.layout) if p.layout != geo.hangers.layout else p, geo)
    expected = nrmse(df["force"].to_numpy(), law.simulate(df["displacement"].to_numpy()))
    assert res["metrics"]["nrmse"] == pytest.approx(expected, rel=1e-12)
    # the moving contact changes the prediction against fixed spans (same record, same parameters)
    fixed = nrmse(df["force"].to_numpy(), EPLS(p).simulate(df["displacement"].to_numpy()))
    assert abs(res["metrics"]["nrmse"] - fixed) > 1e-4
    linear = text.replace('"elastic-nonlinear"', '"linear"')
    with pytest.raises(CampaignError, match=r"runs\[0\].layouts: layout 'curved' has a hanger geometry"):
        expand(load_campaign(campaign_file(folder, linear)))


class _FlakyPool:
    """An executor whose worker dies under the given runs (as a segfaulting process would)."""

    def __init__(self, victims, times):
        self.workers, self.description, self.executor = 2, "flaky", self
        self.victims, self.times, self.restarts, self.crashes = victims, times, 0, {}

    def submit(self, fn, job):
        from concurrent.futures import Future
        from concurrent.futures.process import BrokenProcessPool

        f = Future()
        if job["id"] in self.victims and self.crashes.get(job["id"], 0) < self.times:
            self.crashes[job["id"]] = self.crashes.get(job["id"], 0) + 1
            f.set_exception(BrokenProcessPool("a child process terminated abruptly"))
        else:
            f.set_result(fn(job))
        return f

    def restart(self):
        self.restarts += 1


@pytest.mark.parametrize("times", [1, 2])
def test_a_dead_worker_is_survived_once_and_recorded_twice(folder, times):
    from contextlib import contextmanager

    from exleaf.campaign import ExecutorChoice, ResultStore, execute_plan

    plan = expand(load_campaign(campaign_file(folder, GOOD)))
    victim = next(r.id for r in plan.runs if r.task == "evaluate")
    pool = _FlakyPool({victim}, times)

    class Flaky(ExecutorChoice):
        @contextmanager
        def open(self, workers=None):
            yield pool

    session = execute_plan(plan, folder / "out", Flaky(2), progress=False)
    table = ResultStore(folder / "out").table().set_index("run_id")
    assert pool.restarts == times and session["runs"] == len(plan.runs)
    if times == 1:
        assert (table["status"] == "ok").all()
    else:
        assert table.loc[victim, "status"] == "failed"
        assert table.loc[victim, "error"] == "a worker process died while running it (twice)"
        assert (table.drop(victim)["status"] == "ok").all()
