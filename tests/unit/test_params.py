"""Parameter objects refuse invalid values where they enter; JSON round trip; shipped files."""

import json

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.laws.masing import MODEL as MASING_MODEL
from exleaf.laws.masing import MasingParams
from exleaf.params import EPLSParams, Layout, LinearParams, load_params, params_from_dict, params_to_json
from exleaf.paths import data_dir


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(k=1e6, k_L=1e6, k_UL=0.8e6), "k > k_L"),
        (dict(k=2e6, k_L=1e6, k_UL=1.2e6), "k_L >= k_UL"),
        (dict(k=2e6, k_L=-1e6, k_UL=0.8e6), "positive"),
        (dict(k=2e6, k_L=1e6, k_UL=0.0), "positive"),
        (dict(k=float("nan"), k_L=1e6, k_UL=0.8e6), "finite"),
        (dict(k="abc", k_L=1e6, k_UL=0.8e6), "number"),
    ],
)
def test_invalid_stiffness_refused(kwargs, message):
    with pytest.raises(ExleafError, match=message):
        EPLSParams("elastic-linear", **kwargs)


@pytest.mark.parametrize("fy", [0.0, 1.0 + 1e-12, -0.2, 1.5, None])
def test_yield_fraction_must_lie_in_the_half_open_unit_interval(fy):
    with pytest.raises(ExleafError, match="yield_fraction"):
        EPLSParams("elastic-nonlinear", k=2e6, k_L=1e6, k_UL=0.8e6, yield_fraction=fy)


def test_a_yield_fraction_of_one_has_no_elastic_branch():
    """The force leaves a turning point on the transition at once: slope k, then bending away."""
    from exleaf.laws import EPLS

    law = EPLS(EPLSParams("elastic-nonlinear", k=2e6, k_L=1e6, k_UL=0.8e6, yield_fraction=1.0))
    x = np.concatenate([np.linspace(0.0, -0.1, 101), np.linspace(-0.1, -0.09, 101)[1:]])
    F = law.simulate(x)
    slopes = np.diff(F[100:]) / np.diff(x[100:])
    assert slopes[0] == pytest.approx(2e6, rel=0.02) and np.all(np.diff(slopes) <= 1e-6 * 2e6)


def test_unknown_model_and_bad_layout():
    with pytest.raises(ExleafError, match="unknown model"):
        EPLSParams("plastic", k=2e6, k_L=1e6, k_UL=0.8e6)
    with pytest.raises(ExleafError, match="spacing"):
        Layout(0.5, -0.1)
    with pytest.raises(ExleafError, match="two spacings"):
        Layout.parse("0.5")
    with pytest.raises(ExleafError, match="damping"):
        LinearParams(k=1e6, c=-1)


def test_json_round_trip_and_unknown_keys():
    p = EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1e6, k_UL=0.8e6, yield_fraction=0.88, layout=Layout(0.43, 0.398), source="test")
    assert params_from_dict(json.loads(params_to_json(p))) == p
    lin = EPLSParams("elastic-linear", k=2.6e6, k_L=1e6, k_UL=0.8e6)
    assert "yield_fraction" not in json.loads(params_to_json(lin))
    with pytest.raises(ExleafError, match="unknown parameter key"):
        params_from_dict({"model": "elastic-linear", "k": 2e6, "k_L": 1e6, "k_UL": 0.5e6, "kk": 1})
    with pytest.raises(ExleafError, match="misses"):
        params_from_dict({"model": "elastic-linear", "k": 2e6})


def test_shipped_parameter_files_load_and_say_where_from():
    files = sorted((data_dir() / "params").glob("*.json"))
    assert {f.stem for f in files} >= {"multileaf_epls", "parabolic_epls"}
    for f in files:  # EPLS parameters, or a Masing law in an EPLS band
        d = json.loads(f.read_text())
        p = MasingParams.from_dict(d) if d.get("model") == MASING_MODEL else load_params(f)
        assert len(p.source) > 40
    ml, pb = load_params(data_dir() / "params/multileaf_epls.json"), load_params(data_dir() / "params/parabolic_epls.json")
    # the parabolic spring's loop is narrower than the multi-leaf spring's (seed Fig. 3.18)
    assert (pb.k_L - pb.k_UL) / pb.k_L < (ml.k_L - ml.k_UL) / ml.k_L
