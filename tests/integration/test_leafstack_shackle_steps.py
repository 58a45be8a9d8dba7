"""The eye-and-shackle rig solved sample by sample: the record of one solve over the signal, a
refused sample restored and solved again, a shackle jump refused."""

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
    """Down from -10 mm to -40 mm and back, 3.75 mm steps [s], [m]."""
    t = 0.2 * np.arange(n)
    return t, -0.025 + 0.015 * np.cos(2 * np.pi * t / t[-1])


@pytest.fixture(scope="module")
def by_sample():
    return run_rig("multileaf", LAYOUT, *_loop(), ends=TENSION, sample_steps=True)


def _close(a, b, share):
    for c in COMPARED:
        assert np.max(np.abs(a[c] - b[c])) <= share * np.max(np.abs(b[c])), c


def test_sample_by_sample_gives_the_record_of_one_solve(by_sample):
    whole = run_rig("multileaf", LAYOUT, *_loop(), ends=TENSION)
    assert len(by_sample) == len(whole) == len(_loop()[0])
    assert np.all(by_sample["shackle_tension"] > 0)  # a tension shackle pulls
    _close(by_sample, whole, 2e-3)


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
    assert info["retried"] == [(4, 1)]  # after the ramp's five steps, sample 4, attempt 1 (held)
    assert len(again) == len(by_sample)
    _close(again, by_sample, 2e-3)


def test_a_shackle_jump_is_refused(monkeypatch):
    """Every sample's swing beyond the bound (here 0.001 deg) is a jump: refused at every
    sub-step count, the run stops naming it."""
    monkeypatch.setattr(leafstack_run, "MAX_SWING_STEP", 1e-3)
    with pytest.raises(ExleafError, match="jumped"):
        run_rig("multileaf", LAYOUT, *_loop(4), ends=TENSION, sample_steps=True)
