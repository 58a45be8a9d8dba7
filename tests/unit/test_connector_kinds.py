"""Connector kinds (exleaf.laws.kinds): the enumeration keeps the strings of files and metrics."""

import json

import pytest

from exleaf.errors import ExleafError
from exleaf.laws.kinds import VEHICLE_CONNECTORS, ConnectorKind, parse_connector_kinds

#: The vehicle experiment's connector keys as its metrics.json has them.
WRITTEN = (
    "epls/compiled",
    "epls/python",
    "epls_variable/compiled",
    "epls_variable/python",
    "masing/compiled",
    "masing/python",
    "linear/python",
    "exudyn-friction/compiled",
    "network/python",
)


def test_the_vehicle_connectors_keep_their_strings_and_order():
    assert tuple(k.value for k in VEHICLE_CONNECTORS) == WRITTEN


def test_a_kind_is_its_string_in_text_json_and_dict_keys():
    kind = ConnectorKind.EPLS_VARIABLE_COMPILED
    assert kind == "epls_variable/compiled" and hash(kind) == hash("epls_variable/compiled")
    assert str(kind) == f"{kind}" == "epls_variable/compiled"
    assert json.dumps({kind: [kind]}) == '{"epls_variable/compiled": ["epls_variable/compiled"]}'
    assert {"epls_variable/compiled": 1}[kind] == 1
    assert (kind.law, kind.compiled) == ("epls_variable", True)
    assert ConnectorKind.of("masing", compiled=False) is ConnectorKind.MASING_PYTHON


def test_unknown_kinds_are_named_with_the_known_ones():
    with pytest.raises(ExleafError, match="unknown connector kind 'epls/fast'; known: epls/compiled"):
        ConnectorKind.parse("epls/fast")
    with pytest.raises(ExleafError, match=r"unknown connector\(s\) \['network/compiled'\]"):
        parse_connector_kinds(["epls/compiled", "network/compiled"], VEHICLE_CONNECTORS)
    with pytest.raises(ExleafError, match="none given"):
        parse_connector_kinds([])
    assert parse_connector_kinds(["linear/python"]) == (ConnectorKind.LINEAR_PYTHON,)
