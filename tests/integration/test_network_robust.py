"""Networks that generalise whatever the seed (issue 16): force band, held-out records, seeds,
the reversal tolerance at few samples per reversal, out-of-range warnings."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.signals import outer_loop, random_signal, signal1
from exleaf.errors import ExleafError
from exleaf.experiments.aside import ASIDE_SPRINGS
from exleaf.fit.training import FIVE_SEEDS, Record, TrainingOptions, auto_reversal_tolerance, enclosing_band, seed_spread, train_network
from exleaf.laws.fancher import QuadraticFancher
from exleaf.laws.network import ForceBand, TurningPointNetwork
from exleaf.laws.network_files import load_network, save_network
from exleaf.laws.network_mlp import MLP


def coarse_aside_records(name, fs=1.0):
    """Outer loop, minor loops and a random record of an aside spring at 5-14 samples per
    reversal, with 10 um / 50 N sensor noise."""
    params, (lo, hi), _ = ASIDE_SPRINGS[name]
    span = hi - lo
    law = QuadraticFancher(params)
    rng = np.random.default_rng(0)
    signals = (
        outer_loop(lo, hi, period=20.0, cycles=2, fs=fs),
        signal1(lo + span * np.array([0.2, 0.4, 0.6, 0.8]), span * np.array([0.04, 0.1, 0.18]), period=10.0, cycles=2, fs=fs),
        random_signal(lo, hi, duration=600.0, fs=fs, cutoff=0.08, seed=7),
    )
    out = []
    for sig in signals:
        F = law.simulate(sig.displacement)
        out.append(Record(sig.time, sig.displacement + rng.normal(0, 1e-5, F.size), F + rng.normal(0, 50.0, F.size), sig.name))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ASIDE_SPRINGS))
def test_every_seed_predicts_an_unseen_random_record_of_a_spring_never_developed_on(name):
    outer, minor, rnd = coarse_aside_records(name)
    errors = seed_spread([outer, minor], rnd, kind="rate-independent", architecture="3-15-1", reversal_tolerance="auto")
    assert list(errors) == list(FIVE_SEEDS)
    assert max(errors.values()) < 0.03, errors


def test_without_the_band_a_seed_drifts_on_the_unseen_record():
    # the failure the band removes, with the dead band the old noise estimate gave (5.6 mm)
    outer, minor, rnd = coarse_aside_records("parabolic-like")
    free = seed_spread([outer, minor], rnd, seeds=(6,), kind="rate-independent", reversal_tolerance=5.6e-3, force_band=False)
    banded = seed_spread([outer, minor], rnd, seeds=(6,), kind="rate-independent", reversal_tolerance=5.6e-3)
    assert free[6] > 0.1 and banded[6] < 0.03


def random_network(seed=3):
    rng = np.random.default_rng(seed)
    return MLP((3, 6, 1), rng.normal(0, 3.0, 31), [-0.1, -0.1, -1e5], [0.0, 0.1, 0.0], -1e5, 0.0)


def test_force_stays_in_the_band_and_the_band_survives_the_file(tmp_path):
    band = ForceBand([2e6, 1.0e6, 0.0], [0.0, 0.7e6, 500.0])
    law = TurningPointNetwork(random_network(), 1e-4, force_band=band)
    x = random_signal(-0.12, 0.0, duration=60.0, fs=10.0, seed=2).displacement
    F = law.simulate(x)
    lo, hi = np.polyval(band.lower, x), np.polyval(band.upper, x)
    assert np.all(F >= np.minimum(lo, hi) - 1e-9) and np.all(F <= hi + 1e-9)
    assert np.any(F == hi) and np.any(F == lo)  # the random net really was clipped, both ways
    for suffix in ("json", "npz"):
        save_network(law, tmp_path / f"net.{suffix}")
        again = load_network(tmp_path / f"net.{suffix}")
        np.testing.assert_array_equal(again.simulate(x), F)
    with pytest.raises(ExleafError, match="force_band"):
        ForceBand.from_dict({"lower": [1.0]})


def test_enclosing_band_holds_every_training_sample():
    outer, minor, _ = coarse_aside_records("parabolic-like")
    band = enclosing_band([outer, minor])
    for r in (outer, minor):
        np.testing.assert_array_equal(band.clip(r.displacement, r.force), r.force)
    # and it is a band, not a line: its width is that of the loop, not of the force range
    width = np.polyval(band.upper, -0.06) - np.polyval(band.lower, -0.06)
    assert 0.0 < width < 0.5 * np.ptp(outer.force)


def test_auto_dead_band_ignores_the_curvature_of_a_coarse_signal():
    coarse, _, _ = coarse_aside_records("multileaf-like")
    assert auto_reversal_tolerance([coarse]) < 4e-4  # 10 um noise, 80 mm travel
    fine = outer_loop(-0.1, -0.02, period=20.0, cycles=1, fs=50.0).displacement
    noisy = fine + np.random.default_rng(1).normal(0, 3e-5, fine.size)
    record = Record(np.arange(fine.size) / 50.0, noisy, fine, "noisy")
    assert auto_reversal_tolerance([record]) == pytest.approx(4 * 3e-5, rel=0.25)


def test_held_out_record_selects_the_restart_and_is_reported():
    outer, minor, rnd = coarse_aside_records("parabolic-like")
    law, rep = train_network([outer], "rate-independent", "3-6-1", TrainingOptions(seed=0, restarts=3), validation=[minor])
    assert "signal1" in rep["selected_by"] and set(rep["validation_nrmse"]) == {"signal1"}
    chosen = [r["nrmse"] for r in rep["free_run_nrmse"] if r["seed"] == rep["chosen_seed"]][0]
    assert chosen == min(r["nrmse"] for r in rep["free_run_nrmse"])
    assert rep["validation_nrmse"]["signal1"] == pytest.approx(chosen)


def test_out_of_range_counts_forces_beyond_the_training_records():
    outer, _, _ = coarse_aside_records("parabolic-like")
    law, _ = train_network([outer], "rate-independent", "3-4-1", TrainingOptions(restarts=1, max_epochs=20))
    lo, hi = law.force_range
    assert (lo, hi) == (outer.force.min(), outer.force.max())
    assert law.out_of_range(outer.force) == 0.0
    assert law.out_of_range([lo - 1.0, hi, 0.5 * (lo + hi), hi + 1.0]) == 0.5


def exleaf(*args):
    return subprocess.run([sys.executable, "-m", "exleaf.cli", *map(str, args)], capture_output=True, text=True)


@pytest.mark.slow
def test_cli_reports_the_held_out_record_and_warns_out_of_range(tmp_path):
    outer, minor, _ = coarse_aside_records("parabolic-like")
    paths = {}
    for r in (outer, minor):
        paths[r.name] = tmp_path / f"{r.name}.csv"
        pd.DataFrame({"time": r.time, "displacement": r.displacement, "force": r.force}).to_csv(paths[r.name], index=False)
    wide = tmp_path / "wide.csv"
    x = np.linspace(-0.02, -0.16, 50)  # well beyond the training range (-0.10 m)
    pd.DataFrame({"time": np.arange(x.size), "displacement": x}).to_csv(wide, index=False)
    net = tmp_path / "net.json"
    r = exleaf(
        "train",
        paths["outer"],
        "--validate",
        paths["signal1"],
        "--kind",
        "rate-independent",
        "--arch",
        "3-4-1",
        "--restarts",
        1,
        "--max-epochs",
        20,
        "-o",
        net,
    )
    assert r.returncode == 0, r.stderr
    assert "signal1.csv (held out): NRMSE" in r.stderr
    r = exleaf("simulate", net, wide, "-o", tmp_path / "out.csv")
    assert r.returncode == 0, r.stderr
    warnings = [line for line in r.stderr.splitlines() if line.startswith("exleaf: warning:")]
    assert len(warnings) == 1 and "force range of its training records" in warnings[0]
    r = exleaf("simulate", net, paths["signal1"], "-o", tmp_path / "out2.csv")
    assert "warning" not in r.stderr
