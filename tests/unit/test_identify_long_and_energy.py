"""Issue 23: long records fitted on a reduced record; the dissipated energy in a curved fit."""

from __future__ import annotations

import numpy as np
import pytest

import exleaf.fit.identify as ident
from exleaf.analysis.signals import random_signal
from exleaf.experiments.trailer import trailer_record
from exleaf.laws.epls import EPLS, make_state
from exleaf.params import TABLE_3_4, EPLSParams


def _medium_record(n_seconds=30.0, seed=3):
    law = EPLS(EPLSParams("elastic-nonlinear", k=1.4e6, k_L=6.9e5, k_UL=5.4e5, yield_fraction=0.8, layout=TABLE_3_4["normal"]))
    sig = random_signal(-0.080, -0.010, duration=n_seconds, fs=1000.0, cutoff=3.0, seed=seed)
    rng = np.random.default_rng(seed)
    F = law.simulate(sig.displacement)
    x = sig.displacement + 20e-6 * rng.standard_normal(sig.displacement.size)
    return sig.time, x, F + 0.003 * np.ptp(F) * rng.standard_normal(F.size), law


def test_the_reduced_path_gives_the_whole_paths_force_at_every_kept_sample():
    _, x, _, law = _medium_record(10.0)
    path, _ = ident.monotone_path(x, tol=6 * 20e-6)
    keep = ident.reduced_indices(path, 1000)
    i0 = int(keep[5])
    s0 = make_state(path[i0], -2e4, path[i0], -2e4, -1.0)
    whole = law.simulate(path[i0:], state=s0)
    reduced = law.simulate(path[keep[5:]], state=s0)
    assert keep.size < path.size / 5
    np.testing.assert_array_equal(reduced, whole[keep[5:] - i0])


@pytest.mark.slow
def test_the_long_record_path_equals_the_plain_path_on_a_medium_record(monkeypatch):
    t, x, F, _ = _medium_record()
    plain, plain_report = ident.identify(t, x, F, model="elastic-nonlinear")
    monkeypatch.setattr(ident, "LONG_RECORD", 5_000)
    monkeypatch.setattr(ident, "REDUCED_SAMPLES", 4_000)
    fast, fast_report = ident.identify(t, x, F, model="elastic-nonlinear")
    assert any("long record" in n for n in fast_report.notes)
    assert not any("long record" in n for n in plain_report.notes)
    for name in ("k", "k_L", "k_UL", "yield_fraction"):
        assert getattr(fast, name) == pytest.approx(getattr(plain, name), rel=5e-3), name
    assert fast_report.nrmse == pytest.approx(plain_report.nrmse, rel=1e-2)
    assert fast_report.energy_error == pytest.approx(plain_report.energy_error, abs=3e-3)
    assert fast_report.n_samples == plain_report.n_samples == x.size
    for name, p in plain_report.parameters.items():  # standard errors of the whole record
        assert fast_report.parameters[name]["std_error"] == pytest.approx(p["std_error"], rel=0.3), name


@pytest.mark.slow
def test_the_energy_term_keeps_a_curved_fit_from_collapsing_the_loop(monkeypatch):
    sig, F, _ = trailer_record("outer")
    # two knots: the curves are too stiff in shape to follow the trailer's band by force alone
    monkeypatch.setattr(ident, "ENERGY_MISS", np.inf)  # the force-only fit
    _, force_only = ident.identify(sig.time, sig.displacement, F, model="elastic-linear", envelope="curve", knots=2)
    monkeypatch.setattr(ident, "ENERGY_MISS", 0.10)
    _, with_energy = ident.identify(sig.time, sig.displacement, F, model="elastic-linear", envelope="curve", knots=2)
    assert force_only.energy_error > 0.5 and not force_only.poor_fit
    assert abs(with_energy.energy_error) < 0.25 and any("energy per cycle in the least squares" in n for n in with_energy.notes)
    assert with_energy.nrmse < 1.3 * force_only.nrmse
    assert "dissipated energy" in with_energy.poor_fit  # still more than 10 % off: reported


def test_a_curved_fit_of_the_trailer_spring_is_not_poor():
    sig, F, _ = trailer_record("outer")
    _, report = ident.identify(sig.time, sig.displacement, F, model="elastic-nonlinear", envelope="curve")
    assert abs(report.energy_error) < 0.10 and report.poor_fit == "" and report.nrmse < 0.03
