"""The plausibility rule of a user's record and layout (exleaf.analysis.record_checks), and
numbers that arrive as strings (exleaf.validate.number, the parameter objects)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from exleaf.analysis.record_checks import DEFLECTION_RANGE, FORCE_RANGE, check_layout, check_record, check_stiffness, record_problems
from exleaf.errors import ExleafError
from exleaf.params import params_from_dict
from exleaf.validate import number

RIG = Path(__file__).resolve().parents[2] / "data" / "rig"


@pytest.fixture(scope="module")
def rig():
    df = pd.read_csv(RIG / "multileaf_normal_outer.csv")
    return df["displacement"].to_numpy(), df["force"].to_numpy()


def test_the_rig_records_are_plausible(rig):
    for path in sorted(RIG.glob("*_outer.csv"))[:4]:
        df = pd.read_csv(path)
        assert record_problems(df["displacement"], df["force"]) == [], path.name
    check_record(*rig)  # no error


@pytest.mark.parametrize(
    "scale_x, scale_F, words",
    [
        (1000.0, 1.0, "likely in mm"),  # displacement in mm
        (1.0, 1e-3, "likely in kN"),  # force in kN
        (-1.0, -1.0, "signs look flipped"),  # compression positive
        (1.0, -1.0, "one of the two columns has the other sign"),
        (1e-3, 1.0, "not in metres"),  # km
        (1.0, 100.0, "not in newtons"),  # far beyond a leaf spring's force
    ],
)
def test_an_implausible_record_is_refused_with_its_likely_cause(rig, scale_x, scale_F, words):
    x, F = rig
    with pytest.raises(ExleafError, match=words) as e:
        check_record(x * scale_x, F * scale_F, "record r.csv")
    message = str(e.value)
    assert "\n" not in message and message.startswith("record r.csv: ") and "--accept-unusual" in message
    check_record(x * scale_x, F * scale_F, accept_unusual=True)  # taken on purpose


def test_stiffness_outside_the_leaf_spring_range_is_named(rig):
    x, F = rig
    # forces plausible, deflections plausible, but a spring of 2e3 N/m: a soft coil, not a leaf spring
    xs = np.linspace(-0.25, -0.01, 50)
    assert any("stiffness" in p for p in record_problems(xs, 2e3 * xs - 500.0))
    with pytest.raises(ExleafError, match="N/mm"):
        check_stiffness(1361.0, "-k")
    check_stiffness(1.36e6, "-k")


def test_the_ranges_are_those_documented():
    assert DEFLECTION_RANGE == (1e-3, 0.3) and FORCE_RANGE == (100.0, 1e6)


def test_a_displacement_only_input_is_judged_on_its_own():
    x = np.linspace(-0.08, -0.01, 20)
    assert record_problems(x) == []
    assert any("mm" in p for p in record_problems(x * 1000))
    assert any("flipped" in p for p in record_problems(-x))


@pytest.mark.parametrize("a, b, words", [(430, 398, "likely in mm"), (1e6, 1e6, "outside"), (0.01, 0.4, "outside")])
def test_a_layout_no_leaf_spring_has_is_refused(a, b, words):
    with pytest.raises(ExleafError, match=words):
        check_layout(a, b)
    check_layout(a, b, accept_unusual=True)
    check_layout(0.43, 0.398)


def test_a_string_where_a_number_belongs_is_refused():
    with pytest.raises(ExleafError, match="must be a number.*string"):
        number("k", "1.3e6")
    with pytest.raises(ExleafError, match="must be a number"):
        number("k", True)
    assert number("--layout value", "0.43", text=True) == 0.43  # the command line's own text
    good = {"model": "elastic-linear", "k": 2.5e6, "k_L": 7e5, "k_UL": 6e5}
    assert params_from_dict(good).k == 2.5e6
    for key in ("k", "k_L", "k_UL"):
        with pytest.raises(ExleafError, match=f"{key}.*must be a number|must be a number"):
            params_from_dict({**good, key: str(good[key])})
