"""The corner's window within a drive (``start``): a later window is the later samples of the same
enveloped profile counted from its own first sample, the default is today's window, a window
outside the drive is refused, and the held-out campaign differs from the corner's only in it."""

from pathlib import Path

import numpy as np
import pytest
import tomllib

from exleaf.campaign.stages import _DRIVE, _corner_options
from exleaf.errors import ExleafError
from exleaf.experiments import uncertainty_leafstack as ul

ROOT = Path(__file__).resolve().parents[2]
ROAD = "ISO-C 20 m/s"


def test_a_later_window_is_the_later_samples_of_the_same_profile():
    t_long, x_long = ul.excitation(ROAD, 12.5)
    t, x = ul.excitation(ROAD, 2.5, start=10.0)
    i = int(round(10.0 * ul.SAMPLE_RATE))
    assert np.array_equal(t, t_long[: t.size]) and x[0] == 0.0
    np.testing.assert_allclose(x, x_long[i:] - x_long[i], rtol=0, atol=1e-12)
    assert np.ptp(x) > 1e-3  # a real road, not a flat lead-in
    t0, x0 = ul.excitation(ROAD, 2.5)
    t1, x1 = ul.excitation(ROAD, 2.5, start=0.0)
    assert np.array_equal(x0, x1) and np.array_equal(x0, x_long[: x0.size])  # the default window unchanged


@pytest.mark.parametrize(("start", "duration"), [(-1.0, 3.0), (17.5, 3.0), ("10", 3.0), (True, 3.0)])
def test_a_window_outside_the_drive_is_refused_in_one_line(start, duration):
    for call in (lambda: ul.excitation(ROAD, duration, start), lambda: ul.Config(start=start, duration=duration)):
        with pytest.raises(ExleafError, match="start must lie in") as err:
            call()
        assert "\n" not in str(err.value)
    ul.Config(start=17.0, duration=3.0)  # up to the drive's end


def test_the_first_window_keeps_its_run_ids_and_a_later_one_is_its_own_run():
    base = {"source": "law", "law": "masing", "draw": 0, "road": ROAD, "duration": 3.0, "seed": 2027, "max_nrmse": 0.05}
    assert _corner_options(dict(base, start=0.0)) == _corner_options(base)
    assert _corner_options(dict(base, start=10.0))["start"] == 10.0
    stack = _corner_options(dict(base, source="leafstack", start=10.0))
    assert stack["start"] == 10.0 and stack["draw"] == -1
    with pytest.raises(ExleafError, match="within the 20 s drive"):  # refused when the campaign file is read
        _corner_options(dict(base, start=17.5))
    assert _DRIVE == ul.DRIVE


def test_the_held_out_campaign_differs_from_the_corners_only_in_its_window():
    read = lambda name: tomllib.loads((ROOT / "campaigns" / name).read_text(encoding="utf-8"))["runs"]  # noqa: E731
    first, held = read("uncertainty_leafstack.toml"), read("uncertainty_leafstack_heldout.toml")
    assert [g["name"] for g in first] == [g["name"] for g in held]
    for a, b in zip(first, held):
        assert b.pop("start") >= 5.0 and "start" not in a
        assert {k: v for k, v in b.items() if k != "draw"} == {k: v for k, v in a.items() if k != "draw"}
