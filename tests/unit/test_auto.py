"""``identify --model auto`` (exleaf.fit.auto) and the test springs of exleaf.experiments.test_springs."""

import json

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.metrics import cycle_bounds, dissipated_energy_per_cycle, loop_area, work
from exleaf.analysis.signals import random_signal
from exleaf.cli import main as cli_main
from exleaf.errors import ExleafError
from exleaf.experiments import test_springs as springs
from exleaf.fit.auto import CANDIDATES, TIE, best_epls, choose, identify_auto, split_index
from exleaf.laws import EPLS
from exleaf.laws.registry import load_law
from exleaf.params import EPLSParams

#: the kinds without the slower curved envelopes: enough to tell the families apart
QUICK = ("elastic-linear", "elastic-nonlinear", "masing", "fancher", "exudyn-friction")


def epls_record(seed=0, duration=60.0, fs=10.0):
    p = EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88)
    sig = random_signal(-0.1, -0.02, duration=duration, fs=fs, seed=seed)
    rng = np.random.default_rng(seed)
    F = EPLS(p).simulate(sig.displacement)
    return sig.time, sig.displacement + rng.normal(0, 1e-5, F.size), F + rng.normal(0, 50.0, F.size)


def test_auto_picks_epls_on_an_epls_spring_and_is_deterministic():
    t, x, F = epls_record()
    p1, fit1 = identify_auto(t, x, F, candidates=QUICK)
    p2, fit2 = identify_auto(t, x, F, candidates=QUICK)
    assert fit1["auto"]["winner"] in ("elastic-linear", "elastic-nonlinear")
    assert json.dumps(fit1, sort_keys=True) == json.dumps(fit2, sort_keys=True)
    assert p1 == p2
    rows = {r["law"]: r for r in fit1["auto"]["table"]}
    assert set(rows) == set(QUICK)
    assert rows[fit1["auto"]["winner"]]["nrmse_held_out"] < 0.005
    assert fit1["auto"]["split"]["held_out_samples"] == len(x) - fit1["auto"]["split"]["fitted_samples"] > 0


def test_auto_picks_fancher_or_an_equally_good_law_on_a_fancher_spring():
    sig, F, _ = springs.test_record("fancher-b3", "random", seed=0, fs=10.0, duration=80.0)
    _, fit = identify_auto(sig.time, sig.displacement, F, candidates=QUICK)
    rows = {r["law"]: r for r in fit["auto"]["table"]}
    winner = fit["auto"]["winner"]
    assert winner == "fancher" or rows[winner]["nrmse_held_out"] <= 1.1 * rows["fancher"]["nrmse_held_out"] + 1e-3
    assert rows[winner]["nrmse_held_out"] < 0.01


def test_choice_prefers_fewer_parameters_within_the_tie():
    rows = [
        {"law": "fancher", "nrmse_held_out": 0.0100, "parameters": 25},
        {"law": "elastic-nonlinear", "nrmse_held_out": 0.0100 * (1 + 0.5 * TIE), "parameters": 4},
        {"law": "exudyn-friction", "nrmse_held_out": 0.05, "parameters": 4},
        {"law": "masing", "error": "failed"},
    ]
    assert choose(rows) == "elastic-nonlinear"
    rows[1]["nrmse_held_out"] = 0.0100 * (1 + 3 * TIE)
    assert choose(rows) == "fancher"


def test_split_of_an_outer_loop_and_a_short_record():
    sig, _, _ = springs.test_record("iwan-uniform", "outer")
    s, held = split_index(sig.displacement)
    assert held and s == round(0.7 * len(sig.displacement))
    x = np.linspace(-0.1, -0.02, 40)  # no reversal at all: nothing held out
    assert split_index(x) == (40, False)


@pytest.mark.slow
def test_cli_writes_the_winner_with_its_table(tmp_path):
    t, x, F = epls_record(duration=40.0)
    rec = tmp_path / "rec.csv"
    pd.DataFrame({"time": t, "displacement": x, "force": F}).to_csv(rec, index=False)
    out = tmp_path / "auto.json"
    assert cli_main(["identify", str(rec), "--model", "auto", "-o", str(out), "-q"]) == 0
    d = json.loads(out.read_text())
    table = d["fit"]["auto"]["table"]
    assert [r["law"] for r in table] == list(CANDIDATES)
    assert d["fit"]["auto"]["winner"].startswith("elastic-")
    assert d["fit"]["auto"]["refit"]["on"] == "whole record"
    law = load_law(out)
    assert np.all(np.isfinite(law.simulate(x)))


@pytest.mark.parametrize("name", sorted(springs.TEST_SPRINGS))
def test_test_springs_are_reproducible_and_dissipate_their_loop_area(name):
    a = springs.test_record(name, "random", seed=3, duration=30.0)
    b = springs.test_record(name, "random", seed=3, duration=30.0)
    c = springs.test_record(name, "random", seed=4, duration=30.0)
    assert np.array_equal(a[0].displacement, b[0].displacement) and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[1], c[1])
    sig, _, F = springs.test_record(name, "outer", noise=False)
    x = sig.displacement
    bounds = cycle_bounds(x)
    assert bounds
    for i, j in bounds:
        e = work(x[i : j + 1], F[i : j + 1])
        assert e > 0  # a passive spring dissipates
        assert e == pytest.approx(-loop_area(x[i : j + 1], F[i : j + 1]), rel=1e-9)  # clockwise loop
    assert dissipated_energy_per_cycle(x, F) > 0
    assert np.all(np.diff(F) * np.diff(x) >= -1e-9 * np.ptp(F) * np.ptp(x))  # positive tangent stiffness


def test_sine_records_and_bouc_wen_bound():
    spring = springs.TEST_SPRINGS["boucwen-progressive"].law
    sig, _, F = springs.test_record("boucwen-progressive", "sine", noise=False)
    z = (F / spring.k - spring.alpha * sig.displacement) / (1.0 - spring.alpha)
    assert np.max(np.abs(z)) <= spring.z_max * (1 + 1e-6)
    assert set(springs.ASIDE) <= set(springs.TEST_SPRINGS)


def test_cli_auto_refuses_the_options_of_one_law(tmp_path, capsys):
    t, x, F = epls_record(duration=20.0)
    rec = tmp_path / "rec.csv"
    pd.DataFrame({"time": t, "displacement": x, "force": F}).to_csv(rec, index=False)
    assert cli_main(["identify", str(rec), "--model", "auto", "--envelope", "curve"]) == 2
    assert "--envelope do(es) not apply to --model auto" in capsys.readouterr().err


def test_best_epls_takes_the_variant_that_generated_the_record_and_refuses_other_kinds():
    t, x, F = epls_record(duration=30.0)
    winner, fits, table = best_epls(t, x, F, candidates=("elastic-linear", "elastic-nonlinear", "elastic-nonlinear-exp"))
    rows = {r["law"]: r for r in table}
    # the record is elastic-nonlinear EPLS with noise: that variant fits it to the noise; the lines of
    # elastic-linear miss its transition and the exponential transition has another shape, neither ties
    assert winner == "elastic-nonlinear" and rows[winner]["nrmse"] < 0.001
    assert all(r["nrmse"] > (1 + TIE) * rows[winner]["nrmse"] for n, r in rows.items() if n != winner)
    assert [r["parameters"] for r in table] == [3, 4, 5]
    assert fits[winner][0].model == "elastic-nonlinear"
    with pytest.raises(ExleafError, match="not EPLS"):
        best_epls(t, x, F, candidates=("masing",))
