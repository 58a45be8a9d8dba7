"""The campaign schema (exleaf.campaign.schema): a refused value names its file, line and key."""

import pytest

from exleaf.campaign.schema import CampaignFile, SchemaProblem, known_keys, validate_document
from exleaf.campaign.spec import CampaignError, load_campaign

BASE = """\
[campaign]
name = "check"
records = "rec"

[[runs]]
stage = "spring-only"
springs = ["multileaf"]
signals = ["outer"]
models = ["elastic-linear"]
"""


@pytest.mark.parametrize(
    "edit, needle, message",
    [
        (
            ('records = "rec"', 'records = "rec"\ncolour = 1'),
            "colour",
            "campaign.colour: unknown key 'colour' in campaign (known: description, name, pattern, records, scaling",
        ),
        (('records = "rec"', 'records = "rec"\ntrace_points = 1.5'), "trace_points", "campaign.trace_points: must be an integer, got 1.5"),
        (('records = "rec"', 'records = "rec"\nscaling = [0]'), "scaling", "campaign.scaling: must be a list of worker counts >= 1, got [0]"),
        (("[[runs]]", "[runs]"), "[runs]", "runs: must be an array of tables: [[runs]]"),
        (('signals = ["outer"]', 'signals = ["outer", "outer"]'), "signals", "runs[0].signals: lists a value twice: ['outer', 'outer']"),
        (('springs = ["multileaf"]', "springs = []"), "springs", "runs[0].springs: must be a string or a non-empty list of strings, got []"),
        (
            ('models = ["elastic-linear"]', 'models = ["elastic-linear"]\nsolver = "implicit"'),
            "solver",
            "runs[0].solver: unknown value 'implicit'; choose from static, dynamic",
        ),
    ],
)
def test_a_refused_value_names_file_line_and_key(tmp_path, edit, needle, message):
    (tmp_path / "rec").mkdir()
    text = BASE.replace(*edit)
    path = tmp_path / "c.toml"
    path.write_text(text)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if needle in s)
    with pytest.raises(CampaignError) as e:
        load_campaign(path)
    assert str(e.value).startswith(f"{path}:{line}: {message}")


def test_a_missing_key_is_named_at_its_table():
    with pytest.raises(SchemaProblem) as e:
        validate_document({"campaign": {"records": "."}})
    assert (e.value.path, e.value.message) == (("campaign",), "missing required key 'name'")


def test_the_schema_knows_the_keys_of_nested_tables():
    assert known_keys(("springs", "multileaf", "identification")) == ["layout", "signal"]
    assert "stage" in known_keys(("runs", 3))
    assert known_keys(()) == sorted(CampaignFile.model_fields)
