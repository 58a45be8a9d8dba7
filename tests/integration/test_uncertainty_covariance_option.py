"""The uncertainty stages' ``covariance`` option: refused when unknown, keyed only where it matters."""

import pytest

from exleaf.campaign import expand, load_campaign
from exleaf.cli import main
from exleaf.errors import ExleafError
from exleaf.experiments import uncertainty as un
from exleaf.experiments import uncertainty_leafstack as ul
from exleaf.paths import data_dir

HEAD = """[campaign]
name = "option"
records = "{rig}"
trace_points = 0
"""
GROUP = """
[[runs]]
name = "{name}"
stage = "{stage}"
source = "{source}"
road = "ISO-A 10 m/s"
duration = 0.35
{extra}springs = ["multileaf"]
signals = ["outer"]
models = ["{params}/{{spring}}_epls.json"]
"""


def _write(tmp_path, *groups):
    text = HEAD.format(rig=data_dir() / "rig") + "".join(GROUP.format(params=data_dir() / "params", **g) for g in groups)
    path = tmp_path / "option.toml"
    path.write_text(text)
    return path


def test_an_unknown_covariance_is_refused_in_one_line_by_the_campaign_file_and_by_the_stage(tmp_path, capsys):
    path = _write(tmp_path, dict(name="draws", stage="uncertainty-leafstack", source="parameters", extra='covariance = "sandwich"\n'))
    assert main(["campaign", "run", str(path), "--check"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "covariance" in err and "sandwich" in err
    for one_run in (un.one_run, ul.one_run):
        with pytest.raises(ExleafError, match="unknown covariance 'sandwich'; known: fit, hac, records"):
            one_run("parameters", "epls", 0, "ISO-A 10 m/s", 0.35, 2027, 0.05, covariance="sandwich")
    with pytest.raises(ExleafError, match="unknown covariance"):
        ul.Config(covariance="white")


def test_the_covariance_keys_only_the_draws_and_the_white_one_keeps_their_former_ids(tmp_path):
    groups = [
        dict(name="stack", stage="uncertainty-leafstack", source="leafstack", extra='covariance = "records"\n'),
        dict(name="laws", stage="uncertainty-leafstack", source="law", extra='law = "epls"\ncovariance = "records"\n'),
        dict(name="white", stage="uncertainty-leafstack", source="parameters", extra='covariance = "fit"\n'),
        dict(name="records", stage="uncertainty-leafstack", source="parameters", extra='covariance = "records"\n'),
    ]
    plan = expand(load_campaign(_write(tmp_path, *groups)))
    options = {r.labels[0]: r.spec["options"] for r in plan.runs}
    assert "covariance" not in options["stack"] and "covariance" not in options["laws"] and "covariance" not in options["white"]
    assert options["records"]["covariance"] == "records"
    bare = expand(load_campaign(_write(tmp_path, dict(name="white", stage="uncertainty-leafstack", source="parameters", extra=""))))
    assert [r.id for r in bare.runs] == [r.id for r in plan.runs if r.labels[0] == "white"]
