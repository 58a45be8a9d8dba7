"""The eye-and-shackle rig solved sample by sample: a tension shackle's loop that goes over
centre solved in one go, a refused sample restored and solved again, a shackle jump refused."""

import math

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.exudyn import leafstack_run, leafstack_steps
from exleaf.exudyn.leafstack_run import run_rig
from exleaf.geometry.shackle import Shackle
from exleaf.params import Layout

pytestmark = [pytest.mark.exudyn, pytest.mark.slow]

TENSION = Shackle("rear", 0.1, math.radians(10.0), "tension")
LAYOUT = Layout(0.51, 0.478)  # not used by a rig on eye and shackle ends
COMPARED = ("force", "front_force_x", "rear_force_y", "shackle_angle", "shackle_tension")


def _loop(n=9):
    """Down from -10 mm to -40 mm and back in 8 steps of up to 10.6 mm [s], [m]."""
    t = 0.2 * np.arange(n)
    return t, -0.025 + 0.015 * np.cos(2 * np.pi * t / t[-1])


@pytest.fixture(scope="module")
def by_sample():
    return run_rig("multileaf", LAYOUT, *_loop(), ends=TENSION, sample_steps=True)


def _close(a, b, share):
    for c in COMPARED:
        assert np.max(np.abs(a[c] - b[c])) <= share * np.max(np.abs(b[c])), c


def test_one_solve_goes_over_centre_and_sample_by_sample_goes_on(by_sample):
    """The short loop solved in one go over the signal ends on the shackle over centre at
    -40 mm (a converged spurious state the rig refuses); sample by sample it goes on, the
    shackle pulling and swinging as the geometry says, the pins balancing the seat force."""
    from exleaf.experiments.shackle import rig_geometry

    with pytest.raises(ExleafError, match="over centre"):
        run_rig("multileaf", LAYOUT, *_loop(), ends=TENSION)
    df = by_sample
    assert len(df) == len(_loop()[0])
    assert np.all(df["shackle_tension"] > 0)
    angle = rig_geometry("multileaf", TENSION).state(df["displacement"].to_numpy()).angle
    assert np.max(np.abs(angle - df["shackle_angle"])) < math.radians(1.0)
    assert np.allclose(df["front_force_y"] + df["rear_force_y"], -df["force"], rtol=2e-3, atol=5.0)


def test_a_refused_sample_is_restored_and_solved_again(by_sample, monkeypatch):
    """The sample's first solve runs on to the next sample's end (a state away from the
    sample's, with its friction committed and its rows recorded) and is then refused, as a
    converged jump is: the restored sample, solved again with the chassis rotation held for a
    first solve and released for a second, gives the record again."""
    real = leafstack_steps.solve_span
    calls = []

    def overshooting(rig, start, duration, n_steps, settings):
        calls.append(n_steps)
        if len(calls) == 9:  # the ramp's steps come first; this is a sample on the way down
            real(rig, start, 2.0 * duration, 2 * n_steps, settings)
            return False, "refused"
        return real(rig, start, duration, n_steps, settings)

    monkeypatch.setattr(leafstack_steps, "solve_span", overshooting)
    again, info = run_rig("multileaf", LAYOUT, *_loop(), ends=TENSION, sample_steps=True, return_info=True)
    assert calls[8:11] == [1, 1, 1]  # refused; held; released
    assert info["retried"] == [(6, 1)]  # after the ramp's three steps, sample 6 (on the way up), held
    assert len(again) == len(by_sample)
    _close(again, by_sample, 2e-3)


def test_a_shackle_jump_is_refused(monkeypatch):
    """Every sample's swing beyond the bound (here 0.001 deg) is a jump: refused at every
    sub-step count, the run stops naming it."""
    monkeypatch.setattr(leafstack_run, "MAX_SWING_STEP", 1e-3)
    with pytest.raises(ExleafError, match="jumped"):
        run_rig("multileaf", LAYOUT, *_loop(4), ends=TENSION, sample_steps=True)
