"""The leaf-stack rig on an eye and a shackle, and EPLS with the shackle's loaded length against it."""

import math

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.exudyn.leafstack_run import PIN_COLUMNS, run_rig
from exleaf.geometry.shackle import Shackle
from exleaf.params import Layout

pytestmark = [pytest.mark.exudyn, pytest.mark.slow]

SHACKLE = Shackle("rear", 0.1, math.radians(10.0), "compression")


def _short_loop(n=33, lo=-0.04, hi=-0.01, cycles=2):
    t = 0.2 * np.arange(n)
    x = lo + (hi - lo) * 0.5 * (1 + np.cos(2 * np.pi * cycles * t / t[-1]))
    return t, x


@pytest.fixture(scope="module")
def rig_record():
    t, x = _short_loop()
    return run_rig("multileaf", Layout(0.51, 0.478), t, x, ends=SHACKLE)


@pytest.fixture(scope="module")
def geometry():
    from exleaf.experiments.shackle import rig_geometry

    return rig_geometry("multileaf", SHACKLE)


def test_rig_with_eye_and_shackle_runs_and_balances(rig_record):
    df = rig_record
    assert set(PIN_COLUMNS) <= set(df.columns)
    assert np.all(df["force"] < 0)  # compressed throughout
    # the pins hold the spring up and balance the seat force; no net horizontal force
    vertical = df["front_force_y"] + df["rear_force_y"]
    assert np.allclose(vertical, -df["force"], rtol=2e-3, atol=5.0)
    assert np.allclose(df["front_force_x"] + df["rear_force_x"], 0.0, atol=5.0 + 2e-3 * df["force"].abs().max())
    # a compression shackle pushes, and it swings outboard as the spring is compressed
    assert np.all(df["shackle_tension"] < 0)
    i_lo = int(np.argmin(df["displacement"]))
    assert df["shackle_angle"][i_lo] > df["shackle_angle"][0] > SHACKLE.angle


def test_geometry_follows_the_rig(rig_record, geometry):
    df = rig_record
    x = df["displacement"].to_numpy()
    st = geometry.state(x)
    assert np.max(np.abs(st.angle - df["shackle_angle"])) < math.radians(1.0)
    assert np.max(np.abs(st.loaded_length - df["loaded_length"])) < 1.5e-3
    pf = geometry.pin_forces(x, df["force"].to_numpy())
    for key, col in (("eye_z", "front_force_y"), ("shackle_z", "rear_force_y"), ("eye_x", "front_force_x"), ("shackle_x", "rear_force_x")):
        err = np.max(np.abs(pf[key] - df[col])) / np.ptp(df[col])
        assert err < 0.05, key


def test_epls_with_the_shackle_length_within_five_percent(rig_record, geometry):
    """Identified on the short loop and predicting it back (the full outer -> random
    comparison is the experiment's, recorded in data/shackle)."""
    from exleaf.experiments.shackle import compare

    cmp = compare(rig_record, rig_record, geometry)
    for key, value in cmp.metrics["continuous"].items():
        assert value < 0.05, key


def test_bad_ends_refused():
    t, x = _short_loop(3, cycles=1)
    with pytest.raises(ExleafError, match="Shackle"):
        run_rig("multileaf", Layout(0.51, 0.478), t, x, ends="shackle")
    with pytest.raises(ExleafError, match="not combined"):
        run_rig("multileaf", Layout(0.51, 0.478), t, x, ends=SHACKLE, seat_rotation=np.zeros(3))


@pytest.fixture(scope="module")
def shackle_law():
    """EPLS with the shackle's loaded length, identified on the compression rig's outer loop."""
    import pandas as pd

    from exleaf.fit.identify import identify
    from exleaf.geometry.shackle import load_eye_shackle
    from exleaf.laws.epls_variable import EPLSVariable
    from exleaf.paths import data_dir

    g = load_eye_shackle("eye_shackle_multileaf")
    o = pd.read_csv(data_dir() / "shackle" / "rig_multileaf_compression_outer.csv")
    probe = EPLSVariable(identify(o.time, o.displacement, o.force, "elastic-linear", layout=g.layout)[0], g)
    p, _ = identify(o.time, probe.xi(o.displacement.to_numpy()), o.force, "elastic-linear", layout=g.layout)
    return EPLSVariable(p, g), o.time.to_numpy(), o.displacement.to_numpy()


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_exudyn_connector_with_the_shackle_length(shackle_law, compiled):
    """EPLS with the shackle's loaded length in the Exudyn connector gives the law's force, in
    the Python path and in the compiled one (s(x) a polynomial over the geometry's range, up to
    where the main leaf is flat)."""
    from exleaf.exudyn.rig import simulate_record

    law, t, x = shackle_law
    lo, hi = law.fit_range
    assert -0.143 < lo < -0.135 and 0 < hi <= 0.1  # the spring is flat near -143 mm
    F = law.simulate(x)
    Fe = simulate_record(law, t, x, compiled=compiled)
    assert np.max(np.abs(Fe - F)) < 1e-9 * np.max(np.abs(F))


def test_compiled_shackle_connector_keeps_history_under_rejected_steps(shackle_law):
    """Repeated Newton iterations and rejected steps leave the compiled shackle spring's force
    and committed state those of the law on the accepted deflections."""
    from rejection import law_state_after, solve_disturbed

    from exleaf.analysis.signals import random_signal

    law = shackle_law[0]
    run = solve_disturbed(law, random_signal(-0.08, -0.01, duration=30.0, fs=5.0, cutoff=0.4, seed=7), compiled=True)
    assert run.count["repeats"] > 20 and run.count["rejections"] > 5
    F_core = law.simulate(run.x)
    scale = np.max(np.abs(F_core))
    assert np.max(np.abs(run.F - F_core)) <= 1e-9 * scale
    np.testing.assert_allclose(run.spring.state(run.mbs), law_state_after(law, run.x), rtol=1e-9, atol=1e-9 * scale)
